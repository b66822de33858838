#pragma once
// Rigid transforms. T_a_b maps a point from frame b to frame a: p_a = T_a_b * p_b (DESIGN.md).
#include <Eigen/Geometry>

namespace pose6d {

// Builds T from a rotation matrix and a translation (metres). Throws InvalidArgument if R is not a
// rotation or t is not finite.
Eigen::Isometry3d make_isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

// [PlaneIso] eq. 2: a point in the camera frame mapped to the world (global) frame, p_w = R p_c + t,
// where (R, t) is the camera's orientation and position in the world: T_world_obj = T_world_cam * T_cam_obj.
inline Eigen::Isometry3d world_from_camera(const Eigen::Isometry3d& T_world_cam, const Eigen::Isometry3d& T_cam_obj) {
  return T_world_cam * T_cam_obj;
}

// [PointNetGrasp] eq. 2.6, written with our left-to-right convention: the object in the robot base frame
// from the TCP pose in the base, the sensor pose on the TCP (hand-eye calibration) and the object
// pose in the sensor: T_rob_obj = T_rob_tcp * T_tcp_cam * T_cam_obj.
inline Eigen::Isometry3d robot_from_object(const Eigen::Isometry3d& T_rob_tcp, const Eigen::Isometry3d& T_tcp_cam,
                                           const Eigen::Isometry3d& T_cam_obj) {
  return T_rob_tcp * T_tcp_cam * T_cam_obj;
}

// Rotation distance between two poses: the angle of R_a^T R_b, radians in [0, pi].
double rotation_distance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
// Translation distance: |t_a - t_b|, metres.
double translation_distance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace pose6d
