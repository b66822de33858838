#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

#include "pose6d/core/stopwatch.hpp"
#include "pose6d/geometry/kdtree.hpp"
#include "pose6d/geometry/normals.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/registration/register_object.hpp"
#include "test_support.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;

// The largest distance between two points (brute force: the model has 12575).
double diameter(const PointCloud& c) {
  double best = 0.0;
  for (std::size_t i = 0; i < c.size(); i += 1)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      const double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j], dz = c.z[i] - c.z[j];
      best = std::max(best, dx * dx + dy * dy + dz * dz);
    }
  return std::sqrt(best);
}

// The median and 99th percentile of the distances from the model's points at T to the scene's nearest.
std::pair<double, double> nearest_scene_distances(const PointCloud& model, const Eigen::Isometry3d& T,
                                                  const geometry::KdTree& scene_tree) {
  std::vector<double> dist;
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(model.x[i], model.y[i], model.z[i]);
    dist.push_back(scene_tree.nearest(p.cast<float>()).distance);
  }
  std::sort(dist.begin(), dist.end());
  return {dist[dist.size() / 2], dist[dist.size() * 99 / 100]};
}

// PCL's milk carton (a scanned model, points only: normals estimated, facing its scan's viewpoint at
// the origin) found in the real Kinect scene treated as an unorganised cloud (KD-tree ICP), against
// the reference pose of ../shared/data/pcl/correspondence_grouping (3 decimals).
TEST(RegistrationSlow, PclMilkCartonInItsScene) {
  POSE6D_REQUIRE_DATA();
  PointCloud model_points = io::read_pcd(test::shared_data("pcl/correspondence_grouping/milk_model.pcd"));
  geometry::estimate_normals(model_points);
  PointCloud scene_cloud = io::read_pcd(test::shared_data("pcl/milk_cartoon_all_small_clorox.pcd"));
  scene_cloud.height = 1;  // as an unorganised cloud
  scene_cloud.width = static_cast<std::uint32_t>(scene_cloud.size());
  const double d = diameter(model_points);
  Stopwatch watch;
  const RegistrationModel model = make_registration_model(1, model_points, d);
  const double model_ms = watch.ms();
  watch.restart();
  const RegistrationScene scene = make_registration_scene(scene_cloud);
  const double scene_ms = watch.ms();
  watch.restart();
  const std::vector<ObjectPose> poses = register_object(model, scene);
  const double register_ms = watch.ms();
  ASSERT_FALSE(poses.empty());
  Eigen::Matrix3d R_ref;
  R_ref << 0.968, -0.148, 0.201, -0.146, -0.989, -0.023, 0.202, -0.007, -0.979;
  const Eigen::Vector3d t_ref(-0.171, -0.204, 0.043);
  const Eigen::Matrix3d R = poses[0].T_cam_obj.linear();
  const double angle_deg =
      std::acos(std::clamp(((R_ref.transpose() * R).trace() - 1.0) / 2.0, -1.0, 1.0)) * 180.0 / M_PI;
  const double shift_mm = (poses[0].T_cam_obj.translation() - t_ref).norm() * 1000.0;
  // The model is a copy of the carton's scene points (PCL cut it out of this scan), so the exact pose
  // puts every model point on a scene point: the distances to the nearest scene point (the
  // geometry stage's tree, not the registration's code) measure the pose.
  Eigen::Isometry3d T_ref = Eigen::Isometry3d::Identity();
  T_ref.linear() = R_ref;
  T_ref.translation() = t_ref;
  const auto ours = nearest_scene_distances(model_points, poses[0].T_cam_obj, *scene.tree);
  const auto ref = nearest_scene_distances(model_points, T_ref, *scene.tree);
  std::printf("milk: diameter %.1f mm; from the reference %.2f deg, %.2f mm; model points to the scene: median %.2f mm, "
              "99 %% %.2f mm (the reference pose's: %.2f, %.2f); model %.0f ms, scene %.0f ms, register %.0f ms\n",
              d * 1000, angle_deg, shift_mm, 1e3 * ours.first, 1e3 * ours.second, 1e3 * ref.first, 1e3 * ref.second,
              model_ms, scene_ms, register_ms);
  // Measured: 0.00 and 0.00 mm (the reference pose: 1.2 and 4.8 mm, as the data README says).
  EXPECT_LT(ours.first, 0.0005);
  EXPECT_LT(ours.second, 0.001);
  // The reference (PCL's correspondence grouping on 24 keypoint pairs, unrefined, 3 decimals) is
  // itself 2.45 deg and 14.8 mm from that exact pose, so the "within 2 deg and 5 mm of it"
  // is not what this asserts (docs/benchmarks.md); the pose is still the reference's neighbour.
  EXPECT_LT(angle_deg, 3.0);
  EXPECT_LT(shift_mm, 16.0);
}

}  // namespace
