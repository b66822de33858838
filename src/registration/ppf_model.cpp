// The model side of the point-pair features: Vidal's normal-aware sampling and the table of every
// model pair under its quantised feature ([Drost10] sec. 3.2, [Vidal18] sec. 2.1).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/registration/ppf.hpp"
#include "ppf_feature.hpp"

namespace pose6d::registration {

void PpfModelParams::validate() const {
  require_param(std::isfinite(sampling_rel) && sampling_rel > 0.0 && sampling_rel <= 1.0, "PpfModelParams.sampling_rel",
                "in (0, 1]", sampling_rel);
  require_param(std::isfinite(distance_step_rel) && distance_step_rel > 0.0 && distance_step_rel <= 1.0,
                "PpfModelParams.distance_step_rel", "in (0, 1]", distance_step_rel);
  require_param(std::isfinite(angle_step_deg) && angle_step_deg >= 1.0 && angle_step_deg <= 90.0,
                "PpfModelParams.angle_step_deg", "in [1, 90]", angle_step_deg);
  require_param(std::isfinite(alpha_step_deg) && alpha_step_deg >= 11.25 && alpha_step_deg <= 90.0,
                "PpfModelParams.alpha_step_deg", "in [11.25, 90]", alpha_step_deg);
  require_param(std::isfinite(normal_split_deg) && normal_split_deg >= 0.0 && normal_split_deg <= 180.0,
                "PpfModelParams.normal_split_deg", "in [0, 180]", normal_split_deg);
}

namespace {

bool finite_normal(const PointCloud& c, std::size_t i) {
  return std::isfinite(c.nx[i]) && std::isfinite(c.ny[i]) && std::isfinite(c.nz[i]);
}

}  // namespace

PointCloud normal_aware_sample(const PointCloud& cloud, double voxel_m, double normal_split_deg) {
  if (!cloud.has_normals() || cloud.nx.size() != cloud.size()) {
    throw InvalidArgument("normal_aware_sample: the cloud has no normals (estimate them first: geometry::estimate_normals)");
  }
  if (!std::isfinite(voxel_m) || voxel_m <= 0.0) {
    throw InvalidArgument("normal_aware_sample: voxel must be finite and > 0, got " + param_value_text(voxel_m));
  }
  const double inv = 1.0 / voxel_m;
  // (voxel key, index), sorted: each run of equal keys is one voxel, in a fixed order.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i) || !finite_normal(cloud, i)) continue;
    const double c[3] = {std::floor(cloud.x[i] * inv), std::floor(cloud.y[i] * inv), std::floor(cloud.z[i] * inv)};
    std::uint64_t key = 0;
    bool in_range = true;
    for (double ci : c) {
      if (std::abs(ci) >= (1 << 20)) in_range = false;
      key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(ci) + (1 << 20));
    }
    if (in_range) keyed.emplace_back(key, static_cast<std::uint32_t>(i));
  }
  std::sort(keyed.begin(), keyed.end());

  const float cos_split = static_cast<float>(std::cos(normal_split_deg * M_PI / 180.0));
  PointCloud out;
  out.nx.reserve(keyed.size());
  std::vector<std::uint32_t> kept_in_voxel;
  for (std::size_t begin = 0; begin < keyed.size();) {
    std::size_t end = begin;
    kept_in_voxel.clear();
    for (; end < keyed.size() && keyed[end].first == keyed[begin].first; ++end) {
      const std::uint32_t i = keyed[end].second;
      bool distinct = true;
      for (std::uint32_t k : kept_in_voxel) {
        const float c = cloud.nx[i] * cloud.nx[k] + cloud.ny[i] * cloud.ny[k] + cloud.nz[i] * cloud.nz[k];
        if (c >= cos_split) {
          distinct = false;
          break;
        }
      }
      if (!distinct) continue;
      kept_in_voxel.push_back(i);
      out.x.push_back(cloud.x[i]);
      out.y.push_back(cloud.y[i]);
      out.z.push_back(cloud.z[i]);
      out.nx.push_back(cloud.nx[i]);
      out.ny.push_back(cloud.ny[i]);
      out.nz.push_back(cloud.nz[i]);
    }
    begin = end;
  }
  out.width = static_cast<std::uint32_t>(out.x.size());
  out.height = 1;
  return out;
}

PpfModel::PpfModel(const PointCloud& points, double diameter_m, const PpfModelParams& params)
    : params_(params), diameter_m_(diameter_m) {
  params.validate();
  if (!points.has_normals() || points.nx.size() != points.size()) {
    throw InvalidArgument("PpfModel: the model points have no normals (a mesh's surface samples have them; estimate "
                          "them for a scanned model: geometry::estimate_normals)");
  }
  if (!std::isfinite(diameter_m) || diameter_m <= 0.0) {
    throw InvalidArgument("PpfModel: diameter must be finite and > 0 metres, got " + param_value_text(diameter_m));
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points.valid(i) || !finite_normal(points, i)) {
      throw InvalidArgument("PpfModel: model point " + std::to_string(i) + " has a non-finite coordinate or normal");
    }
  }
  points_ = normal_aware_sample(points, params.sampling_rel * diameter_m, params.normal_split_deg);
  const std::size_t n = points_.size();
  if (n < 3) {
    throw InvalidArgument("PpfModel: too few model points: " + std::to_string(points.size()) + " given, " +
                          std::to_string(n) + " after the sampling at " + param_value_text(params.sampling_rel) +
                          " of the diameter (at least 3)");
  }

  distance_step_m_ = params.distance_step_rel * diameter_m;
  // A pair is at most one diameter apart (plus the sampling's rounding): bins up to that, one spare.
  distance_bins_ = static_cast<int>(std::ceil(1.0 / params.distance_step_rel)) + 2;
  angle_bins_ = static_cast<int>(std::ceil(180.0 / params.angle_step_deg - 1e-9));
  alpha_bins_ = static_cast<int>(std::ceil(360.0 / params.alpha_step_deg - 1e-9));
  const float inv_d = static_cast<float>(1.0 / distance_step_m_);
  const float inv_a = static_cast<float>(180.0 / (params.angle_step_deg * M_PI));

  std::vector<Eigen::Vector3f> p(n), nrm(n);
  to_local_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = {points_.x[i], points_.y[i], points_.z[i]};
    nrm[i] = Eigen::Vector3f(points_.nx[i], points_.ny[i], points_.nz[i]).normalized();
    to_local_[i] = detail::to_local_frame(p[i], nrm[i]);
  }

  // Every ordered pair under its key, then a counting sort by key into offsets_ / entries_.
  std::vector<std::pair<int, Entry>> keyed;
  keyed.reserve(n * (n - 1));
  const int n_keys = distance_bins_ * angle_bins_ * angle_bins_ * angle_bins_;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const Eigen::Vector3f d = p[j] - p[i];
      const float dist = d.norm();
      if (dist <= 0.0f) continue;
      const detail::FeatureBins f = detail::feature_bins(nrm[i], nrm[j], d, dist, inv_d, inv_a);
      const int b0 = std::min(static_cast<int>(f.f[0]), distance_bins_ - 1);
      const int b1 = std::min(static_cast<int>(f.f[1]), angle_bins_ - 1);
      const int b2 = std::min(static_cast<int>(f.f[2]), angle_bins_ - 1);
      const int b3 = std::min(static_cast<int>(f.f[3]), angle_bins_ - 1);
      const Eigen::Vector3f v = to_local_[i].linear() * d;
      keyed.push_back({detail::feature_key(b0, b1, b2, b3, angle_bins_),
                       Entry{static_cast<std::uint32_t>(i), detail::pair_alpha(v)}});
    }
  }
  offsets_.assign(static_cast<std::size_t>(n_keys) + 1, 0);
  for (const auto& [key, e] : keyed) ++offsets_[static_cast<std::size_t>(key) + 1];
  for (std::size_t k = 1; k < offsets_.size(); ++k) offsets_[k] += offsets_[k - 1];
  entries_.resize(keyed.size());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (const auto& [key, e] : keyed) entries_[fill[static_cast<std::size_t>(key)]++] = e;
}

}  // namespace pose6d::registration
