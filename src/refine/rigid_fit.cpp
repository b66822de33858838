#include "pose6d/refine/rigid_fit.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::refine {

void RigidFitParams::validate() const {
  require_param(std::isfinite(min_spread_m) && min_spread_m >= 0.0, "RigidFitParams.min_spread_m", "finite and >= 0",
                min_spread_m);
}

const char* rigid_fit_status_name(RigidFitStatus status) {
  switch (status) {
    case RigidFitStatus::ok:
      return "ok";
    case RigidFitStatus::too_few_points:
      return "too_few_points";
    case RigidFitStatus::degenerate:
      return "degenerate";
  }
  return "unknown";
}

namespace {

// The fit over n pairs given by accessors (source(k), target(k), weight(k)): one code for the
// checked full fit and RANSAC's unchecked subsets.
template <class Source, class Target, class Weight>
RigidFit fit(std::size_t n, Source source, Target target, Weight weight, const RigidFitParams& params) {
  RigidFit result;
  double weight_sum = 0.0;
  std::size_t used = 0;
  Eigen::Vector3d mean_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_d = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weight(k);
    if (w <= 0.0) continue;
    ++used;
    weight_sum += w;
    mean_s += w * source(k);
    mean_d += w * target(k);
  }
  if (used < 3) return result;  // too_few_points
  mean_s /= weight_sum;
  mean_d /= weight_sum;

  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();   // sum w (d - mu_d)(s - mu_s)^T
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();  // sum w (s - mu_s)(s - mu_s)^T
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weight(k);
    if (w <= 0.0) continue;
    const Eigen::Vector3d ds = source(k) - mean_s;
    cross.noalias() += w * (target(k) - mean_d) * ds.transpose();
    scatter.noalias() += w * ds * ds.transpose();
  }
  // Eigenvalues ascending: the middle one is the variance across the second main direction.
  const Eigen::Vector3d variances = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter / weight_sum,
                                                                                   Eigen::EigenvaluesOnly)
                                        .eigenvalues();
  result.spread_m = std::sqrt(std::max(variances(1), 0.0));
  if (!(result.spread_m > params.min_spread_m) || result.spread_m == 0.0) {
    result.status = RigidFitStatus::degenerate;
    return result;
  }

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  // [Umeyama]'s correction: flip the axis of the smallest singular value when U V^T is a reflection.
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixU() * D * svd.matrixV().transpose();
  result.T = Eigen::Isometry3d::Identity();
  result.T.linear() = R;
  result.T.translation() = mean_d - R * mean_s;

  double squared = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double w = weight(k);
    if (w <= 0.0) continue;
    squared += w * (result.T * source(k) - target(k)).squaredNorm();
  }
  result.rms_m = std::sqrt(squared / weight_sum);
  result.status = RigidFitStatus::ok;
  return result;
}

}  // namespace

RigidFit fit_rigid(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                   const std::vector<double>& weights, const RigidFitParams& params) {
  params.validate();
  if (source.size() != target.size()) {
    throw InvalidArgument("fit_rigid: source has " + std::to_string(source.size()) + " points but target has " +
                          std::to_string(target.size()));
  }
  if (!weights.empty() && weights.size() != source.size()) {
    throw InvalidArgument("fit_rigid: weights has " + std::to_string(weights.size()) + " values for " +
                          std::to_string(source.size()) + " point pairs (empty = all 1)");
  }
  for (std::size_t k = 0; k < source.size(); ++k) {
    if (!source[k].allFinite() || !target[k].allFinite()) {
      throw InvalidArgument("fit_rigid: point pair " + std::to_string(k) + " is not finite");
    }
    if (!weights.empty() && !(std::isfinite(weights[k]) && weights[k] >= 0.0)) {
      throw InvalidArgument("fit_rigid: weights[" + std::to_string(k) + "] must be finite and >= 0, got " +
                            param_value_text(weights[k]));
    }
  }
  return fit(
      source.size(), [&](std::size_t k) -> const Eigen::Vector3d& { return source[k]; },
      [&](std::size_t k) -> const Eigen::Vector3d& { return target[k]; },
      [&](std::size_t k) { return weights.empty() ? 1.0 : weights[k]; }, params);
}

RigidFit fit_rigid_subset(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                          const std::vector<std::uint32_t>& subset, const RigidFitParams& params) {
  params.validate();
  const std::size_t n = std::min(source.size(), target.size());
  for (const std::uint32_t k : subset) {
    if (k >= n) {
      throw InvalidArgument("fit_rigid_subset: index " + std::to_string(k) + " is out of range (" +
                            std::to_string(n) + " point pairs)");
    }
  }
  return fit(
      subset.size(), [&](std::size_t k) -> const Eigen::Vector3d& { return source[subset[k]]; },
      [&](std::size_t k) -> const Eigen::Vector3d& { return target[subset[k]]; }, [](std::size_t) { return 1.0; },
      params);
}

}  // namespace pose6d::refine
