#include "pose6d/learn/object_points.hpp"

#include "pose6d/core/param_check.hpp"
#include "pose6d/segment/sampling.hpp"

namespace pose6d::learn {

ObjectPointsResult object_points(const PointCloud& cloud, const segment::Indices& indices, int count,
                                 std::uint64_t seed) {
  require_param(count >= 1, "object_points.count", ">= 1", count);
  ObjectPointsResult out;
  segment::FarthestPointParams fps;
  fps.count = static_cast<std::size_t>(count);
  fps.seed = seed;
  const segment::FarthestPointResult chosen = segment::farthest_point_sampling(cloud, indices, fps);
  if (chosen.indices.size() < static_cast<std::size_t>(count)) {
    out.reason = segment::Reason::too_few_points;
    out.message = "object_points: the object has " + std::to_string(chosen.indices.size()) +
                  " valid points, the network takes " + std::to_string(count);
    return out;
  }
  const segment::UnitSphereResult unit = segment::normalise_unit_sphere(cloud, chosen.indices);
  if (!unit.ok()) {
    out.reason = unit.reason;
    out.message = "object_points: " + unit.message;
    return out;
  }
  out.points.centroid = unit.centroid;
  out.points.radius_m = unit.radius_m;
  out.points.xyz.resize(3 * unit.points.size());
  for (std::size_t i = 0; i < unit.points.size(); ++i) {
    out.points.xyz[3 * i] = unit.points.x[i];
    out.points.xyz[3 * i + 1] = unit.points.y[i];
    out.points.xyz[3 * i + 2] = unit.points.z[i];
  }
  return out;
}

}  // namespace pose6d::learn
