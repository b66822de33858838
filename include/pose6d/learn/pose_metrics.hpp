#pragma once
// What the pose networks are trained towards and scored by, torch-free: the targets of
// [PointNetGrasp] section 3.5 from a ground-truth pose, and the errors of Tables 4.4-4.6 (translation
// in metres, rotation in radians modulo the object's symmetries).
#include <Eigen/Geometry>
#include <vector>

#include "pose6d/learn/object_points.hpp"
#include "pose6d/model/object_model.hpp"

namespace pose6d::learn {

// (phi, theta, psi) of a pose's rotation, R = Rx(phi) Ry(theta) Rz(psi) ([PointNetGrasp] eq. 2.5); the
// networks take them of T_world_obj (PrimitiveSample::T_world_obj: Table C.2's angles).
Eigen::Vector3d euler_target(const Eigen::Isometry3d& T_world_obj);

// The translation network's target: the object's origin in the unit sphere's frame, (t - centroid) / r
// (eq. 3.8). Throws InvalidArgument for a radius that is not > 0.
Eigen::Vector3d translation_target(const Eigen::Isometry3d& T_cam_obj, const ObjectPoints& points);

// Whether the sign of psi means anything for the model: not for a shape with a continuous symmetry
// (a cylinder, two coaxial cylinders: any psi looks the same, [PointNetGrasp] section 4.3 says as
// much of its Table 4.3).
bool psi_sign_defined(const model::ObjectModel& model);

// The rotation of networks 2 and 3 together: (phi, theta, |psi|) with psi's sign.
Eigen::Matrix3d rotation_from_outputs(const Eigen::Vector3d& euler_abs_psi, bool psi_positive);

// What the 6D head's loss compares (rotation_6d.hpp): min over S in `rotations` of
// ||(R_pred - R_gt S) P||_F^2. A shape without a continuous symmetry: S runs over its symmetry
// transforms (ObjectModel::symmetry_transforms: the identity, the cuboid's half turns, the cube's
// 24) and P = I, so every pose that looks the same costs zero. A shape with a continuous symmetry
// about the axis a (the cylinders): only the axis means anything, so P = sqrt(2) a a^T compares R a
// with R_gt S a exactly, S over the identity and the declared discrete flips (not the 315
// discretised turns the error below takes); sqrt(2) makes a tilt of the axis by a small angle cost
// what a full rotation by it costs (2 angle^2 for both).
struct LossSymmetries {
  std::vector<Eigen::Matrix3d> rotations{Eigen::Matrix3d::Identity()};  // model frame, the identity first
  Eigen::Matrix3d compared = Eigen::Matrix3d::Identity();               // P
};
// Throws InvalidArgument naming the model for more than one continuous axis (none of the primitives
// has that) or an axis of zero length.
LossSymmetries loss_symmetries(const model::ObjectModel& model);

// The angle of R_est^T R_gt S minimised over the model's symmetry transforms S (model-frame;
// ObjectModel::symmetry_transforms, the identity first): radians in [0, pi].
double rotation_error_rad(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt, const model::ObjectModel& model);

}  // namespace pose6d::learn
