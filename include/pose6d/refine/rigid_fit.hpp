#pragma once
// The rigid motion that best maps one point set onto another in the weighted least-squares sense,
// by the singular value decomposition of the weighted cross-covariance ([Kabsch]), with
// [Umeyama]'s sign correction so that the result is a rotation, never a reflection:
//
//   minimise  sum_i w_i |R s_i + t - d_i|^2   over R in SO(3), t
//   mu_s, mu_d = weighted means;  C = sum_i w_i (d_i - mu_d)(s_i - mu_s)^T = U S V^T
//   R = U diag(1, 1, det(U V^T)) V^T,  t = mu_d - R mu_s            ([Umeyama], scale fixed to 1)
//
// Three points that are not on a line fix the motion; fewer, or points (nearly) on a line, leave a
// rotation about that line free. Those cases are results the caller tests for (RigidFitStatus),
// not exceptions: RANSAC draws such samples all the time and simply draws again.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace pose6d::refine {

struct RigidFitParams {
  // The source points must spread at least this far, metres, across their two main directions:
  // the smaller of the two largest weighted principal standard deviations. Below it they lie on a
  // line (or a point) within that tolerance and the rotation about the line is not determined.
  // 1e-4 m (0.1 mm) flags collinear samples from depth data, where points carry mm of noise. >= 0.
  double min_spread_m = 1e-4;
  // Throws InvalidArgument naming RigidFitParams, the field and its allowed range.
  void validate() const;
};

enum class RigidFitStatus {
  ok,
  too_few_points,  // fewer than 3 points with weight > 0
  degenerate,      // the source points lie on a line or coincide (RigidFitParams::min_spread_m)
};
const char* rigid_fit_status_name(RigidFitStatus status);  // "ok", "too_few_points", "degenerate"

struct RigidFit {
  RigidFitStatus status = RigidFitStatus::too_few_points;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // T_target_source; identity unless ok
  double rms_m = 0.0;       // weighted RMS of |T s_i - d_i| over the points used, metres (ok only)
  double spread_m = 0.0;    // the spread compared with min_spread_m, metres
  bool ok() const { return status == RigidFitStatus::ok; }
};

// T with T * source[i] ~ target[i]. weights: empty = all 1, else one per point, finite and >= 0
// (0 leaves a point out). Throws InvalidArgument for sizes that differ, a non-finite point or a
// negative or non-finite weight (naming the index), or bad params.
RigidFit fit_rigid(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                   const std::vector<double>& weights = {}, const RigidFitParams& params = {});

// The same on the pairs source[k], target[k] for k in `subset` (weights all 1), without checking the
// points again: what RANSAC calls for every sample. Throws InvalidArgument for an index out of range.
RigidFit fit_rigid_subset(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                          const std::vector<std::uint32_t>& subset, const RigidFitParams& params = {});

}  // namespace pose6d::refine
