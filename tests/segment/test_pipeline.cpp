// The preprocessing chain on synthetic frames: the demo's box scene and a stacked pair.
#include <gtest/gtest.h>

#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "scenes.hpp"

using namespace pose6d;
using namespace pose6d::geometry;
using namespace pose6d::segment;

namespace {

// Pixels of the box in the demo scene: those whose depth differs from the floor's.
Indices box_pixels(const synth::BoxScene& scene, const PointCloud& cloud) {
  const Eigen::Isometry3d T_cam_world = scene.T_world_cam.inverse();
  const Eigen::Vector3d n = T_cam_world.linear() * Eigen::Vector3d::UnitZ();
  const double d = -n.dot(T_cam_world.translation());
  Indices box;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    const double h = std::fabs(n.dot(Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i])) + d);
    if (h > 0.002) box.push_back(static_cast<std::uint32_t>(i));
  }
  return box;
}

}  // namespace

TEST(Preprocess, DemoBoxSceneOnePlaneOneObject) {
  const synth::BoxScene scene = synth::make_box_scene();
  const PointCloud cloud = depth_to_cloud(scene.depth, CameraIntrinsics::realsense_d435());
  for (const PreprocessParams& params : {PreprocessParams::standard(), PreprocessParams::fast(), PreprocessParams::accurate()}) {
    const PreprocessResult r = preprocess(cloud, params);
    ASSERT_TRUE(r.ok()) << r.message;
    // The floor's normal in the camera frame.
    const Eigen::Vector3f up = (scene.T_world_cam.inverse().linear() * Eigen::Vector3d::UnitZ()).cast<float>();
    const double angle = std::acos(std::min(1.0f, r.plane.plane.normal.dot(up))) * 180.0 / 3.14159265358979;
    EXPECT_LT(angle, 0.1);
    ASSERT_EQ(r.objects.size(), 1u);
    // The box, less its bottom centimetre (removed with the plane).
    const Indices box = box_pixels(scene, cloud);
    EXPECT_GT(test::iou(r.objects.clusters[0], box), 0.85);
    EXPECT_GT(r.times.total_ms, 0.0);
    EXPECT_LE(r.times.clip_ms + r.times.plane_ms + r.times.removal_ms + r.times.filter_ms + r.times.dbscan_ms +
                  r.times.breaks_ms + r.times.occlusion_ms,
              r.times.total_ms + 1e-9);
  }
}

TEST(Preprocess, ReusedResultAndThreadsGiveTheSameAnswer) {
  test::SceneParams sp;
  sp.noise_m = 0.001;
  const test::Scene s = test::render({{Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d(0.24, 0.18, 0.06), 0.3},
                                      {Eigen::Vector3d(0.01, 0.0, 0.11), Eigen::Vector3d(0.08, 0.06, 0.10), 0.9},
                                      {Eigen::Vector3d(-0.25, 0.2, 0.05), Eigen::Vector3d(0.1, 0.1, 0.1), 0.2}},
                                     sp);
  PreprocessParams params;
  params.seed = 7;
  PreprocessResult first;
  preprocess(s.cloud, params, first);
  ASSERT_TRUE(first.ok()) << first.message;
  EXPECT_EQ(first.objects.size(), 3u);  // the stacked pair split, and the third box
  PreprocessResult again = first;
  preprocess(s.cloud, params, again);  // into a used result
  EXPECT_EQ(again.objects.clusters, first.objects.clusters);
  params.threads = 2;
  const PreprocessResult two = preprocess(s.cloud, params);
  EXPECT_EQ(two.objects.clusters, first.objects.clusters);
  EXPECT_EQ(two.plane.plane.normal, first.plane.plane.normal);
  EXPECT_EQ(two.removal.plane, first.removal.plane);
}

TEST(Preprocess, ReasonsInsteadOfExceptions) {
  PointCloud empty;
  EXPECT_EQ(preprocess(empty).reason, Reason::too_few_points);

  // A bare floor: a plane, nothing on it.
  const test::Scene floor = test::render({});
  const PreprocessResult r = preprocess(floor.cloud);
  EXPECT_EQ(r.reason, Reason::nothing_found);
  EXPECT_TRUE(r.plane.ok());
  EXPECT_FALSE(r.message.empty());

  // Points with no plane among them.
  PointCloud line;
  for (int i = 0; i < 100; ++i) {
    line.x.push_back(0.01f * static_cast<float>(i));
    line.y.push_back(0.0f);
    line.z.push_back(1.0f);
  }
  line.width = 100;
  EXPECT_EQ(preprocess(line).reason, Reason::no_plane_found);

  PreprocessParams bad;
  bad.dbscan.eps_m = -1;
  EXPECT_THROW(preprocess(floor.cloud, bad), InvalidArgument);
  bad = {};
  bad.threads = 0;
  EXPECT_THROW(preprocess(floor.cloud, bad), InvalidArgument);
}
