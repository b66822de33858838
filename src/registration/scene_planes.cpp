// The scene's dominant planes, left out of the point-pair scene (scene_planes.hpp).
#include "pose6d/registration/scene_planes.hpp"

#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::registration {

void ScenePlaneParams::validate() const {
  require_param(max_planes >= 1 && max_planes <= 32, "ScenePlaneParams.max_planes", "in [1, 32]", max_planes);
  require_param(std::isfinite(distance_m) && distance_m > 0.0 && distance_m <= 0.1, "ScenePlaneParams.distance_m",
                "in (0, 0.1]", distance_m);
  require_param(std::isfinite(max_normal_angle_deg) && max_normal_angle_deg > 0.0 && max_normal_angle_deg <= 90.0,
                "ScenePlaneParams.max_normal_angle_deg", "in (0, 90]", max_normal_angle_deg);
  require_param(std::isfinite(min_extent_fraction) && min_extent_fraction >= 0.0 && min_extent_fraction <= 1.0,
                "ScenePlaneParams.min_extent_fraction", "in [0, 1]", min_extent_fraction);
}

ScenePlanes find_scene_planes(const PointCloud& cloud, const ScenePlaneParams& params) {
  params.validate();
  if (!cloud.has_normals() || cloud.nx.size() != cloud.size()) {
    throw InvalidArgument("find_scene_planes: the cloud has no normals (geometry::estimate_normals_organised)");
  }
  ScenePlanes out;
  out.on_plane.assign(cloud.size(), 0);
  if (!params.enabled || cloud.count_valid() < 3) return out;
  segment::PlaneSetParams set;
  set.max_planes = params.max_planes;
  set.min_extent_fraction = params.min_extent_fraction;
  set.fit.distance_threshold_m = params.distance_m;
  set.seed = params.seed;
  segment::PlaneSet found;
  segment::fit_planes(cloud, set, found);
  if (!found.ok()) return out;  // no plane at all: the whole scene stays
  const float cos_max = static_cast<float>(std::cos(params.max_normal_angle_deg * M_PI / 180.0));
  for (const segment::FoundPlane& p : found.planes) {
    out.planes.push_back(p.plane);
    for (std::uint32_t i : p.inliers) {
      const float c = p.plane.normal.x() * cloud.nx[i] + p.plane.normal.y() * cloud.ny[i] + p.plane.normal.z() * cloud.nz[i];
      // A NaN normal (no neighbours to fit) compares false and stays: make_ppf_scene drops it anyway.
      if (std::abs(c) >= cos_max && !out.on_plane[i]) {
        out.on_plane[i] = 1;
        ++out.removed;
      }
    }
  }
  return out;
}

}  // namespace pose6d::registration
