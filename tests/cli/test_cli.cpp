// The pose6d executable end to end: exit codes, messages, files written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <vector>

#include <Eigen/Core>

#include <nlohmann/json.hpp>

#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::run_cli;
using pose6d::test::shared_data;
using pose6d::test::TempDir;

namespace {
bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}
const std::string kLmoDepth = "lmo/test/000002/depth/000003.png";

// A box from the demo's files: its centre and the yaw of its length axis on the table (world z up),
// degrees. Of the box's three axes the one nearest z is its height; the longer of the other two is
// its length (the ground truth's model axes come in any order; the locator's x is its length).
struct DemoBox {
  Eigen::Vector3d centre;
  double length = 0, width = 0, yaw_deg = 0;
};

DemoBox demo_box(const nlohmann::json& T_world_obj, const nlohmann::json& size_m) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t, size;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = T_world_obj[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>();
    t[r] = T_world_obj[static_cast<std::size_t>(r)][3].get<double>();
    size[r] = size_m[static_cast<std::size_t>(r)].get<double>();
  }
  int up = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(R(2, a)) > std::abs(R(2, up))) up = a;
  const int a = (up + 1) % 3, b = (up + 2) % 3;
  const int along = size[a] >= size[b] ? a : b;
  DemoBox box;
  box.centre = t;
  box.length = size[along];
  box.width = size[along == a ? b : a];
  box.yaw_deg = std::atan2(R(1, along), R(0, along)) * 180.0 / M_PI;
  return box;
}
}  // namespace

TEST(Cli, HelpExplainsEveryCommand) {
  const auto r = run_cli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* cmd : {"demo", "info", "cloud"}) EXPECT_TRUE(contains(r.output, cmd)) << r.output;
  const auto cloud = run_cli("cloud --help");
  EXPECT_EQ(cloud.exit_code, 0);
  for (const char* opt : {"--depth", "--camera", "--rgb", "--out", "--depth-scale", "millimetres", "metres", "d435"})
    EXPECT_TRUE(contains(cloud.output, opt)) << opt;
}

TEST(Cli, NoCommandOrUnknownOptionFails) {
  EXPECT_NE(run_cli("").exit_code, 0);
  EXPECT_NE(run_cli("cloud --frobnicate").exit_code, 0);
}

TEST(Cli, DemoLocatesTheSyntheticTabletopBoxesAndDrawsThem) {
  TempDir dir;
  const auto r = run_cli("demo --out " + dir.file("demo"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "ground truth")) << r.output;
  // The errors are computed here, from the files the demo wrote (its ground truth, its frame) and
  // `pose6d locate --json` on that frame, not read from what the demo prints about itself.
  const auto located = run_cli("locate --depth " + dir.file("demo/depth.png") + " --camera " + dir.file("demo/camera.json") +
                               " --world-from-camera " + dir.file("demo/T_world_cam.json") + " --json");
  ASSERT_EQ(located.exit_code, 0) << located.output;
  const nlohmann::json truth = nlohmann::json::parse(test::read_text(dir.file("demo/ground_truth.json")));
  const nlohmann::json found = nlohmann::json::parse(located.output);
  const nlohmann::json world_cam = nlohmann::json::parse(test::read_text(dir.file("demo/T_world_cam.json")));
  ASSERT_EQ(truth.size(), 3u);
  ASSERT_EQ(found["objects"].size(), 3u) << located.output;
  std::set<std::size_t> matched;
  std::vector<double> centre_mm, yaw_deg;
  for (const nlohmann::json& o : found["objects"]) {
    const DemoBox est = demo_box(o["T_world_obj"], {o["length_m"], o["width_m"], o["height_m"]});
    std::size_t best = 0;  // the ground-truth box nearest the estimate's centre
    for (std::size_t g = 1; g < truth.size(); ++g)
      if ((demo_box(truth[g]["T_world_obj"], truth[g]["size_m"]).centre - est.centre).norm() <
          (demo_box(truth[best]["T_world_obj"], truth[best]["size_m"]).centre - est.centre).norm())
        best = g;
    matched.insert(best);
    const DemoBox gt = demo_box(truth[best]["T_world_obj"], truth[best]["size_m"]);
    centre_mm.push_back((est.centre - gt.centre).norm() * 1e3);
    // The estimate's x axis is its length; a square footprint turns into itself after a quarter turn.
    const double period = std::abs(gt.length - gt.width) <= 1e-4 ? 90.0 : 180.0;
    const double d = std::fmod(std::abs(est.yaw_deg - gt.yaw_deg), period);
    yaw_deg.push_back(std::min(d, period - d));
  }
  EXPECT_EQ(matched.size(), 3u) << located.output;
  // The plane's normal, rotated into the world, against the table's +z (either sign: the locator
  // points it at the camera).
  Eigen::Matrix3d R_world_cam;
  for (int k = 0; k < 9; ++k) R_world_cam(k / 3, k % 3) = world_cam["R"][static_cast<std::size_t>(k)].get<double>();
  const Eigen::Vector3d n_cam(found["plane"]["normal"][0].get<double>(), found["plane"]["normal"][1].get<double>(),
                              found["plane"]["normal"][2].get<double>());
  const Eigen::Vector3d n_world = R_world_cam * n_cam;  // atan2, not acos: exact for angles near 0
  const double normal_deg = std::atan2(n_world.head<2>().norm(), std::abs(n_world.z())) * 180.0 / M_PI;
  // Measured on the demo's seed 0 (standard preset), boxes in the order located (largest first):
  // centre errors 1.239, 1.867, 0.779 mm (1.633, 2.392, 1.447 before the extents were measured on
  // the points smoothed along their rays, LocateParams::ray_smoothing_px), yaw errors 0.254, 0.619,
  // 0.172 deg, plane normal 0.0079 deg. The frame and the locator are seeded, so these are exact for
  // this code; each guard is about 10 % above its figure (room for floating-point order, not for a
  // worse locator).
  const double centre_guard_mm[] = {1.37, 2.06, 0.86}, yaw_guard_deg[] = {0.28, 0.68, 0.19};
  for (std::size_t k = 0; k < 3; ++k) {
    std::printf("[ demo     ] box %zu: centre error %.3f mm, yaw error %.3f deg\n", k, centre_mm[k], yaw_deg[k]);
    EXPECT_LT(centre_mm[k], centre_guard_mm[k]) << located.output;
    EXPECT_LT(yaw_deg[k], yaw_guard_deg[k]) << located.output;
  }
  std::printf("[ demo     ] plane normal error %.4f deg\n", normal_deg);
  EXPECT_LT(normal_deg, 0.0125);
  for (const char* f : {"depth.png", "rgb.png", "camera.json", "T_world_cam.json", "ground_truth.json", "cloud.ply", "overlay.png",
                        "side.png", "top.png", "bop/camera.json", "bop/test/000000/scene_gt.json"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / "demo" / f)) << f;
  const ColorImage overlay = io::read_color(dir.file("demo/overlay.png"));
  EXPECT_EQ(overlay.width, 640);
  EXPECT_EQ(overlay.height, 480);
  // A second run into the same folder replaces its files (and its bop/ dataset).
  EXPECT_EQ(run_cli("demo --out " + dir.file("demo")).exit_code, 0);
}

TEST(Cli, DemoBoxSceneWritesAFrameThatTheOtherCommandsRead) {
  TempDir dir;
  const auto r = run_cli("demo --scene box --out " + dir.file("demo"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "T_cam_box")) << r.output;
  // The demo locates the box with both footprint methods and prints its error against the truth.
  std::size_t at = 0;
  int reports = 0;
  while ((at = r.output.find("error vs ground truth: centre ", at)) != std::string::npos) {
    double centre_mm = 1e9, yaw_deg = 1e9;
    ASSERT_EQ(std::sscanf(r.output.c_str() + at, "error vs ground truth: centre %lf mm, yaw %lf deg", &centre_mm, &yaw_deg), 2);
    EXPECT_LT(centre_mm, 2.0);
    EXPECT_LT(yaw_deg, 0.5);
    ++reports;
    ++at;
  }
  EXPECT_EQ(reports, 2) << r.output;
  for (const char* f : {"depth.png", "camera.json", "T_world_cam.json", "T_cam_box_gt.json", "cloud.ply"})
    EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / "demo" / f)) << f;
  const auto cloud = run_cli("cloud --depth " + dir.file("demo/depth.png") + " --camera " + dir.file("demo/camera.json") +
                             " --out " + dir.file("c.pcd"));
  ASSERT_EQ(cloud.exit_code, 0) << cloud.output;
  const PointCloud c = io::read_point_cloud(dir.file("c.pcd"));
  EXPECT_EQ(c.width, 640u);
  EXPECT_EQ(c.height, 480u);
  const auto bad = run_cli("demo --scene moon --out " + dir.file("x"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_TRUE(contains(bad.output, "--scene")) << bad.output;
}

TEST(Cli, CloudOnLmoKeepsEveryMeasuredPixel) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string depth = shared_data(kLmoDepth);
  const auto r = run_cli("cloud --depth " + depth + " --camera " + shared_data("lmo/camera.json") + " --out " +
                         dir.file("lmo.pcd"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const DepthImage d = io::read_depth(depth);
  std::size_t nonzero = 0;
  for (auto v : d.data) nonzero += v != 0;
  const PointCloud organised = io::read_point_cloud(dir.file("lmo.pcd"));
  EXPECT_TRUE(organised.is_organised());
  EXPECT_EQ(organised.count_valid(), nonzero);
  EXPECT_EQ(nonzero, 291323u);
  // PLY holds the valid points only, with colour when --rgb is given.
  const auto ply = run_cli("cloud --depth " + depth + " --camera " + shared_data("lmo/camera.json") + " --rgb " +
                           shared_data("lmo/test/000002/rgb/000003.png") + " --out " + dir.file("lmo.ply"));
  ASSERT_EQ(ply.exit_code, 0) << ply.output;
  const PointCloud colour = io::read_point_cloud(dir.file("lmo.ply"));
  EXPECT_EQ(colour.size(), nonzero);
  EXPECT_TRUE(colour.has_color());
}

TEST(Cli, CloudErrorsNameTheInputAndExitNonZero) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string depth = shared_data(kLmoDepth);
  const std::string camera = shared_data("lmo/camera.json");
  const std::string rgb = shared_data("lmo/test/000002/rgb/000003.png");
  auto expect_failure = [&](const std::string& args, const std::vector<std::string>& needles) {
    const auto r = run_cli(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_LT(r.exit_code, 128) << "crashed: " << args << "\n" << r.output;
    for (const auto& n : needles) EXPECT_TRUE(contains(r.output, n)) << args << "\n---\n" << r.output;
  };
  expect_failure("cloud --depth " + dir.file("none.png") + " --camera " + camera + " --out " + dir.file("o.ply"),
                 {"none.png"});
  expect_failure("cloud --depth " + rgb + " --camera " + camera + " --out " + dir.file("o.ply"), {rgb, "16-bit"});
  test::write_text(dir.file("zero.json"), R"({"fx":0,"fy":500,"cx":320,"cy":240,"width":640,"height":480})");
  expect_failure("cloud --depth " + depth + " --camera " + dir.file("zero.json") + " --out " + dir.file("o.ply"),
                 {"zero.json", "fx"});
  test::write_text(dir.file("small.json"), R"({"fx":500,"fy":500,"cx":160,"cy":120,"width":320,"height":240})");
  expect_failure("cloud --depth " + depth + " --camera " + dir.file("small.json") + " --out " + dir.file("o.ply"),
                 {"320x240", "640x480"});
  test::write_text(dir.file("bad.json"), R"({"fx": 500,)");
  expect_failure("cloud --depth " + depth + " --camera " + dir.file("bad.json") + " --out " + dir.file("o.ply"),
                 {"bad.json", "malformed JSON"});
  expect_failure("cloud --depth " + depth + " --camera " + camera + " --out " + dir.file("o.xyz"), {"o.xyz"});
  TempDir tiny;
  io::write_color(tiny.file("tiny.png"), ColorImage(8, 8, 3, 0));
  expect_failure("cloud --depth " + depth + " --camera " + camera + " --rgb " + tiny.file("tiny.png") + " --out " +
                     dir.file("o.ply"),
                 {"tiny.png", "8x8"});
}

TEST(Cli, InfoDescribesRealFiles) {
  POSE6D_REQUIRE_DATA();
  const auto mosd = run_cli("info " + shared_data("mosd/test/test0.pcd"));
  ASSERT_EQ(mosd.exit_code, 0) << mosd.output;
  EXPECT_TRUE(contains(mosd.output, "organised 640x480")) << mosd.output;
  EXPECT_TRUE(contains(mosd.output, "0:118002 1:162732 20:16630 30:9836")) << mosd.output;
  const auto depth = run_cli("info " + shared_data(kLmoDepth));
  EXPECT_TRUE(contains(depth.output, "291323 valid pixels")) << depth.output;
  const auto csv = run_cli("info " + shared_data("bop_results_lmo/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv"));
  EXPECT_TRUE(contains(csv.output, "1445 estimates")) << csv.output;
  const auto gt = run_cli("info " + shared_data("lmo/test/000002/scene_gt.json"));
  EXPECT_TRUE(contains(gt.output, "1517 instances")) << gt.output;
  const auto model = run_cli("info " + shared_data("lmo/models/obj_000001.ply"));
  EXPECT_TRUE(contains(model.output, "5841 vertices")) << model.output;
  const auto dataset = run_cli("info " + shared_data("lmo"));
  ASSERT_EQ(dataset.exit_code, 0) << dataset.output;
  EXPECT_TRUE(contains(dataset.output, "scene 2: 200 annotated images, 1517 instances, 1 depth images")) << dataset.output;
  EXPECT_TRUE(contains(dataset.output, "8 objects")) << dataset.output;
}

TEST(Cli, InfoErrors) {
  TempDir dir;
  const auto missing = run_cli("info " + dir.file("nothing.pcd"));
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_TRUE(contains(missing.output, "nothing.pcd")) << missing.output;
  test::write_text(dir.file("cut.pcd"), "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n");
  const auto cut = run_cli("info " + dir.file("cut.pcd"));
  EXPECT_NE(cut.exit_code, 0);
  EXPECT_LT(cut.exit_code, 128);
  EXPECT_TRUE(contains(cut.output, "cut.pcd")) << cut.output;
}

TEST(Cli, MalformedResultsAndTruncatedMeshesAreNamedErrors) {
  TempDir dir;
  test::write_text(dir.file("r.csv"),
                   "scene_id,im_id,obj_id,score,R,t,time\n2,3,1,0.9,1 0 0 0 1 0 0 0 1,0 0 500,0.1\n2,3,1,0.9,1 0 0 0 1 0 0 0,0 0 500,0.1\n");
  const auto csv = run_cli("info " + dir.file("r.csv"));
  EXPECT_NE(csv.exit_code, 0);
  EXPECT_LT(csv.exit_code, 128);
  EXPECT_TRUE(contains(csv.output, "r.csv")) << csv.output;
  EXPECT_TRUE(contains(csv.output, "line 3")) << csv.output;
  test::write_text(dir.file("m.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
                                      "property float y\nproperty float z\nend_header\n\x01\x02\x03");
  const auto ply = run_cli("info " + dir.file("m.ply"));
  EXPECT_NE(ply.exit_code, 0);
  EXPECT_LT(ply.exit_code, 128);
  EXPECT_TRUE(contains(ply.output, "m.ply")) << ply.output;
}

TEST(Cli, LocateReportsTheDemoBoxAsJsonAndLabels) {
  TempDir dir;
  ASSERT_EQ(run_cli("demo --scene box --out " + dir.file("d")).exit_code, 0);
  const std::string frame = "--depth " + dir.file("d/depth.png") + " --camera " + dir.file("d/camera.json");
  const auto r = run_cli("locate " + frame + " --world-from-camera " + dir.file("d/T_world_cam.json") +
                         " --size 0.2,0.12 --json --labels " + dir.file("labels.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["objects"].size(), 1u);
  const auto& T = j["objects"][0]["T_world_obj"];
  // The demo box's centre is at the world origin, 40 mm above the floor.
  EXPECT_NEAR(T[0][3].get<double>(), 0.0, 0.002);
  EXPECT_NEAR(T[1][3].get<double>(), 0.0, 0.002);
  EXPECT_NEAR(T[2][3].get<double>(), 0.04, 0.002);
  EXPECT_NEAR(j["objects"][0]["height_m"].get<double>(), 0.08, 0.002);
  for (const char* stage : {"deproject", "plane", "removal", "cluster", "pose", "total"})
    EXPECT_TRUE(j["timings_ms"].contains(stage)) << stage;
  const DepthImage labels = io::read_depth(dir.file("labels.png"));
  std::size_t plane = 0, object = 0;
  for (auto v : labels.data) plane += v == 1, object += v == 2;
  EXPECT_EQ(object, j["objects"][0]["points"].get<std::size_t>());
  EXPECT_EQ(plane, j["plane"]["points"].get<std::size_t>());

  const auto bad = run_cli("locate " + frame + " --size 0.2");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_TRUE(contains(bad.output, "size must be 2 comma-separated numbers, got '0.2'")) << bad.output;
  const auto both = run_cli("locate " + frame + " --cloud " + dir.file("d/cloud.ply"));
  EXPECT_NE(both.exit_code, 0);
}

TEST(Cli, LocatePresetsAndThreadsFindTheSameBoxes) {
  TempDir dir;
  ASSERT_EQ(run_cli("demo --out " + dir.file("d")).exit_code, 0);
  const std::string frame = "locate --depth " + dir.file("d/depth.png") + " --camera " + dir.file("d/camera.json") + " --json";
  const auto standard = run_cli(frame);
  ASSERT_EQ(standard.exit_code, 0) << standard.output;
  const nlohmann::json s = nlohmann::json::parse(standard.output);
  for (const char* options : {" --preset fast", " --preset accurate", " --threads 2", " --decimation 1 --max-iterations 500"}) {
    const auto r = run_cli(frame + options);
    ASSERT_EQ(r.exit_code, 0) << options << "\n" << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    ASSERT_EQ(j["objects"].size(), s["objects"].size()) << options;
    for (std::size_t k = 0; k < s["objects"].size(); ++k)  // the same boxes, within a few millimetres
      for (int row = 0; row < 3; ++row)
        EXPECT_NEAR(j["objects"][k]["T_cam_obj"][row][3].get<double>(), s["objects"][k]["T_cam_obj"][row][3].get<double>(), 0.006)
            << options;
  }
  // Threads never change the answer.
  EXPECT_EQ(nlohmann::json::parse(run_cli(frame + " --threads 2").output)["objects"], s["objects"]);
  const auto bad = run_cli(frame + " --preset quick");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_TRUE(contains(bad.output, "--preset")) << bad.output;
}
