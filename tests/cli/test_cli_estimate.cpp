// pose6d estimate end to end: synth -> estimate -> eval, the object-id rules, bad inputs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pose6d/io/bop.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_contains;
using pose6d::test::read_text;
using pose6d::test::run_cli;
using pose6d::test::TempDir;

namespace fs = std::filesystem;

namespace {

// One synthetic scene of five D435 frames of one object on a table, made once for the suite.
class EstimateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const auto s = run_cli("synth --out " + dataset() + " --scenes 1 --images 5 --objects-per-scene 1 --sensor d435");
    ASSERT_EQ(s.exit_code, 0) << s.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string dataset() { return dir_->file("D"); }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> EstimateCli::dir_;

}  // namespace

TEST_F(EstimateCli, HelpTeachesTheRulesWithAnExample) {
  const auto r = run_cli("estimate --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* part : {"Example: pose6d estimate", "--obj-id", "--scenes", "--images", "--split", "--size", "mm",
                           "largest", "box centre", "bounding-box"})
    expect_contains(r.output, part);
  expect_contains(run_cli("--help").output, "estimate");
  // A parameter several methods take says what it does in each of them.
  expect_contains(r.output, "[locate] threads for the segment stages");
  expect_contains(r.output, "; [register] threads for the voting");
}

TEST_F(EstimateCli, SynthEstimateEvalEndToEnd) {
  TempDir out;
  const auto est = run_cli("estimate --dataset " + dataset() + " --method locate --out " + out.file("r.csv"));
  ASSERT_EQ(est.exit_code, 0) << est.output;
  expect_contains(est.output, "5/5 frames");  // the progress bar's last state
  expect_contains(est.output, "5 frame(s) of 1 scene(s), 5 with an object");
  expect_contains(est.output, "wrote 5 result row(s)");

  const std::vector<io::BopResult> rows = io::read_results_csv(out.file("r.csv"));
  const std::vector<io::Target> targets = io::read_targets(dataset() + "/test_targets_bop19.json");
  ASSERT_EQ(rows.size(), targets.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].scene_id, targets[i].scene_id);
    EXPECT_EQ(rows[i].im_id, targets[i].im_id);
    EXPECT_EQ(rows[i].obj_id, targets[i].obj_id);  // the only target of its image
    EXPECT_GT(rows[i].score, 0.0);
    EXPECT_LE(rows[i].score, 1.0);
    EXPECT_GT(rows[i].time_s, 0.0);
    // Seconds, not milliseconds (a frame takes tens of them): a sanity bound, not a speed target
    // (those live in bench/), loose enough for the sanitized build on a loaded machine.
    EXPECT_LT(rows[i].time_s, 30.0);
    EXPECT_GT(rows[i].t_mm.z(), 300.0);  // millimetres, in front of the camera
    EXPECT_NEAR(rows[i].R.determinant(), 1.0, 1e-6);
  }

  // pose6d eval reads it, scoring against the models_eval/ that pose6d synth writes.
  ASSERT_TRUE(fs::is_regular_file(dataset() + "/models_eval/models_info.json"));
  const auto eval = run_cli("eval --dataset " + dataset() + " --results " + out.file("r.csv") + " --out " + out.file("E"));
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  expect_contains(eval.output, "rows 5 (evaluated 5), targets 5");
  const nlohmann::json scores = nlohmann::json::parse(read_text(out.file("E/scores.json")));
  EXPECT_EQ(scores["counts"]["rows_evaluated"], 5);
  EXPECT_TRUE(scores["warnings"].empty()) << scores["warnings"].dump();
  double mean_time = 0;
  for (const auto& row : rows) mean_time += row.time_s / static_cast<double>(rows.size());
  EXPECT_NEAR(scores["bop19_average_time_per_image"].get<double>(), mean_time, 1e-9);
  // The figures this seeded dataset measures (synth's default seed; the locator's box frame as the
  // pose, so the rotation is a quarter turn off the primitive's model frame: docs/formats.md).
  // Measured: AR 0.06 (VSD 0.18, MSSD 0, MSPD 0), median translation error 35.0 mm, ADD-S AUC
  // 0.6475. Guards: AR within 0.01 either way (a rise is a change in the scoring or the pose
  // convention that the docs must report), translation below 40 mm (a metre/millimetre slip would
  // be ~600 mm off), AUC at least 0.62.
  const double ar = scores["bop19_average_recall"].get<double>();
  std::printf("[ estimate ] AR %.4f (VSD %.4f), median translation error %.2f mm, ADD-S AUC %.4f\n", ar,
              scores["bop19_average_recall_vsd"].get<double>(),
              scores["overall"]["median_translation_error_m"].get<double>() * 1e3, scores["overall"]["adds_auc"].get<double>());
  EXPECT_NEAR(ar, 0.06, 0.01);
  EXPECT_NEAR(scores["bop19_average_recall_vsd"].get<double>(), 0.18, 0.03);
  EXPECT_LT(scores["overall"]["median_translation_error_m"].get<double>(), 0.040);
  EXPECT_GE(scores["overall"]["adds_auc"].get<double>(), 0.62);
}

TEST_F(EstimateCli, ObjIdScenesAndImagesSelectTheRows) {
  TempDir out;
  // --obj-id 7 (the scene's object): one row per image, as the targets ask; --images picks two.
  const auto seven = run_cli("estimate --dataset " + dataset() + " --obj-id 7 --scenes 0 --images 0,3 -q --out " + out.file("a.csv"));
  ASSERT_EQ(seven.exit_code, 0) << seven.output;
  const auto a = io::read_results_csv(out.file("a.csv"));
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].im_id, 0);
  EXPECT_EQ(a[1].im_id, 3);
  for (const auto& row : a) EXPECT_EQ(row.obj_id, 7);
  // An object the targets do not ask for in these images gets no rows.
  const auto other = run_cli("estimate --dataset " + dataset() + " --obj-id 3 -q --out " + out.file("b.csv"));
  ASSERT_EQ(other.exit_code, 0) << other.output;
  EXPECT_TRUE(io::read_results_csv(out.file("b.csv")).empty());
  expect_contains(other.output, "wrote 0 result row(s)");
  // Without a targets file: every image, the largest object as --obj-id; without --obj-id an error.
  fs::create_directory(out.file("D"));
  for (const auto& entry : fs::directory_iterator(dataset()))
    if (entry.path().filename() != "test_targets_bop19.json")
      fs::create_symlink(entry.path(), out.path() / "D" / entry.path().filename());
  const auto untargeted = run_cli("estimate --dataset " + out.file("D") + " --obj-id 2 -q --out " + out.file("c.csv"));
  ASSERT_EQ(untargeted.exit_code, 0) << untargeted.output;
  const auto c = io::read_results_csv(out.file("c.csv"));
  EXPECT_EQ(c.size(), 5u);
  for (const auto& row : c) EXPECT_EQ(row.obj_id, 2);
  const auto unknown = run_cli("estimate --dataset " + out.file("D") + " -q --out " + out.file("d.csv"));
  EXPECT_EQ(unknown.exit_code, 1) << unknown.output;
  expect_contains(unknown.output, "test_targets_bop19.json");
  expect_contains(unknown.output, "--obj-id");
}

TEST_F(EstimateCli, BadInputsAreNamedErrors) {
  TempDir out;
  const auto method = run_cli("estimate --dataset " + dataset() + " --method icp --out " + out.file("r.csv"));
  EXPECT_EQ(method.exit_code, 1) << method.output;
  expect_contains(method.output, "unknown method 'icp'");
  expect_contains(method.output, "locate");
  const auto missing = run_cli("estimate --dataset " + out.file("nowhere") + " --out " + out.file("r.csv"));
  EXPECT_NE(missing.exit_code, 0);
  expect_contains(missing.output, "nowhere");
  const auto not_bop = run_cli("estimate --dataset " + out.path().string() + " --obj-id 1 --out " + out.file("r.csv"));
  EXPECT_EQ(not_bop.exit_code, 1) << not_bop.output;
  expect_contains(not_bop.output, out.path().string());
  const auto scene = run_cli("estimate --dataset " + dataset() + " --scenes 9 --out " + out.file("r.csv"));
  EXPECT_EQ(scene.exit_code, 1) << scene.output;
  expect_contains(scene.output, "no scene 9");
  const auto images = run_cli("estimate --dataset " + dataset() + " --images 77 --out " + out.file("r.csv"));
  EXPECT_EQ(images.exit_code, 1) << images.output;
  expect_contains(images.output, "no frames");
  const auto bad_list = run_cli("estimate --dataset " + dataset() + " --images 1,x --out " + out.file("r.csv"));
  EXPECT_EQ(bad_list.exit_code, 1) << bad_list.output;
  expect_contains(bad_list.output, "--images");
  EXPECT_FALSE(fs::exists(out.file("r.csv")));
}

TEST_F(EstimateCli, ImagesWithoutDepthAreSkippedAndCountedButNoneAtAllIsAnError) {
  TempDir out;
  fs::copy(dataset(), out.file("D"), fs::copy_options::recursive);
  fs::remove(out.file("D/test/000000/depth/000002.png"));
  const auto r = run_cli("estimate --dataset " + out.file("D") + " -q --out " + out.file("r.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "1 image(s) without depth skipped");
  expect_contains(r.output, "000002.png");  // the warning names the first one
  const auto rows = io::read_results_csv(out.file("r.csv"));
  EXPECT_EQ(rows.size(), 4u);
  for (const auto& row : rows) EXPECT_NE(row.im_id, 2);
  fs::remove_all(out.file("D/test/000000/depth"));
  const auto none = run_cli("estimate --dataset " + out.file("D") + " -q --out " + out.file("s.csv"));
  EXPECT_EQ(none.exit_code, 1) << none.output;
  expect_contains(none.output, "depth/000000.png");
  expect_contains(none.output, "no depth image");
}

TEST_F(EstimateCli, EstimateWritesThePosesLocateReports) {
  // `estimate --method locate` and `locate` are one estimator behind one interface: on the same
  // frame, the result row holds the pose `locate --json` prints (t in mm, R row-major).
  TempDir out;
  const auto est = run_cli("estimate --dataset " + dataset() + " --method locate --images 2 -q --out " + out.file("r.csv"));
  ASSERT_EQ(est.exit_code, 0) << est.output;
  const std::vector<io::BopResult> rows = io::read_results_csv(out.file("r.csv"));
  ASSERT_EQ(rows.size(), 1u);
  const std::string scene = dataset() + "/test/000000";
  const auto located = run_cli("locate --depth " + scene + "/depth/000002.png --camera " + scene +
                               "/scene_camera.json --im-id 2 --json");
  ASSERT_EQ(located.exit_code, 0) << located.output;
  const nlohmann::json j = nlohmann::json::parse(located.output);
  ASSERT_FALSE(j["objects"].empty());
  const nlohmann::json& T = j["objects"][0]["T_cam_obj"];
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(rows[0].t_mm[r], T[r][3].get<double>() * 1000.0, 1e-6) << r;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rows[0].R(r, c), T[r][c].get<double>(), 1e-12) << r << c;
  }
  EXPECT_DOUBLE_EQ(rows[0].score, j["objects"][0]["score"].get<double>());
}
