// pose6d register end to end: a frame rendered by pose6d synth, found by its models (BOP folder,
// point-cloud folders), --json's fields, --overlay, the model cache, bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "pose6d/io/bop.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/model/surface_sampling.hpp"
#include "pose6d/registration/ppf_cache.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_contains;
using pose6d::test::run_cli;
using pose6d::test::TempDir;

namespace fs = std::filesystem;

namespace {

// One Kinect frame of one primitive on a table, made once by pose6d synth (our renderer).
class RegisterCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const auto s = run_cli("synth --out " + dataset() + " --scenes 1 --images 1 --objects-per-scene 1 --sensor kinect");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    const auto gt = io::read_scene_gt(dataset() + "/test/000000/scene_gt.json");
    ASSERT_EQ(gt.at(0).size(), 1u);
    truth_ = gt.at(0)[0];
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string dataset() { return dir_->file("D"); }
  // The frame, its models and the options that keep a test fast: only the object in view, every
  // 40th reference point; frame_only() without the models.
  static std::string frame_args() { return frame_only() + " --models " + dataset(); }
  static std::string frame_only() {
    return "--depth " + dataset() + "/test/000000/depth/000000.png --camera " + dataset() +
           "/test/000000/scene_camera.json --im-id 0 --objects " + std::to_string(truth_.obj_id) +
           " --reference-step 40";
  }
  static std::string cache_file() { return registration::ppf_cache_path(dataset() + "/models/pose6d_cache", truth_.obj_id); }
  // The JSON after any warnings (run_cli joins stderr to stdout).
  static nlohmann::json json_of(const std::string& output) {
    const auto start = output.find("{\n");
    EXPECT_NE(start, std::string::npos) << output;
    return nlohmann::json::parse(output.substr(start == std::string::npos ? 0 : start));
  }
  // The found pose's origin against the truth, metres (the primitives' symmetries keep the origin,
  // their bounding-box centre, where it is).
  static double translation_error(const nlohmann::json& object) {
    Eigen::Vector3d t;
    for (int r = 0; r < 3; ++r) t[r] = object["T_cam_obj"][r][3].get<double>();
    return (t - truth_.T_cam_obj.translation()).norm();
  }
  static std::unique_ptr<TempDir> dir_;
  static io::GtPose truth_;
};
std::unique_ptr<TempDir> RegisterCli::dir_;
io::GtPose RegisterCli::truth_;

}  // namespace

TEST_F(RegisterCli, HelpTeachesWithTheLmoExample) {
  const auto r = run_cli("register --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* part : {"Example: pose6d register", "lmo/test/000002/depth/000003.png", "--im-id 3", "score",
                           "not a probability", "--cache", "--instances", "--threads", "--objects", "--overlay", "--json",
                           "point model", "depth_scale"})
    expect_contains(r.output, part);
  expect_contains(run_cli("--help").output, "register");
}

TEST_F(RegisterCli, FindsTheRenderedObjectAndJsonHasTheFields) {
  fs::remove_all(dataset() + "/models/pose6d_cache");
  const auto r = run_cli("register " + frame_args() + " --json --overlay " + dir_->file("overlay.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = json_of(r.output);
  ASSERT_FALSE(j["objects"].empty()) << r.output;
  const nlohmann::json& o = j["objects"][0];
  EXPECT_EQ(o["obj_id"], truth_.obj_id);
  EXPECT_LT(translation_error(o), 0.005) << o.dump();
  ASSERT_EQ(o["T_cam_obj"].size(), 4u);
  EXPECT_EQ(o["T_cam_obj"][3], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
  EXPECT_GE(o["score"].get<double>(), 0.0);
  EXPECT_LE(o["score"].get<double>(), 1.0);
  ASSERT_EQ(o["covariance"].size(), 6u);
  ASSERT_EQ(o["covariance"][0].size(), 6u);
  EXPECT_GT(o["covariance"][0][0].get<double>(), 0.0);  // a variance
  EXPECT_GT(o["icp"]["iterations"].get<int>(), 0);
  EXPECT_GT(o["icp"]["rms_m"].get<double>(), 0.0);
  EXPECT_LT(o["icp"]["rms_m"].get<double>(), 0.005);
  EXPECT_GT(o["icp"]["inlier_fraction"].get<double>(), 0.5);
  for (const char* t : {"model_files", "models", "scene", "match", "refine", "verify", "total"}) EXPECT_TRUE(j["timings_ms"].contains(t)) << t;
  EXPECT_GT(j["timings_ms"]["match"].get<double>(), 0.0);
  ASSERT_EQ(j["searched"].size(), 1u);
  EXPECT_EQ(j["searched"][0]["model"]["cache"], "built");  // next to the models: a writable folder
  EXPECT_TRUE(fs::is_regular_file(cache_file()));

  // The overlay: the frame's size, the outline in the first object's colour.
  const ColorImage overlay = io::read_color(dir_->file("overlay.png"));
  EXPECT_EQ(overlay.width, 640);
  int coloured = 0;
  for (int v = 0; v < overlay.height; ++v)
    for (int u = 0; u < overlay.width; ++u)
      coloured += overlay.at(u, v, 0) != overlay.at(u, v, 1) || overlay.at(u, v, 1) != overlay.at(u, v, 2);  // not grey
  EXPECT_GT(coloured, 100);

  // The second run reads the cache, and prints the short table by default.
  const auto again = run_cli("register " + frame_args());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  expect_contains(again.output, "obj_id");
  expect_contains(again.output, "1 loaded from the cache, 0 built");
}

TEST_F(RegisterCli, CorruptOrForeignCacheIsRebuiltWithAWarning) {
  ASSERT_EQ(run_cli("register " + frame_args()).exit_code, 0);
  ASSERT_TRUE(fs::is_regular_file(cache_file()));
  {  // a byte of the table flipped
    std::fstream f(cache_file(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(cache_file()) / 2));
    f.put('\x7f');
  }
  auto r = run_cli("register " + frame_args() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "warning: " + cache_file());
  expect_contains(r.output, "corrupt model cache");
  nlohmann::json j = json_of(r.output);
  EXPECT_EQ(j["searched"][0]["model"]["cache"], "rebuilt");
  ASSERT_FALSE(j["objects"].empty());
  EXPECT_LT(translation_error(j["objects"][0]), 0.005);

  {  // another format version
    std::fstream f(cache_file(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);
    const std::uint32_t version = 77;
    f.write(reinterpret_cast<const char*>(&version), sizeof version);
  }
  r = run_cli("register " + frame_args() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "model cache of format version 77");
  j = json_of(r.output);
  EXPECT_EQ(j["searched"][0]["model"]["cache"], "rebuilt");
  EXPECT_EQ(json_of(run_cli("register " + frame_args() + " --json").output)["searched"][0]["model"]["cache"], "loaded");
}

TEST_F(RegisterCli, PointCloudModelFoldersWork) {
  // The object's surface as points in metres, without faces: a PLY with normals, a PCD without.
  const TriangleMesh mesh = io::read_ply_mesh(dataset() + "/models/obj_" + [] {
    char id[8];
    std::snprintf(id, sizeof id, "%06d", truth_.obj_id);
    return std::string(id);
  }() + ".ply", 0.001);
  const PointCloud points = model::sample_surface(mesh, 4000, 9);
  TempDir ply_dir, pcd_dir, cache;
  const std::string name = "obj_" + std::string(6 - std::to_string(truth_.obj_id).size(), '0') + std::to_string(truth_.obj_id);
  io::write_ply(ply_dir.file(name + ".ply"), points);
  PointCloud bare = points;
  bare.nx.clear(), bare.ny.clear(), bare.nz.clear();
  io::write_pcd(pcd_dir.file(name + ".pcd"), bare);
  for (const TempDir* dir : {&ply_dir, &pcd_dir}) {
    const auto r = run_cli("register " + frame_only() + " --models " + dir->path().string() + " --scale 1 --cache " +
                           cache.path().string() + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = json_of(r.output);
    ASSERT_FALSE(j["objects"].empty()) << dir->path();
    EXPECT_EQ(j["objects"][0]["obj_id"], truth_.obj_id);
    EXPECT_LT(translation_error(j["objects"][0]), 0.005) << dir->path();
  }
}

TEST_F(RegisterCli, EstimateMethodRegisterUsesTheSameCache) {
  fs::remove_all(dataset() + "/models/pose6d_cache");
  const std::string args = "estimate -q --dataset " + dataset() + " --method register --objects " +
                           std::to_string(truth_.obj_id) + " --reference-step 40 --out " + dir_->file("r.csv");
  auto r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::is_regular_file(cache_file())) << r.output;
  const std::vector<io::BopResult> rows = io::read_results_csv(dir_->file("r.csv"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_LT((rows[0].t_mm / 1000.0 - truth_.T_cam_obj.translation()).norm(), 0.005);
  fs::resize_file(cache_file(), fs::file_size(cache_file()) - 8);  // cut short
  r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "pose6d estimate: warning: " + cache_file() + ": corrupt model cache");
  EXPECT_EQ(io::read_results_csv(dir_->file("r.csv")).size(), 1u);
  r = run_cli(args);  // rewritten: no warning now
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

TEST_F(RegisterCli, AReadOnlyModelsFolderIsNotWrittenAndSaysSo) {
  TempDir ro;
  fs::copy(dataset() + "/models", ro.file("models"));
  fs::permissions(ro.file("models"), fs::perms::owner_read | fs::perms::owner_exec);
  const auto r = run_cli("register " + frame_only() + " --models " + ro.file("models"));
  fs::permissions(ro.file("models"), fs::perms::owner_all);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "read-only, so the model tables are built on every run (give --cache DIR");
  expect_contains(r.output, "0 loaded from the cache, 1 built");
  EXPECT_FALSE(fs::exists(ro.file("models/pose6d_cache")));
}

TEST_F(RegisterCli, BadInputsAreClearErrors) {
  TempDir empty;
  auto r = run_cli("register " + frame_only() + " --models " + empty.path().string());
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "holds no .ply, .obj or .pcd model");
  r = run_cli("register --depth " + empty.file("missing.png") + " --camera x.json --models " + dataset());
  EXPECT_NE(r.exit_code, 0);
  expect_contains(r.output, "missing.png");
  r = run_cli("register --camera " + dataset() + "/camera.json --models " + dataset());
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "give exactly one of --depth and --cloud");
  r = run_cli("register --depth " + dataset() + "/test/000000/depth/000000.png --camera " + dataset() +
              "/camera.json --models " + dataset() + " --objects 99");
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "99");
  test::write_text(empty.file("obj_000001.ply"), "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n");
  r = run_cli("register " + frame_only() + " --models " + empty.path().string());
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "obj_000001.ply");
  r = run_cli("register --cloud " + empty.file("obj_000001.ply") + " --models " + dataset() + " --overlay o.png");
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "--overlay needs --depth");
}
