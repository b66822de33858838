#pragma once
// The scene's dominant planes (the table, the floor, walls), left out of the point-pair scene.
//
// A whole-frame search samples every surface at a fraction of the model's diameter, and in a
// tabletop frame most of those surfaces are the support and the room: on the real LM-O frame 10-45 k
// PPF scene points, each reference paired with about a thousand of them (docs/benchmarks.md,
// "Registration"). A plane carries no pose information for a model that is not a plane, and its
// pairs (the same feature over and over) are the most expensive to vote. So the planes that the
// segment stage's sequential RANSAC finds ([RANSAC], [PlaneIso] Alg. 1 for each plane,
// segment::fit_planes) are taken out of the PPF scene once per frame. ICP still fits the whole frame:
// an object's points next to the table are not lost to its refinement.
//
// A plane's inlier is left out only when its own normal is within max_normal_angle_deg of the
// plane's: the lowest centimetre of an object standing on the table lies within the plane's band
// but faces sideways, and stays.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/plane_set.hpp"

namespace pose6d::registration {

struct ScenePlaneParams {
  // Take the planes out (on: the default; measured on the real LM-O frame, docs/benchmarks.md).
  bool enabled = true;
  // Planes at most, each fitted after the previous one's inliers are taken out, largest first
  // (segment::PlaneSetParams::max_planes); [1, 32].
  int max_planes = 3;
  // A point is a plane's when it is within this distance of it (the RANSAC band,
  // segment::PlaneFitParams::distance_threshold_m), metres; (0, 0.1].
  double distance_m = 0.01;
  // ... and its normal within this angle of the plane's normal (either sign), degrees; (0, 90].
  double max_normal_angle_deg = 30.0;
  // A plane is one only when its connected pieces hold at least this fraction of the cloud's valid
  // points (segment::PlaneSetParams::min_extent_fraction); [0, 1]. 3 %: a table top or a wall,
  // not the flat face of an LM-O object (under 1 % of a 320 x 240 frame at 1 m).
  double min_extent_fraction = 0.03;
  std::uint64_t seed = 0;  // RANSAC's seed: the same frame and seed give the same planes
  // Throws InvalidArgument naming ScenePlaneParams, the field and its allowed range.
  void validate() const;
};

struct ScenePlanes {
  std::vector<segment::Plane> planes;  // the planes found, largest first (normals towards the sensor)
  std::vector<std::uint8_t> on_plane;  // per point of the cloud: 1 when left out as a plane's point
  std::size_t removed = 0;             // points with on_plane set
};

// The dominant planes of `cloud` (with normals; organised or not) and the points that are theirs.
// A cloud with no plane (or params.enabled false) gives no planes and on_plane all 0. Throws
// InvalidArgument for a cloud without normals or bad params.
ScenePlanes find_scene_planes(const PointCloud& cloud, const ScenePlaneParams& params = {});

}  // namespace pose6d::registration
