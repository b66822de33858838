// Scoring results files: a small dataset written here with every figure computed by hand, and the
// real LM-O data with the BOP toolkit's own results files (../shared/data/bop_results_lmo, from
// thodan/bop_toolkit bop_toolkit_lib/tests/data/results_sub).
#include <gtest/gtest.h>

#include <filesystem>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/bop_evaluation.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/ply.hpp"
#include "test_support.hpp"

namespace pose6d::evaluate {
namespace {

namespace fs = std::filesystem;
using test::expect_contains;
using test::shared_data;
using test::TempDir;
using test::write_text;

const char* const kMegaPose = "bop_results_lmo/cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv";
const char* const kGtAsResults = "bop_results_lmo/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv";
const char* const kAllGt = "bop_results_lmo/unittest-minVisib0_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv";

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// ---------------------------------------------------------------------------------------------
// A dataset small enough to score by hand: object 1 is a cube of side 10 cm whose models_info
// declares a diameter of 10 cm; camera fx = fy = 500, 640 x 480.
//   image 1: instances A (visib 0.9), C (visib 0.02), B (visib 0.5) of object 1; target inst_count 2
//   image 2: one instance (visib 0.05); target inst_count 1
//   image 3: one instance D (visib 0.8); target inst_count 1
// With visib_gt_min = -1 the instances to find are A, B (the two most visible of image 1), image 2's
// and D: 4 targets. With visib_gt_min = 0.1: A, B and D.
const Eigen::Isometry3d kA = at(0.0, 0.0, 1.0), kB = at(0.2, 0.0, 1.0), kC = at(0.5, 0.0, 1.0), kD = at(0.0, 0.1, 1.0);

class SmallDataset : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path root = dir_.path();
    fs::create_directories(root / "models_eval");
    fs::create_directories(root / "test" / "000001");
    CameraIntrinsics camera;
    camera.fx = camera.fy = 500.0;
    camera.cx = 320.0;
    camera.cy = 240.0;
    io::write_camera_json((root / "camera.json").string(), camera);
    TriangleMesh cube;
    for (int i = 0; i < 8; ++i)
      cube.vertices.emplace_back(i & 1 ? 50.0f : -50.0f, i & 2 ? 50.0f : -50.0f, i & 4 ? 50.0f : -50.0f);
    io::write_ply((root / "models_eval" / "obj_000001.ply").string(), cube);
    io::ModelInfo info;
    info.diameter = 0.1;
    io::write_models_info((root / "models_eval" / "models_info.json").string(), {{1, info}});

    const auto gt = [](const Eigen::Isometry3d& T) { return io::GtPose{1, T}; };
    const auto visib = [](double v) {
      io::GtInfo i;
      i.visib_fract = v;
      return i;
    };
    const std::string scene = (root / "test" / "000001").string();
    io::write_scene_gt(scene + "/scene_gt.json", {{1, {gt(kA), gt(kC), gt(kB)}}, {2, {gt(kA)}}, {3, {gt(kD)}}});
    io::write_scene_gt_info(scene + "/scene_gt_info.json",
                            {{1, {visib(0.9), visib(0.02), visib(0.5)}}, {2, {visib(0.05)}}, {3, {visib(0.8)}}});
    io::SceneCamera sc;
    sc.camera = camera;
    io::write_scene_camera(scene + "/scene_camera.json", {{1, sc}, {2, sc}, {3, sc}});
    io::write_targets((root / "test_targets_bop19.json").string(), {{1, 1, 1, 2}, {1, 2, 1, 1}, {1, 3, 1, 1}});
  }

  std::string root() const { return dir_.path().string(); }
  std::string dir_file(const std::string& name) const { return dir_.file(name); }
  std::string results(const std::string& rows) const {
    const std::string path = dir_.file("results.csv");
    write_text(path, "scene_id,im_id,obj_id,score,R,t,time\n" + rows);
    return path;
  }
  Evaluation evaluate_rows(const std::string& rows, double visib_gt_min = -1.0) const {
    EvaluationParams params;
    params.visib_gt_min = visib_gt_min;
    return evaluate_results(load_evaluation_data(root(), params), read_result_rows(results(rows)));
  }

  // Rows of the results file (line 1 is the header):
  //   line 2: image 1, A exactly, score 0.9          -> evaluated, finds A
  //   line 3: image 1, C exactly, score 0.8          -> evaluated (top 2), C is not to be found
  //   line 4: image 1, B exactly, score 0.7          -> beyond inst_count 2: not evaluated
  //   line 5: image 2, exact, score 1                -> finds image 2's instance
  //   line 6: image 3, D shifted 12 mm along x       -> MSSD 0.12 d, MSPD 500 * 0.012 / 0.95 px
  //   line 7: image 99, not in the dataset           -> warning, not evaluated
  //   line 8: object 7, no model                     -> warning, not evaluated
  //   line 9: image 3, R scaled by 1.1, score 0.1    -> warning (not a rotation); beyond inst_count
  static std::string rows() {
    const std::string I = "1 0 0 0 1 0 0 0 1";
    return "1,1,1,0.9," + I +
           ",0 0 1000,0.5\n"
           "1,1,1,0.8," +
           I +
           ",500 0 1000,0.5\n"
           "1,1,1,0.7," +
           I +
           ",200 0 1000,0.5\n"
           "1,2,1,1.0," +
           I +
           ",0 0 1000,0.25\n"
           "1,3,1,0.6," +
           I +
           ",12 100 1000,0.25\n"
           "1,99,1,0.5," +
           I +
           ",0 0 1000,1.0\n"
           "1,3,7,0.5," +
           I +
           ",0 0 1000,0.25\n"
           "1,3,1,0.1,1.1 0 0 0 1.1 0 0 0 1.1,0 100 1000,0.25\n";
  }

 private:
  TempDir dir_;
};

TEST_F(SmallDataset, EveryFigureByHand) {
  const Evaluation ev = evaluate_rows(rows());
  EXPECT_EQ(ev.rows, 8);
  EXPECT_EQ(ev.rows_evaluated, 4);  // lines 2, 3, 5, 6
  EXPECT_EQ(ev.rows_not_evaluated, 4);
  EXPECT_EQ(ev.overall.targets, 4);
  // MSSD: lines 2 and 5 are exact, line 6 is 0.12 d off: found from threshold 0.15 d on.
  EXPECT_EQ(ev.overall.mssd.true_positives, (std::vector<long>{2, 2, 3, 3, 3, 3, 3, 3, 3, 3}));
  EXPECT_DOUBLE_EQ(ev.bop19_average_recall_mssd, (2 * 0.5 + 8 * 0.75) / 10);
  // MSPD: line 6 moves the cube's nearest corners (z = 0.95 m) by 500 * 0.012 / 0.95 = 6.3 px.
  EXPECT_EQ(ev.overall.mspd.true_positives, (std::vector<long>{2, 3, 3, 3, 3, 3, 3, 3, 3, 3}));
  EXPECT_DOUBLE_EQ(ev.bop19_average_recall_mspd, (0.5 + 9 * 0.75) / 10);
  EXPECT_FALSE(ev.bop19_average_recall_vsd.has_value());  // no depth images
  expect_contains(ev.vsd_reason, "depth");
  EXPECT_FALSE(ev.bop19_average_recall.has_value());
  // ADD(-S) < 0.1 d: lines 2 and 5; 5 cm / 5 deg: lines 2, 5, 6.
  EXPECT_DOUBLE_EQ(ev.overall.add_s_accuracy, 0.5);
  EXPECT_DOUBLE_EQ(ev.overall.cm_deg_accuracy, 0.75);
  // Pairing without threshold: B gets line 3's estimate (C, 0.3 m away, centres a diameter or more
  // apart: MSSD and ADD-S infinite). AUC of ADD-S up to 10 cm: (1 + 0 + 1 + 0.88) / 4.
  EXPECT_NEAR(ev.overall.adds_auc, 0.72, 1e-12);
  ASSERT_EQ(ev.outcomes.size(), 4u);
  EXPECT_EQ(ev.outcomes[0].line, 2u);
  EXPECT_EQ(ev.outcomes[1].gt_index, 2);
  EXPECT_EQ(ev.outcomes[1].line, 3u);
  EXPECT_TRUE(std::isinf(ev.outcomes[1].mssd_m));
  EXPECT_NEAR(ev.outcomes[1].translation_m, 0.3, 1e-15);
  EXPECT_NEAR(ev.outcomes[3].mspd_px, 500 * 0.012 / 0.95, 1e-9);
  EXPECT_NEAR(ev.outcomes[3].mssd_m, 0.012, 1e-15);
  // Medians over the four paired instances: translation (0, 0.3, 0, 0.012) -> 0.006.
  EXPECT_NEAR(ev.overall.median_translation_m, 0.006, 1e-15);
  EXPECT_EQ(ev.overall.median_rotation_deg, 0.0);
  // Times: images 1, 2, 3, 99 in order of appearance.
  EXPECT_DOUBLE_EQ(ev.bop19_average_time_per_image, (0.5 + 0.25 + 0.25 + 1.0) / 4);
  // Warnings name the lines.
  ASSERT_EQ(ev.warnings.size(), 3u);
  expect_contains(ev.warnings[0], "not in the dataset");
  expect_contains(ev.warnings[0], "line 7");
  expect_contains(ev.warnings[1], "without a model");
  expect_contains(ev.warnings[1], "line 8");
  expect_contains(ev.warnings[2], "not a rotation");
  expect_contains(ev.warnings[2], "line 9");
  ASSERT_EQ(ev.per_object.size(), 1u);
  EXPECT_EQ(ev.per_object[0].mssd.true_positives, ev.overall.mssd.true_positives);
}

TEST_F(SmallDataset, VisibGtMinAtOneTenthDropsTheBarelyVisibleInstances) {
  // Image 2's instance (visib 0.05) is no longer to be found: 3 targets, lines 2 and 6 find theirs.
  const Evaluation ev = evaluate_rows(rows(), 0.1);
  EXPECT_EQ(ev.overall.targets, 3);
  EXPECT_EQ(ev.overall.mssd.true_positives, (std::vector<long>{1, 1, 2, 2, 2, 2, 2, 2, 2, 2}));
  EXPECT_DOUBLE_EQ(ev.bop19_average_recall_mssd, (2.0 / 3.0 * 8 + 1.0 / 3.0 * 2) / 10);
}

TEST_F(SmallDataset, TheTopInstCountByScoreAreEvaluatedTiesInFileOrder) {
  const std::string I = "1 0 0 0 1 0 0 0 1";
  // Image 3 (inst_count 1): two rows with the same score; the first in the file is the one evaluated.
  const Evaluation first_wrong = evaluate_rows("1,3,1,0.5," + I + ",300 0 1000,1\n1,3,1,0.5," + I + ",0 100 1000,1\n");
  EXPECT_EQ(first_wrong.overall.mssd.true_positives[9], 0);
  const Evaluation first_right = evaluate_rows("1,3,1,0.5," + I + ",0 100 1000,1\n1,3,1,0.5," + I + ",300 0 1000,1\n");
  EXPECT_EQ(first_right.overall.mssd.true_positives[9], 1);
  // A higher score wins wherever it stands.
  const Evaluation higher = evaluate_rows("1,3,1,0.4," + I + ",300 0 1000,1\n1,3,1,0.5," + I + ",0 100 1000,1\n");
  EXPECT_EQ(higher.overall.mssd.true_positives[9], 1);
}

TEST_F(SmallDataset, BadInputIsNamedWithItsLine) {
  const std::string I = "1 0 0 0 1 0 0 0 1";
  const EvaluationData data = load_evaluation_data(root());
  // Two times for one image (the toolkit raises too).
  test::expect_error<FormatError>(
      [&] {
        evaluate_results(data,
                         read_result_rows(results("1,3,1,0.5," + I + ",0 0 1000,1\n1,3,1,0.4," + I + ",0 0 1000,2\n")));
      },
      {"line 3", "line 2", "image 3"});
  // Malformed rows: io::read_results_csv's errors with the line.
  test::expect_error<FormatError>([&] { read_result_rows(results("1,3,1,0.5,1 0 0 0 1 0 0 0,0 0 1000,1\n")); },
                                  {"line 2", "R has 8 values"});
  // A negative time anywhere: the average time is unknown (-1), as in the toolkit.
  EXPECT_EQ(evaluate_results(data, read_result_rows(results("1,3,1,0.5," + I + ",0 0 1000,-1\n")))
                .bop19_average_time_per_image,
            -1.0);
  // A target naming an object without a model.
  io::write_targets(dir_file("targets.json"), {{1, 1, 5, 1}});
  EvaluationParams params;
  params.targets_path = dir_file("targets.json");
  test::expect_error<FormatError>([&] { load_evaluation_data(root(), params); }, {"object 5", "no model"});
}

// ---------------------------------------------------------------------------------------------
// LM-O with the BOP toolkit's results files.

Evaluation evaluate_lmo(const std::string& results, const EvaluationParams& params) {
  return evaluate_results(load_evaluation_data(shared_data("lmo"), params), read_result_rows(shared_data(results)));
}

Evaluation evaluate_lmo(const std::string& results) {
  const EvaluationParams defaults;
  return evaluate_lmo(results, defaults);
}

// LM-O's whole test set (1445 targets): suites named *Slow run in the normal build only, not in the
// sanitizer stage (tests/CMakeLists.txt); SmallDataset.* runs the same code there.
TEST(LmoEvaluationSlow, MegaPoseMatchesTheBopToolkitExactly) {
  POSE6D_REQUIRE_DATA();
  EvaluationParams params;
  params.adds_auc = false;  // not needed here
  const Evaluation ev = evaluate_lmo(kMegaPose, params);
  // thodan/bop_toolkit, bop_toolkit_lib/tests/eval_bop19_pose_test.py, EXPECTED_OUTPUT["lmo_megaPose"]
  // (the official scores of https://bop.felk.cvut.cz/sub_info/4299/):
  //   "bop19_average_recall_mssd": 0.49411764705882344, "bop19_average_recall_mspd": 0.6067128027681661
  EXPECT_EQ(ev.bop19_average_recall_mssd, 0.49411764705882344);
  EXPECT_EQ(ev.bop19_average_recall_mspd, 0.6067128027681661);
  EXPECT_EQ(ev.overall.targets, 1445);
  EXPECT_EQ(ev.overall.mssd.true_positives, (std::vector<long>{140, 396, 589, 708, 791, 848, 886, 912, 932, 938}));
  EXPECT_EQ(ev.overall.mspd.true_positives, (std::vector<long>{387, 833, 900, 926, 941, 944, 949, 956, 961, 970}));
  EXPECT_EQ(ev.rows, 1645);
  EXPECT_EQ(ev.rows_evaluated, 1205);  // 1205 targets have estimates, one each (inst_count 1)
  EXPECT_TRUE(ev.warnings.empty());
  // Our figures beyond the toolkit's, pinned: ADD(-S) < 0.1 d, 5 cm / 5 deg, mean time per image.
  EXPECT_EQ(std::lround(ev.overall.add_s_accuracy * 1445), 643);
  EXPECT_EQ(std::lround(ev.overall.cm_deg_accuracy * 1445), 533);
  EXPECT_NEAR(ev.bop19_average_time_per_image, 39.737322992401126, 1e-12);
}

TEST(LmoEvaluationSlow, GroundTruthAsResultsHasZeroErrorAndFullRecall) {
  POSE6D_REQUIRE_DATA();
  const Evaluation ev = evaluate_lmo(kGtAsResults);
  ASSERT_EQ(ev.outcomes.size(), 1445u);
  long barely_visible = 0;
  for (const TargetOutcome& o : ev.outcomes) {
    ASSERT_NE(o.line, 0u) << "image " << o.im_id << " object " << o.obj_id;
    EXPECT_EQ(o.mssd_m, 0.0);
    EXPECT_EQ(o.mspd_px, 0.0);
    EXPECT_EQ(o.add_s_m, 0.0);
    EXPECT_EQ(o.adds_m, 0.0);
    EXPECT_EQ(o.rotation_deg, 0.0);
    EXPECT_EQ(o.translation_m, 0.0);
    barely_visible += o.visib_fract < 0.1 ? 1 : 0;
  }
  // 13 targets are visible below 10 %. eval_bop19_pose.py runs with visib_gt_min = -1: the
  // inst_count most visible instances of each target are to be found, these 13 included, and the
  // ground truth finds them: 1445 of 1445 (not 1432 of 1445).
  EXPECT_EQ(barely_visible, 13);
  EXPECT_EQ(ev.overall.targets, 1445);
  EXPECT_EQ(ev.overall.mssd.true_positives, std::vector<long>(10, 1445));
  EXPECT_EQ(ev.overall.mspd.true_positives, std::vector<long>(10, 1445));
  EXPECT_EQ(ev.bop19_average_recall_mssd, 1.0);
  EXPECT_EQ(ev.bop19_average_recall_mspd, 1.0);
  EXPECT_EQ(ev.overall.add_s_accuracy, 1.0);
  EXPECT_EQ(ev.overall.cm_deg_accuracy, 1.0);
  EXPECT_EQ(ev.overall.adds_auc, 1.0);
  EXPECT_EQ(ev.bop19_average_time_per_image, 1.0);
  // With visib_gt_min = 0.1 (the toolkit's other mode) those 13 are not targets: 1432 of 1432.
  EvaluationParams params;
  params.visib_gt_min = 0.1;
  params.adds_auc = false;
  const Evaluation visible = evaluate_lmo(kGtAsResults, params);
  EXPECT_EQ(visible.overall.targets, 1432);
  EXPECT_EQ(visible.overall.mssd.true_positives, std::vector<long>(10, 1432));
  EXPECT_EQ(visible.bop19_average_recall_mssd, 1.0);
}

TEST(LmoEvaluationSlow, EveryGroundTruthInstanceAsResults) {
  POSE6D_REQUIRE_DATA();
  // All 1517 instances, 72 of them of objects that are not targets in their image: not evaluated.
  EvaluationParams params;
  params.adds_auc = false;
  const Evaluation ev = evaluate_lmo(kAllGt, params);
  EXPECT_EQ(ev.rows, 1517);
  EXPECT_EQ(ev.rows_evaluated, 1445);
  EXPECT_EQ(ev.rows_not_evaluated, 72);
  EXPECT_EQ(ev.bop19_average_recall_mssd, 1.0);
  EXPECT_EQ(ev.bop19_average_recall_mspd, 1.0);
  EXPECT_TRUE(ev.warnings.empty());
}

TEST(LmoEvaluationSlow, VsdWhereTheDepthImageExists) {
  POSE6D_REQUIRE_DATA();
  // Only image 3 has its depth image: restricted to its 8 targets, VSD is computed.
  TempDir dir;
  std::vector<io::Target> image3;
  for (const io::Target& t : io::read_targets(shared_data("lmo/test_targets_bop19.json"))) {
    if (t.im_id == 3) image3.push_back(t);
  }
  ASSERT_EQ(image3.size(), 8u);
  io::write_targets(dir.file("targets.json"), image3);
  EvaluationParams params;
  params.targets_path = dir.file("targets.json");
  const Evaluation gt = evaluate_lmo(kGtAsResults, params);
  ASSERT_TRUE(gt.bop19_average_recall_vsd.has_value());
  EXPECT_EQ(gt.overall.vsd.true_positives, std::vector<long>(100, 8));
  EXPECT_EQ(*gt.bop19_average_recall_vsd, 1.0);
  EXPECT_EQ(*gt.bop19_average_recall, 1.0);
  // MegaPose on image 3: the can (object 5, 1.4 deg and 9 mm off) is found at nearly every tau and
  // threshold, the ape (object 1, turned 166 degrees and 35 cm off) at none.
  const Evaluation megapose = evaluate_lmo(kMegaPose, params);
  ASSERT_TRUE(megapose.bop19_average_recall_vsd.has_value());
  for (const Scores& s : megapose.per_object) {
    if (s.obj_id == 1) {
      EXPECT_EQ(s.vsd.average_recall(), 0.0);
    }
    if (s.obj_id == 5) {
      EXPECT_GT(s.vsd.average_recall(), 0.8);
    }
  }
  // Without the targets file restriction, 199 of 200 target images lack depth.
  EXPECT_FALSE(evaluate_lmo(kGtAsResults).bop19_average_recall_vsd.has_value());
}

}  // namespace
}  // namespace pose6d::evaluate
