#include "pose6d/learn/pose_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"

namespace pose6d::learn {

Eigen::Vector3d euler_target(const Eigen::Isometry3d& T_world_obj) {
  const EulerXYZ e = euler_xyz_from_rotation(T_world_obj.linear());
  return {e.phi, e.theta, e.psi};
}

Eigen::Vector3d translation_target(const Eigen::Isometry3d& T_cam_obj, const ObjectPoints& points) {
  if (!(points.radius_m > 0.0f)) {
    throw InvalidArgument("translation_target: the object's radius is " + std::to_string(points.radius_m) +
                          " m, it must be > 0");
  }
  return (T_cam_obj.translation() - points.centroid.cast<double>()) / static_cast<double>(points.radius_m);
}

bool psi_sign_defined(const model::ObjectModel& model) { return model.symmetries.continuous.empty(); }

Eigen::Matrix3d rotation_from_outputs(const Eigen::Vector3d& euler_abs_psi, bool psi_positive) {
  EulerXYZ e;
  e.phi = euler_abs_psi.x();
  e.theta = euler_abs_psi.y();
  e.psi = psi_positive ? std::abs(euler_abs_psi.z()) : -std::abs(euler_abs_psi.z());
  return rotation_from_euler_xyz(e);
}

LossSymmetries loss_symmetries(const model::ObjectModel& model) {
  LossSymmetries l;
  const auto& continuous = model.symmetries.continuous;
  if (continuous.empty()) {
    l.rotations.clear();
    for (const Eigen::Isometry3d& S : model.symmetry_transforms) l.rotations.push_back(S.linear());
    return l;
  }
  if (continuous.size() > 1) {
    throw InvalidArgument("loss_symmetries: model '" + model.name + "' has " + std::to_string(continuous.size()) +
                          " continuous symmetry axes, at most one is supported");
  }
  const double length = continuous.front().axis.norm();
  if (!(length > 0)) throw InvalidArgument("loss_symmetries: model '" + model.name + "' has a zero continuous axis");
  const Eigen::Vector3d a = continuous.front().axis / length;
  l.compared = std::sqrt(2.0) * a * a.transpose();
  for (const Eigen::Isometry3d& S : model.symmetries.discrete) l.rotations.push_back(S.linear());
  return l;
}

double rotation_error_rad(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt, const model::ObjectModel& model) {
  double best = M_PI;
  for (const Eigen::Isometry3d& S : model.symmetry_transforms) {
    const Eigen::Matrix3d D = R_est.transpose() * R_gt * S.linear();
    const double c = std::clamp((D.trace() - 1.0) / 2.0, -1.0, 1.0);
    best = std::min(best, std::acos(c));
  }
  return best;
}

}  // namespace pose6d::learn
