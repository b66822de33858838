#include "pose6d/model/symmetry.hpp"

#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::model {

namespace {

// bop_toolkit_lib/transform.py rotation_matrix(angle, direction): the axis is normalised, then
// R = cos(angle) I + (1 - cos(angle)) d d^T + sin(angle) [d]x.
Eigen::Matrix3d rotation_about(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Vector3d d = axis / axis.norm();
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  Eigen::Matrix3d cross;
  cross << 0.0, -d.z(), d.y(), d.z(), 0.0, -d.x(), -d.y(), d.x(), 0.0;
  Eigen::Matrix3d R = c * Eigen::Matrix3d::Identity();
  R += (1.0 - c) * (d * d.transpose());
  R += s * cross;
  return R;
}

}  // namespace

Symmetries symmetries_of(const io::ModelInfo& info) { return {info.symmetries_discrete, info.symmetries_continuous}; }

std::vector<Eigen::Isometry3d> symmetry_transformations(const io::ModelInfo& info, double max_step) {
  return symmetry_transformations(symmetries_of(info), max_step);
}

std::vector<Eigen::Isometry3d> symmetry_transformations(const Symmetries& symmetries, double max_step) {
  if (!std::isfinite(max_step) || max_step <= 0.0) {
    throw InvalidArgument("symmetry_transformations: max_step must be finite and > 0, got " + std::to_string(max_step));
  }
  std::vector<Eigen::Isometry3d> discrete{Eigen::Isometry3d::Identity()};
  discrete.insert(discrete.end(), symmetries.discrete.begin(), symmetries.discrete.end());

  // (pi * diameter) / (max_step * diameter): the farthest vertex travels at most max_step * diameter.
  const int steps = static_cast<int>(std::ceil(M_PI / max_step));
  const double step = 2.0 * M_PI / steps;
  std::vector<Eigen::Isometry3d> continuous;
  for (const io::ContinuousSymmetry& symmetry : symmetries.continuous) {
    if (!(symmetry.axis.norm() > 0.0))
      throw InvalidArgument("symmetry_transformations: a continuous symmetry axis has zero length");
    for (int k = 0; k < steps; ++k) {
      Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
      C.linear() = rotation_about(symmetry.axis, k * step);
      C.translation() = -C.linear() * symmetry.offset + symmetry.offset;
      continuous.push_back(C);
    }
  }
  if (continuous.empty()) return discrete;

  std::vector<Eigen::Isometry3d> all;
  all.reserve(discrete.size() * continuous.size());
  for (const Eigen::Isometry3d& D : discrete) {
    for (const Eigen::Isometry3d& C : continuous) {
      Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
      S.linear() = C.linear() * D.linear();
      S.translation() = C.linear() * D.translation() + C.translation();
      all.push_back(S);
    }
  }
  return all;
}

}  // namespace pose6d::model
