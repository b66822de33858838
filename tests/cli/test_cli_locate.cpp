// pose6d locate's pictures (--overlay, --views) and sequences (a folder of depth frames with the
// moving-average pose filter), end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pose6d/core/rotation.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/io/pose_json.hpp"
#include "pose6d/refine/pose_filter.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::refine;
using namespace pose6d::geometry;
using pose6d::test::expect_contains;
using pose6d::test::run_cli;
using pose6d::test::TempDir;

namespace fs = std::filesystem;

namespace {

Eigen::Isometry3d pose_of(const nlohmann::json& rows) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>();
  return T;
}

std::vector<std::string> lines_with(const std::string& text, const std::string& part) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line))
    if (line.find(part) != std::string::npos) lines.push_back(line);
  return lines;
}

// The pipeline's half-turn choice, restated: of pose and pose turned half a turn about its z, the
// one nearer the reference.
Eigen::Isometry3d nearer(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& reference) {
  Eigen::Isometry3d turned = pose;
  turned.linear() = pose.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return rotation_angle_between(turned.linear(), reference.linear()) < rotation_angle_between(pose.linear(), reference.linear())
             ? turned
             : pose;
}

// One box frame and one synthetic 3-frame scene (a camera per frame: three different poses of
// the same object), made once for the suite.
class LocateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    // The analytic 200 x 120 x 80 mm box on a floor (what the first demo showed), written here so
    // that these tests do not depend on what `pose6d demo` shows.
    const synth::BoxScene scene = synth::make_box_scene();
    fs::create_directory(dir_->file("demo"));
    io::write_png16(dir_->file("demo/depth.png"), scene.depth);
    io::write_camera_json(dir_->file("demo/camera.json"), CameraIntrinsics::realsense_d435());
    PointCloud packed;
    depth_to_points(scene.depth, CameraIntrinsics::realsense_d435(), {}, packed);
    io::write_point_cloud(dir_->file("demo/cloud.ply"), packed);
    const auto s = run_cli("synth --out " + dir_->file("synth") + " --scenes 1 --images 3 --objects-per-scene 1 --sensor d435");
    ASSERT_EQ(s.exit_code, 0) << s.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static std::string demo_frame() { return "--depth " + file("demo/depth.png") + " --camera " + file("demo/camera.json"); }
  static std::string sequence() { return file("synth/test/000000/depth"); }
  static std::string synth_camera() { return " --camera " + file("synth/camera.json"); }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> LocateCli::dir_;

}  // namespace

TEST_F(LocateCli, HelpTeachesPicturesAndSequencesWithExamples) {
  const auto r = run_cli("locate --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* part : {"Example: pose6d locate", "--overlay", "--rgb", "--views", "--filter-window", "folder", "x red"})
    expect_contains(r.output, part);
}

TEST_F(LocateCli, OverlayColoursTheProjectedBoxCornersOnTheDepthInGrey) {
  TempDir out;
  const auto r = run_cli("locate " + demo_frame() + " --size 0.2,0.12 --json --overlay " + out.file("o.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["objects"].size(), 1u);
  const nlohmann::json& o = j["objects"][0];
  io::OverlayBox box;
  box.T_cam_obj = pose_of(o["T_cam_obj"]);
  box.size_m = Eigen::Vector3d(o["length_m"].get<double>(), o["width_m"].get<double>(), o["height_m"].get<double>());
  const ColorImage image = io::read_color(out.file("o.png"));
  ASSERT_EQ(image.width, 640);
  ASSERT_EQ(image.height, 480);
  const CameraIntrinsics camera;
  const io::Rgb colour = io::object_colour(0);
  for (const Eigen::Vector3d& c : io::box_corners(box)) {
    const int u = static_cast<int>(std::lround(camera.fx * c.x() / c.z() + camera.cx));
    const int v = static_cast<int>(std::lround(camera.fy * c.y() / c.z() + camera.cy));
    ASSERT_TRUE(u >= 0 && v >= 0 && u < 640 && v < 480);
    EXPECT_EQ((io::Rgb{image.at(u, v, 0), image.at(u, v, 1), image.at(u, v, 2)}), colour) << u << "," << v;
  }
  // The background is the depth in grey: the floor near the bottom edge, brighter than at the top.
  EXPECT_EQ(image.at(10, 470, 0), image.at(10, 470, 2));
  EXPECT_GT(image.at(10, 470, 0), image.at(10, 10, 0));
}

TEST_F(LocateCli, OverlayOnTheColourImageOfTheFrame) {
  TempDir out;
  const std::string depth = file("synth/test/000000/depth/000000.png"), rgb = file("synth/test/000000/rgb/000000.png");
  const auto r = run_cli("locate --depth " + depth + synth_camera() + " --rgb " + rgb + " --overlay " + out.file("o.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const ColorImage drawn = io::read_color(out.file("o.png")), original = io::read_color(rgb);
  std::size_t changed = 0, boxed = 0;
  for (std::size_t i = 0; i < drawn.data.size(); i += 3) {
    changed += drawn.data[i] != original.data[i] || drawn.data[i + 1] != original.data[i + 1] || drawn.data[i + 2] != original.data[i + 2];
    boxed += io::Rgb{drawn.data[i], drawn.data[i + 1], drawn.data[i + 2]} == io::object_colour(0);
  }
  EXPECT_GT(boxed, 100u);
  EXPECT_LT(changed, drawn.data.size() / 3 / 10);  // lines only; the photo is kept
}

TEST_F(LocateCli, ViewsAreWrittenAtTheirSizeWithPlaneAndObjectColours) {
  TempDir out;
  const auto r = run_cli("locate " + demo_frame() + " --views " + out.file("v"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"v_side.png", "v_top.png"}) {
    const ColorImage view = io::read_color(out.file(name));
    EXPECT_EQ(view.width, 800) << name;
    EXPECT_EQ(view.height, 600) << name;
    std::size_t plane = 0, object = 0;
    const io::CloudViewParams defaults;
    for (std::size_t i = 0; i < view.data.size(); i += 3) {
      const io::Rgb c{view.data[i], view.data[i + 1], view.data[i + 2]};
      plane += c == defaults.plane;
      object += c == io::object_colour(0);
    }
    EXPECT_GT(plane, 100u) << name;
    EXPECT_GT(object, 1000u) << name;
  }
  // An unorganised cloud has views too.
  const auto ply = run_cli("locate --cloud " + file("demo/cloud.ply") + " --views " + out.file("p"));
  ASSERT_EQ(ply.exit_code, 0) << ply.output;
  EXPECT_TRUE(fs::is_regular_file(out.file("p_top.png")));
}

TEST_F(LocateCli, SequenceOfThreeFramesPrintsThreeLinesAndTheFilteredMean) {
  const auto human = run_cli("locate --depth " + sequence() + synth_camera());
  ASSERT_EQ(human.exit_code, 0) << human.output;
  EXPECT_EQ(lines_with(human.output, ".png: ").size(), 3u) << human.output;
  expect_contains(human.output, "3/3 frames");  // the progress bar's last state
  expect_contains(human.output, "3 frames, 3 with an object, median");

  const auto r = run_cli("locate --depth " + sequence() + synth_camera() + " --json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json frames = nlohmann::json::parse(r.output);
  ASSERT_EQ(frames.size(), 3u);
  std::deque<Eigen::Isometry3d> aligned;
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  for (std::size_t n = 0; n < 3; ++n) {
    ASSERT_EQ(frames[n]["status"], "ok");
    const Eigen::Isometry3d raw = pose_of(frames[n]["raw"]["T_cam_obj"]);
    EXPECT_TRUE(raw.isApprox(pose_of(frames[n]["objects"][0]["T_cam_obj"])));
    aligned.push_back(aligned.empty() ? raw : nearer(raw, average_poses(aligned)));
    t_sum += raw.translation();
    const Eigen::Isometry3d filtered = pose_of(frames[n]["filtered"]["T_cam_obj"]);
    // Window 15 covers every frame so far: the filtered pose is the mean of all of them.
    EXPECT_LT((filtered.translation() - t_sum / static_cast<double>(n + 1)).norm(), 1e-9) << n;
    EXPECT_LT(rotation_angle_between(filtered.linear(), average_poses(aligned).linear()), 1e-9) << n;
    for (const char* stage : {"plane", "cluster", "total"}) EXPECT_TRUE(frames[n]["timings_ms"].contains(stage));
  }
  // The three cameras differ, so the mean is not any one frame's pose.
  EXPECT_GT((pose_of(frames[2]["filtered"]["T_cam_obj"]).translation() - pose_of(frames[2]["raw"]["T_cam_obj"]).translation()).norm(),
            1e-3);

  // Window 1 is no filter; window 2 averages the last two.
  const auto off = run_cli("locate --depth " + sequence() + synth_camera() + " --json -q --filter-window 1");
  ASSERT_EQ(off.exit_code, 0) << off.output;
  for (const auto& f : nlohmann::json::parse(off.output))
    EXPECT_TRUE(pose_of(f["filtered"]["T_cam_obj"]).isApprox(pose_of(f["raw"]["T_cam_obj"]), 1e-12));
  const auto two = run_cli("locate --depth " + sequence() + synth_camera() + " --json -q --filter-window 2");
  ASSERT_EQ(two.exit_code, 0) << two.output;
  const nlohmann::json w2 = nlohmann::json::parse(two.output);
  const Eigen::Vector3d mean12 =
      0.5 * (pose_of(w2[1]["raw"]["T_cam_obj"]).translation() + pose_of(w2[2]["raw"]["T_cam_obj"]).translation());
  EXPECT_LT((pose_of(w2[2]["filtered"]["T_cam_obj"]).translation() - mean12).norm(), 1e-9);
}

TEST_F(LocateCli, SequenceFrameWithoutAPlaneIsReportedAndLeavesTheFilterAlone) {
  TempDir seq;
  for (const char* name : {"000000.png", "000001.png", "000002.png"})
    fs::copy_file(fs::path(sequence()) / name, seq.path() / name);
  io::write_png16(seq.file("000001b.png"), DepthImage(640, 480, 1, 0));  // sorts between 000001 and 000002
  const auto human = run_cli("locate --depth " + seq.path().string() + synth_camera() + " --overlay " + seq.file("ov"));
  ASSERT_EQ(human.exit_code, 0) << human.output;
  const auto blank = lines_with(human.output, "000001b.png: ");
  ASSERT_EQ(blank.size(), 1u) << human.output;
  EXPECT_TRUE(blank[0].find("too few points") != std::string::npos || blank[0].find("no plane") != std::string::npos)
      << blank[0];
  expect_contains(human.output, "4 frames, 3 with an object");
  for (const char* name : {"000000.png", "000001b.png", "000002.png"}) EXPECT_TRUE(fs::is_regular_file(seq.file(std::string("ov/") + name)));

  const auto r = run_cli("locate --depth " + seq.path().string() + synth_camera() + " --json -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json frames = nlohmann::json::parse(r.output);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_NE(frames[2]["status"], "ok");
  EXPECT_TRUE(frames[2]["filtered"].is_null());
  EXPECT_TRUE(frames[2]["raw"].is_null());
  // The last frame's filtered translation is the mean of the three good frames.
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  for (std::size_t n : {0u, 1u, 3u}) t_sum += pose_of(frames[n]["raw"]["T_cam_obj"]).translation();
  EXPECT_LT((pose_of(frames[3]["filtered"]["T_cam_obj"]).translation() - t_sum / 3.0).norm(), 1e-9);
}

TEST_F(LocateCli, BadInputsAreNamedErrors) {
  TempDir empty;
  const auto none = run_cli("locate --depth " + empty.path().string());
  EXPECT_EQ(none.exit_code, 1) << none.output;
  expect_contains(none.output, empty.path().string());
  expect_contains(none.output, "no depth images");

  const auto unorganised = run_cli("locate --cloud " + file("demo/cloud.ply") + " --overlay " + empty.file("o.png"));
  EXPECT_EQ(unorganised.exit_code, 1) << unorganised.output;
  expect_contains(unorganised.output, "--overlay needs an organised input");
  expect_contains(unorganised.output, "cloud.ply");
  EXPECT_FALSE(fs::exists(empty.file("o.png")));

  // --rgb alone is an input of its own (the colour-edge split), no longer only the overlay's
  // background: a uniform image cuts nothing, so the demo box is found as without it.
  io::write_color(empty.file("grey.png"), ColorImage(640, 480, 3, 128));
  const auto rgb_alone = run_cli("locate " + demo_frame() + " --rgb " + empty.file("grey.png"));
  EXPECT_EQ(rgb_alone.exit_code, 0) << rgb_alone.output;
  expect_contains(rgb_alone.output, "object 1:");

  // A colour image of another size than the depth frame.
  io::write_color(empty.file("small.png"), ColorImage(320, 240, 3, 0));
  const auto small = run_cli("locate " + demo_frame() + " --rgb " + empty.file("small.png") + " --overlay " + empty.file("o.png"));
  EXPECT_EQ(small.exit_code, 1) << small.output;
  expect_contains(small.output, "small.png");
  expect_contains(small.output, "320x240");

  // A sequence whose --rgb folder lacks a frame's colour image.
  const auto missing = run_cli("locate --depth " + sequence() + synth_camera() + " --rgb " + empty.path().string() +
                               " --overlay " + empty.file("ov") + " -q");
  EXPECT_EQ(missing.exit_code, 1) << missing.output;
  expect_contains(missing.output, "000000.png");
}

// Without --world-from-camera, locate reports the camera's height, pitch and roll above the found
// plane and T_world_obj in the plane's frame; checked against the demo's own T_world_cam (floor z = 0,
// the box centre at the world origin, 40 mm up).
TEST(CliLocate, WorldFrameFromThePlaneWithoutAGivenCamera) {
  TempDir dir;
  ASSERT_EQ(run_cli("demo --scene box --out " + dir.file("d")).exit_code, 0);
  const std::string frame = "--depth " + dir.file("d/depth.png") + " --camera " + dir.file("d/camera.json");
  const auto r = run_cli("locate " + frame + " --size 0.2,0.12 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  const Eigen::Isometry3d truth = io::read_pose_json(dir.file("d/T_world_cam.json"));
  const nlohmann::json& c = j["camera_on_plane"];
  EXPECT_NEAR(c["height_m"].get<double>(), truth.translation().z(), 0.002);
  EXPECT_NEAR(c["pitch_deg"].get<double>(), std::asin(-truth.linear()(2, 2)) * 180 / M_PI, 0.3);
  EXPECT_NEAR(c["roll_deg"].get<double>(), std::atan2(-truth.linear()(2, 0), -truth.linear()(2, 1)) * 180 / M_PI, 0.3);
  ASSERT_EQ(j["objects"].size(), 1u);
  const Eigen::Isometry3d T = pose_of(j["objects"][0]["T_world_obj"]);
  // Height above the floor as in the demo's world; the distance from the camera's foot likewise.
  EXPECT_NEAR(T.translation().z(), 0.04, 0.002);
  EXPECT_NEAR(T.translation().head<2>().norm(), truth.translation().head<2>().norm(), 0.003);

  const auto text = run_cli("locate " + frame + " --size 0.2,0.12");
  ASSERT_EQ(text.exit_code, 0) << text.output;
  expect_contains(text.output, "camera above the plane: height ");
  expect_contains(text.output, "  world:  t = ");
  // With a given camera, that camera's frame, and no plane frame.
  const auto given = run_cli("locate " + frame + " --size 0.2,0.12 --json --world-from-camera " + dir.file("d/T_world_cam.json"));
  ASSERT_EQ(given.exit_code, 0) << given.output;
  EXPECT_FALSE(nlohmann::json::parse(given.output).contains("camera_on_plane"));
}
