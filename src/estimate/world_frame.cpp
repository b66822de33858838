#include "pose6d/estimate/world_frame.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::estimate {

CameraOnPlane camera_on_plane(const Eigen::Vector3d& normal, double d) {
  const double length = normal.norm();
  if (!normal.allFinite() || !(length > 0.0)) {
    throw InvalidArgument("camera_on_plane: the plane normal must be finite and non-zero");
  }
  if (!std::isfinite(d)) throw InvalidArgument("camera_on_plane: the plane offset d must be finite");
  Eigen::Vector3d n = normal / length;
  double height = d / length;
  if (std::abs(height) < 1e-9) {
    throw InvalidArgument("camera_on_plane: the camera centre lies on the plane (distance " + std::to_string(height) +
                          " m): no height, pitch or roll");
  }
  if (height < 0.0) n = -n, height = -height;  // the camera's side: n . 0 + d > 0

  const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // the optical axis, camera frame
  Eigen::Vector3d forward = axis - axis.dot(n) * n;
  if (forward.norm() < 1e-9) {
    const Eigen::Vector3d up_image = -Eigen::Vector3d::UnitY();
    forward = up_image - up_image.dot(n) * n;
  }
  forward.normalize();
  const Eigen::Vector3d left = n.cross(forward);

  CameraOnPlane c;
  // Columns: the world axes in the camera frame (R_cam_world); T_world_cam is its transpose, the camera
  // centre at height along z.
  Eigen::Matrix3d R_cam_world;
  R_cam_world.col(0) = forward;
  R_cam_world.col(1) = left;
  R_cam_world.col(2) = n;
  c.T_world_cam.linear() = R_cam_world.transpose();
  c.T_world_cam.translation() = Eigen::Vector3d(0.0, 0.0, height);
  c.height_m = height;
  // The optical axis z_cam points below the horizontal by asin(-z_cam . n).
  c.pitch_rad = std::asin(std::clamp(-n.z(), -1.0, 1.0));
  // The normal's projection onto the image plane is (0, -1) for a level camera; the camera turned by r
  // about z sees it at (-sin r, -cos r).
  c.roll_rad = std::hypot(n.x(), n.y()) < 1e-9 ? 0.0 : std::atan2(-n.x(), -n.y());
  return c;
}

}  // namespace pose6d::estimate
