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

// The angle of R_est^T R_gt S minimised over the model's symmetry transforms S (model-frame;
// ObjectModel::symmetry_transforms, the identity first): radians in [0, pi].
double rotation_error_rad(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt, const model::ObjectModel& model);

}  // namespace pose6d::learn
