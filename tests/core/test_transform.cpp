#include "pose6d/core/transform.hpp"

#include <gtest/gtest.h>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"

using namespace pose6d;

namespace {
Eigen::Isometry3d pose(double phi, double theta, double psi, double x, double y, double z) {
  return make_isometry(rotation_from_euler_xyz({phi, theta, psi}), {x, y, z});
}
}  // namespace

TEST(Transform, RobotChainMapsAnObjectPointThroughEveryFrame) {
  // [PointNetGrasp] eq. 2.6 with T_a_b mapping b -> a: a point fixed on the object, mapped sensor-side
  // then tcp-side then base-side by hand, must equal the chain's single transform.
  const Eigen::Isometry3d T_rob_tcp = pose(0.1, -0.4, 1.2, 0.5, 0.2, 0.9);
  const Eigen::Isometry3d T_tcp_cam = pose(0.0, 0.0, M_PI / 2, 0.03, 0.0, 0.08);
  const Eigen::Isometry3d T_cam_obj = pose(-0.7, 0.2, 0.3, 0.01, -0.05, 0.6);
  const Eigen::Vector3d p_obj(0.02, 0.01, -0.03);
  const Eigen::Vector3d p_cam = T_cam_obj * p_obj;
  const Eigen::Vector3d p_tcp = T_tcp_cam * p_cam;
  const Eigen::Vector3d p_rob = T_rob_tcp * p_tcp;
  EXPECT_LT((robot_from_object(T_rob_tcp, T_tcp_cam, T_cam_obj) * p_obj - p_rob).norm(), 1e-12);
  // The order matters: the reversed product is a different transform.
  EXPECT_GT(((T_cam_obj * T_tcp_cam * T_rob_tcp) * p_obj - p_rob).norm(), 1e-3);
}

TEST(Transform, WorldFromCameraIsPlaneIsoEq2) {
  // Camera 1 m above the world origin looking straight down (z_cam = -z_world).
  const Eigen::Isometry3d T_world_cam = make_isometry(rotation_from_euler_xyz({M_PI, 0, 0}), {0, 0, 1.0});
  const Eigen::Isometry3d T_cam_obj = make_isometry(Eigen::Matrix3d::Identity(), {0.1, 0.0, 0.8});
  const Eigen::Isometry3d T_world_obj = world_from_camera(T_world_cam, T_cam_obj);
  EXPECT_LT((T_world_obj.translation() - Eigen::Vector3d(0.1, 0.0, 0.2)).norm(), 1e-12);
}

TEST(Transform, DistancesBetweenPoses) {
  const Eigen::Isometry3d a = pose(0, 0, 0, 0, 0, 0);
  const Eigen::Isometry3d b = pose(0, 0, 0.25, 0.03, 0.04, 0);
  EXPECT_NEAR(rotation_distance(a, b), 0.25, 1e-12);
  EXPECT_NEAR(translation_distance(a, b), 0.05, 1e-12);
  EXPECT_EQ(rotation_distance(b, b), 0.0);
}

TEST(Transform, MakeIsometryRejectsBadInput) {
  EXPECT_THROW(make_isometry(2 * Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()), InvalidArgument);
  EXPECT_THROW(make_isometry(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, NAN, 0)), InvalidArgument);
}
