// pose6d_node end to end: a real rosmaster on the loopback interface, the node as its own process,
// frames published as a camera driver does, and what the node publishes checked against the ground
// truth of rendered frames and against `pose6d locate --json` on the same frames, bit for bit.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "ros_harness.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::ros1::test;
using pose6d::test::run_cli;
using pose6d::test::shared_data;
using pose6d::test::TempDir;

namespace fs = std::filesystem;

namespace {

#define POSE6D_REQUIRE_ROS()                                                          \
  do {                                                                                \
    std::string why;                                                                  \
    if (!start_ros(why)) {                                                            \
      const char* req = std::getenv("POSE6D_REQUIRE_SHARED_DATA");                    \
      if (req != nullptr && std::string(req) == "1") FAIL() << "ROS is required: " << why; \
      GTEST_SKIP() << "ROS 1 not usable here: " << why;                               \
    }                                                                                 \
  } while (0)

Eigen::Isometry3d pose_of(const nlohmann::json& rows) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = rows[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<double>();
  return T;
}

Eigen::Isometry3d pose_of(const geometry_msgs::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

// Bit for bit: position the matrix's translation, orientation Eigen's quaternion of its rotation.
void expect_same_pose(const geometry_msgs::Pose& p, const Eigen::Isometry3d& T, const std::string& what) {
  const Eigen::Quaterniond q(Eigen::Matrix3d(T.linear()));
  EXPECT_EQ(p.position.x, T.translation().x()) << what;
  EXPECT_EQ(p.position.y, T.translation().y()) << what;
  EXPECT_EQ(p.position.z, T.translation().z()) << what;
  EXPECT_EQ(p.orientation.x, q.x()) << what;
  EXPECT_EQ(p.orientation.y, q.y()) << what;
  EXPECT_EQ(p.orientation.z, q.z()) << what;
  EXPECT_EQ(p.orientation.w, q.w()) << what;
}

SentFrame box_frame(const synth::BoxScene& scene, const CameraIntrinsics& camera, bool metres = false) {
  return {depth_message(scene.depth, metres), info_message(camera, scene.depth.width, scene.depth.height)};
}

// The box's centre (its frame is at the bottom face's centre) and the yaw error, modulo the box's
// half turn, of an estimated pose against the ground truth, from the scene's own poses.
double centre_error_m(const Eigen::Isometry3d& T_cam_obj, const synth::BoxScene& scene, double height_m) {
  return (T_cam_obj.translation() - scene.T_cam_box * Eigen::Vector3d(0, 0, height_m / 2)).norm();
}
double yaw_error_deg(const Eigen::Isometry3d& T_cam_obj, const synth::BoxScene& scene) {
  const Eigen::Vector3d x = (scene.T_world_cam * T_cam_obj).linear().col(0);
  const Eigen::Vector3d truth = scene.T_world_box.linear().col(0);
  double d = std::abs(std::atan2(x.y(), x.x()) - std::atan2(truth.y(), truth.x())) * 180 / M_PI;
  d = std::fmod(d, 180.0);
  return std::min(d, 180.0 - d);
}

::ros::Time stamp_at(int n) { return ::ros::Time(1000 + n, 0); }

class RosNode : public ::testing::Test {
 protected:
  void SetUp() override { POSE6D_REQUIRE_ROS(); }
  static std::string unique_ns() {
    static int n = 0;
    return "t" + std::to_string(++n);
  }
};

}  // namespace

TEST_F(RosNode, RenderedBoxMatchesTheGroundTruthOnEveryOutput) {
  NodeUnderTest node(unique_ns());
  const synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  const Received r = node.process(box_frame(scene, p.camera), stamp_at(1));
  ASSERT_TRUE(r.poses && r.detections);
  EXPECT_EQ(r.poses->header.frame_id, "camera_test");  // the camera's frame id is kept
  ASSERT_EQ(r.poses->poses.size(), 1u) << r.detections->dump();
  const Eigen::Isometry3d T = pose_of(r.poses->poses[0]);
  EXPECT_LT(centre_error_m(T, scene, p.height_m), 0.005);
  EXPECT_LT(yaw_error_deg(T, scene), 1.0);
  // The JSON: the same pose as a matrix, the box's extents, no covariance from the plane locator.
  const nlohmann::json& o = (*r.detections)["objects"][0];
  EXPECT_EQ((*r.detections)["status"], "ok");
  expect_same_pose(r.poses->poses[0], pose_of(o["T_cam_obj"]), "json");
  EXPECT_NEAR(o["extents_m"][0].get<double>(), p.length_m, 0.005);
  EXPECT_NEAR(o["extents_m"][1].get<double>(), p.width_m, 0.005);
  EXPECT_NEAR(o["extents_m"][2].get<double>(), p.height_m, 0.005);
  EXPECT_TRUE(o["covariance"].is_null());
  EXPECT_EQ(o["frame"], "object_0_0");
  // Per object: the pose with its (unknown: zero) covariance.
  ASSERT_EQ(r.object_poses.size(), 1u);
  EXPECT_EQ(r.object_poses[0].pose.pose, r.poses->poses[0]);
  for (double c : r.object_poses[0].pose.covariance) EXPECT_EQ(c, 0.0);
  // RViz: the last frame's boxes deleted, then one cube of the extents at the pose.
  ASSERT_TRUE(r.markers);
  ASSERT_EQ(r.markers->markers.size(), 2u);
  EXPECT_EQ(r.markers->markers[0].action, visualization_msgs::Marker::DELETEALL);
  EXPECT_EQ(r.markers->markers[1].type, visualization_msgs::Marker::CUBE);
  EXPECT_EQ(r.markers->markers[1].pose, r.poses->poses[0]);
  EXPECT_EQ(r.markers->markers[1].scale.x, o["extents_m"][0].get<double>());
  // Labels: the object's pixels (label 2) are the box's pixels of the rendering, within a few percent
  // (the locator drops the points near the floor).
  ASSERT_TRUE(r.labels);
  ASSERT_EQ(r.labels->encoding, sensor_msgs::image_encodings::TYPE_16UC1);
  std::size_t object_pixels = 0;
  for (std::size_t i = 0; i + 1 < r.labels->data.size(); i += 2) object_pixels += (r.labels->data[i] | r.labels->data[i + 1] << 8) == 2;
  EXPECT_EQ(object_pixels, o["points"].get<std::size_t>());
  EXPECT_NEAR(static_cast<double>(object_pixels), scene.box_pixels, 0.1 * scene.box_pixels);
  // The filtered pose of the first frame is the pose itself.
  ASSERT_TRUE(r.filtered);
  EXPECT_LT((pose_of(r.filtered->pose).translation() - T.translation()).norm(), 1e-12);

  // tf: object_0_0 in the camera's frame.
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  int n = 1;  // sent again until the listener, connecting now, has one
  while (++n < 100) {
    node.process(box_frame(scene, p.camera), stamp_at(n));
    if (buffer.canTransform("camera_test", "object_0_0", stamp_at(n), ::ros::Duration(0.1))) break;
  }
  ASSERT_TRUE(buffer.canTransform("camera_test", "object_0_0", stamp_at(n)));
  const auto t = buffer.lookupTransform("camera_test", "object_0_0", stamp_at(n));
  EXPECT_EQ(t.transform.translation.x, T.translation().x());
  EXPECT_EQ(t.transform.rotation.w, r.poses->poses[0].orientation.w);
}

#ifdef POSE6D_NODELET_LOADER
// The nodelet is the same PoseNode on a nodelet's node handles: the same topics and, for the same
// frames, the same outputs bit for bit as the process.
TEST_F(RosNode, TheNodeletPublishesWhatTheNodeDoes) {
  NodeUnderTest nodelet(unique_ns(), {"_preset:=fast"}, true);
  NodeUnderTest node_fast(unique_ns(), {"_preset:=fast"});
  synth::BoxSceneParams p;
  p.box_yaw_rad = 0.7;
  const synth::BoxScene scene = synth::make_box_scene(p);
  for (int n = 1; n <= 3; ++n) {
    const Received a = node_fast.process(box_frame(scene, p.camera), stamp_at(n));
    const Received b = nodelet.process(box_frame(scene, p.camera), stamp_at(n));
    ASSERT_TRUE(a.poses && b.poses && a.detections && b.detections) << nodelet.log();
    ASSERT_EQ(b.poses->poses.size(), 1u) << b.detections->dump();
    EXPECT_EQ(a.poses->poses, b.poses->poses);
    EXPECT_EQ((*a.detections)["objects"], (*b.detections)["objects"]);
    ASSERT_TRUE(b.filtered);
    EXPECT_EQ(a.filtered->pose, b.filtered->pose);
    EXPECT_LT(centre_error_m(pose_of(b.poses->poses[0]), scene, p.height_m), 0.005);
  }
  // Its private parameters are where the process's are (~preset given as _preset:=fast).
  ros::NodeHandle nh;
  std::string preset;
  ASSERT_TRUE(nh.getParam(nodelet.param("preset"), preset));
  EXPECT_EQ(preset, "fast");
}
#endif

TEST_F(RosNode, MetresAsFloatGiveTheSamePosesAsMillimetres) {
  NodeUnderTest node(unique_ns());
  synth::BoxSceneParams p;
  p.box_yaw_rad = 1.2;
  const synth::BoxScene scene = synth::make_box_scene(p);
  const Received mm = node.process(box_frame(scene, p.camera, false), stamp_at(1));
  const Received m = node.process(box_frame(scene, p.camera, true), stamp_at(2));
  ASSERT_TRUE(mm.poses && m.poses);
  ASSERT_EQ(mm.poses->poses.size(), 1u);
  ASSERT_EQ(m.poses->poses.size(), 1u);
  EXPECT_EQ(mm.poses->poses[0], m.poses->poses[0]);
  EXPECT_EQ((*mm.detections)["objects"], (*m.detections)["objects"]);
  EXPECT_LT(centre_error_m(pose_of(m.poses->poses[0]), scene, p.height_m), 0.005);
}

TEST_F(RosNode, SameAsTheCliOnSynthAndRealFramesBitForBit) {
  TempDir dir;
  const auto s = run_cli("synth --out " + dir.file("synth") + " --scenes 1 --images 3 --objects-per-scene 2 --sensor d435");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  struct Case {
    std::string depth, camera;
    int im_id = -1;
  };
  std::vector<Case> cases;
  for (const char* f : {"000000", "000001", "000002"})
    cases.push_back({dir.file("synth/test/000000/depth/") + f + ".png", dir.file("synth/camera.json")});
  if (pose6d::test::have_shared_data()) {
    for (const char* f : {"000000", "000005"})
      cases.push_back({shared_data(std::string("uoc/") + f + "-depth.png"), shared_data("uoc/camera_params.json")});
    cases.push_back({shared_data("lmo/test/000002/depth/000003.png"), shared_data("lmo/test/000002/scene_camera.json"), 3});
  } else {
    POSE6D_REQUIRE_DATA();  // the synthetic frames ran; the real ones need ../shared/data
  }
  NodeUnderTest node(unique_ns(), {"_filter_window:=1"});
  int n = 0;
  std::size_t objects = 0;
  for (const Case& c : cases) {
    const std::string im = c.im_id >= 0 ? " --im-id " + std::to_string(c.im_id) : "";
    const auto cli = run_cli("locate --depth " + c.depth + " --camera " + c.camera + im + " --json");
    ASSERT_EQ(cli.exit_code, 0) << cli.output;
    const nlohmann::json expected = nlohmann::json::parse(cli.output);
    const DepthImage depth = io::read_depth(c.depth);
    const CameraIntrinsics camera = io::read_camera(c.camera, c.im_id >= 0 ? std::optional<int>(c.im_id) : std::nullopt);
    ASSERT_EQ(camera.depth_scale, 1.0) << c.depth;  // 16UC1 is millimetres
    const Received r = node.process({depth_message(depth, false), info_message(camera, depth.width, depth.height)}, stamp_at(++n));
    ASSERT_TRUE(r.poses && r.detections) << c.depth;
    EXPECT_EQ((*r.detections)["status"], expected["status"]) << c.depth;
    ASSERT_EQ(r.poses->poses.size(), expected["objects"].size()) << c.depth;
    for (std::size_t k = 0; k < r.poses->poses.size(); ++k) {
      const nlohmann::json& e = expected["objects"][k];
      const nlohmann::json& o = (*r.detections)["objects"][k];
      EXPECT_EQ(o["T_cam_obj"], e["T_cam_obj"]) << c.depth << " object " << k;
      EXPECT_EQ(o["T_world_obj"], e["T_world_obj"]) << c.depth << " object " << k;
      EXPECT_EQ(static_cast<float>(o["extents_m"][0].get<double>()), e["length_m"].get<float>()) << c.depth;
      EXPECT_EQ(static_cast<float>(o["extents_m"][2].get<double>()), e["height_m"].get<float>()) << c.depth;
      EXPECT_EQ(o["points"], e["points"]) << c.depth;
      EXPECT_EQ(o["score"], e["score"]) << c.depth;
      expect_same_pose(r.poses->poses[k], pose_of(e["T_cam_obj"]), c.depth + " object " + std::to_string(k));
    }
    objects += r.poses->poses.size();
  }
  EXPECT_GE(objects, 3u);  // the synthetic frames have objects: the comparison compared poses

  // The filtered pose over the synthetic sequence: the CLI's moving average of the first object.
  NodeUnderTest filtered(unique_ns());  // ~filter_window 15, the CLI's default
  const auto cli = run_cli("locate --depth " + dir.file("synth/test/000000/depth") + " --camera " +
                           dir.file("synth/camera.json") + " --json -q");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const nlohmann::json frames = nlohmann::json::parse(cli.output);
  ASSERT_EQ(frames.size(), 3u);
  const CameraIntrinsics camera = io::read_camera(dir.file("synth/camera.json"));
  for (std::size_t k = 0; k < 3; ++k) {
    const DepthImage depth = io::read_depth(cases[k].depth);
    const Received r = filtered.process({depth_message(depth, false), info_message(camera, depth.width, depth.height)},
                                        stamp_at(static_cast<int>(k) + 1));
    ASSERT_FALSE(frames[k]["filtered"].is_null());
    ASSERT_TRUE(r.filtered) << k;
    expect_same_pose(r.filtered->pose, pose_of(frames[k]["filtered"]["T_cam_obj"]), "filtered " + std::to_string(k));
  }
}

TEST_F(RosNode, FramesWithoutAnObjectOrUnusableGiveAnEmptyPoseArray) {
  NodeUnderTest node(unique_ns());
  const CameraIntrinsics camera;
  // No depth at all, and a bare floor: no plane / nothing on it.
  const DepthImage none(640, 480, 1, 0);
  synth::BoxSceneParams floor_only;
  floor_only.height_m = 0.004;  // below the locator's 15 mm: a floor with nothing on it
  const synth::BoxScene bare = synth::make_box_scene(floor_only);
  int n = 0;
  for (const DepthImage* d : {&none, &bare.depth}) {
    const Received r = node.process({depth_message(*d, false), info_message(camera, 640, 480)}, stamp_at(++n));
    ASSERT_TRUE(r.poses && r.detections);
    EXPECT_TRUE(r.poses->poses.empty());
    EXPECT_TRUE((*r.detections)["objects"].empty());
    EXPECT_TRUE(r.object_poses.empty());
    ASSERT_TRUE(r.markers);
    EXPECT_EQ(r.markers->markers.size(), 1u);  // only the DELETEALL: the last boxes go
  }
  // A colour image sent as depth, and a camera_info of another size: an empty PoseArray, and the
  // JSON says why, naming the input.
  SentFrame wrong_encoding{depth_message(bare.depth, false), info_message(camera, 640, 480)};
  wrong_encoding.depth.encoding = sensor_msgs::image_encodings::RGB8;
  SentFrame wrong_size{depth_message(bare.depth, false), info_message(camera, 320, 240)};
  for (const auto& [frame, says] : {std::pair{wrong_encoding, "depth image: encoding 'rgb8'"},
                                    std::pair{wrong_size, "but camera_info says 320x240"}}) {
    const Received r = node.process(frame, stamp_at(++n));
    ASSERT_TRUE(r.poses && r.detections);
    EXPECT_TRUE(r.poses->poses.empty());
    EXPECT_EQ((*r.detections)["status"], "bad_input");
    pose6d::test::expect_contains((*r.detections)["message"].get<std::string>(), says);
  }
  EXPECT_TRUE(node.running());
}

TEST_F(RosNode, ABadParameterIsLoggedByNameAndTheLastGoodValueKept) {
  NodeUnderTest node(unique_ns(), {"_eps:=0.02"});
  const synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  const SentFrame frame = box_frame(scene, p.camera);
  ::ros::Time stamp = stamp_at(1);
  const Received before = node.process(frame, stamp);
  ASSERT_TRUE(before.poses && before.detections);
  ASSERT_EQ(before.poses->poses.size(), 1u);
  EXPECT_EQ((*before.detections)["params"]["eps"], "0.02");

  ::ros::param::set(node.param("eps"), -1.0);
  ASSERT_TRUE(node.wait_for_log("~eps = '-1': locate: eps must be > 0", frame, stamp)) << node.log();
  stamp += ::ros::Duration(0.001);
  const Received kept = node.process(frame, stamp);
  ASSERT_TRUE(kept.poses && kept.detections);
  EXPECT_EQ((*kept.detections)["params"]["eps"], "0.02");
  ASSERT_EQ(kept.poses->poses.size(), 1u);
  EXPECT_EQ(kept.poses->poses[0], before.poses->poses[0]);

  // The node's own parameters and the method's name, too.
  ::ros::param::set(node.param("filter_window"), -3);
  ASSERT_TRUE(node.wait_for_log("~filter_window: NodeParams: filter_window must be in [0, 10000]", frame, stamp)) << node.log();
  ::ros::param::set(node.param("method"), std::string("nope"));
  ASSERT_TRUE(node.wait_for_log("~method = 'nope'", frame, stamp)) << node.log();
  // A good value is taken up: the fast preset, the box still where it is.
  ::ros::param::set(node.param("preset"), std::string("fast"));
  for (int i = 0; i < 100; ++i) {
    stamp += ::ros::Duration(0.001);
    const Received r = node.process(frame, stamp);
    if (r.detections && (*r.detections)["params"].value("preset", "") == "fast") break;
  }
  const Received fast = node.received(stamp);
  ASSERT_TRUE(fast.detections);
  EXPECT_EQ((*fast.detections)["params"]["preset"], "fast");
  EXPECT_EQ((*fast.detections)["method"], "locate");
  ASSERT_EQ(fast.poses->poses.size(), 1u);
  EXPECT_LT(centre_error_m(pose_of(fast.poses->poses[0]), scene, p.height_m), 0.005);
  EXPECT_TRUE(node.running());
}

TEST_F(RosNode, ABadMethodAtStartIsLoggedAndTheDefaultRuns) {
  NodeUnderTest node(unique_ns(), {"_method:=nope"});
  const synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  const Received r = node.process(box_frame(scene, p.camera), stamp_at(1));
  ASSERT_TRUE(r.poses && r.detections);
  EXPECT_EQ((*r.detections)["method"], "locate");
  ASSERT_EQ(r.poses->poses.size(), 1u);
  EXPECT_LT(centre_error_m(pose_of(r.poses->poses[0]), scene, p.height_m), 0.005);
  pose6d::test::expect_contains(node.log(), "~method = 'nope'");
  pose6d::test::expect_contains(node.log(), "using 'locate'");
}

TEST_F(RosNode, ACameraInfoThatChangesIsFollowed) {
  NodeUnderTest node(unique_ns());
  synth::BoxSceneParams a;
  synth::BoxSceneParams b;
  b.camera.fx = b.camera.fy = 580.0;
  b.camera.cx = 330.5;
  b.camera.cy = 244.0;
  b.camera_distance_m = 0.8;
  int n = 0;
  for (const synth::BoxSceneParams& p : {a, b, a}) {
    const synth::BoxScene scene = synth::make_box_scene(p);
    const Received r = node.process(box_frame(scene, p.camera), stamp_at(++n));
    ASSERT_TRUE(r.poses);
    ASSERT_EQ(r.poses->poses.size(), 1u);
    EXPECT_LT(centre_error_m(pose_of(r.poses->poses[0]), scene, p.height_m), 0.005) << n;
  }
  pose6d::test::expect_contains(node.log(), "fx 580.000 fy 580.000 cx 330.500 cy 244.000");
}

TEST_F(RosNode, TWorldCamFromTfGivesTheObjectInTheWorld) {
  NodeUnderTest node(unique_ns(), {"_world_frame:=test_world"});
  const synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  tf2_ros::StaticTransformBroadcaster broadcaster;
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp_at(0);
  t.header.frame_id = "test_world";
  t.child_frame_id = "camera_test";
  const Eigen::Quaterniond q(scene.T_world_cam.linear());
  t.transform.translation.x = scene.T_world_cam.translation().x();
  t.transform.translation.y = scene.T_world_cam.translation().y();
  t.transform.translation.z = scene.T_world_cam.translation().z();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  broadcaster.sendTransform(t);
  Received r;
  for (int n = 1; n <= 100; ++n) {  // until the node's tf listener has the transform
    r = node.process(box_frame(scene, p.camera), stamp_at(n));
    if (r.detections && r.detections->contains("T_world_cam_from_tf")) break;
  }
  ASSERT_TRUE(r.detections && r.detections->contains("T_world_cam_from_tf")) << node.log();
  ASSERT_EQ((*r.detections)["objects"].size(), 1u);
  const Eigen::Isometry3d T_world_obj = pose_of((*r.detections)["objects"][0]["T_world_obj"]);
  EXPECT_LT((T_world_obj.translation() - scene.T_world_box * Eigen::Vector3d(0, 0, p.height_m / 2)).norm(), 0.005);
  EXPECT_GT(T_world_obj.linear().col(2).z(), std::cos(1.0 * M_PI / 180));  // z up, as the world's
}

TEST_F(RosNode, ABurstIsDroppedToTheNewestFrameNotQueued) {
  NodeUnderTest node(unique_ns());
  const synth::BoxSceneParams p;
  const SentFrame frame = box_frame(synth::make_box_scene(p), p.camera);
  const int sent = 30;
  for (int n = 1; n <= sent; ++n) {  // 500 Hz: far faster than a frame is processed
    node.publish(frame, stamp_at(n));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // The newest frame is answered; fewer frames than were sent; none waited longer than one frame's
  // processing (a growing queue would make the later ones wait for all before them).
  const Received last = node.wait_for(stamp_at(sent));
  ASSERT_TRUE(last.stats);
  const std::size_t answered = node.frames_received();
  EXPECT_LT(answered, static_cast<std::size_t>(sent));
  EXPECT_GE((*last.stats)["dropped"].get<int>(), 1);
  double longest_processing = 0, longest_wait = 0;
  for (int n = 1; n <= sent; ++n) {
    const Received r = node.received(stamp_at(n));
    if (!r.stats) continue;
    longest_processing = std::max(longest_processing, (*r.stats)["latency_ms"].get<double>() - (*r.stats)["queued_ms"].get<double>());
    longest_wait = std::max(longest_wait, (*r.stats)["queued_ms"].get<double>());
  }
  EXPECT_LE(longest_wait, longest_processing + 5.0) << answered << " answered";
}

TEST_F(RosNode, ColourWithinTheSlopIsUsed) {
  NodeUnderTest node(unique_ns(), {"_use_color:=true"});
  const synth::BoxSceneParams p;
  const SentFrame frame = box_frame(synth::make_box_scene(p), p.camera);
  sensor_msgs::Image color;
  color.width = 640;
  color.height = 480;
  color.encoding = sensor_msgs::image_encodings::BGR8;
  color.step = 640 * 3;
  color.data.assign(640 * 480 * 3, 128);
  ASSERT_TRUE(node.color_connected());
  node.publish_color(color, stamp_at(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the colour is in before the depth
  const Received with = node.process(frame, stamp_at(1));
  ASSERT_TRUE(with.stats);
  EXPECT_EQ((*with.stats)["without_color"], 0);
  // A colour image 1 s older than the depth is not used: counted.
  const Received stale = node.process(frame, stamp_at(2));
  ASSERT_TRUE(stale.stats && stale.poses);
  EXPECT_EQ((*stale.stats)["without_color"], 1);
  EXPECT_EQ(stale.poses->poses.size(), 1u);
}
