#pragma once
// What a learned estimator takes from a segmented object ([PointNetGrasp] sections 3.2 and 3.4):
// farthest point sampling (FPS) to a fixed number of points, and the unit-sphere normalisation of
// eq. 3.8, X = (x - mean) / r with r = max |x_i - mean|.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct FarthestPointParams {
  std::size_t count = 1024;  // points to select ([PointNetGrasp] samples 1,024); fewer inputs = all of them
  // The first point is drawn at random from the input with this seed; every next one is the input
  // point farthest from those selected so far (ties: the earliest in input order).
  std::uint64_t seed = 0;
  int threads = 1;           // distance updates in parallel chunks; the output is the same

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless count >= 1 and threads >= 1 (seed takes any value).
  void validate() const;
  void validate(const std::string& path) const;
};

struct FarthestPointResult {
  Indices indices;            // selection order (not ascending): indices[0] is the random start
  float last_distance_m = 0;  // distance of the last selected point to the ones before it: the
                              // covering radius of the selection
  Reason reason = Reason::ok; // too_few_points for an input without valid points
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// Selects min(count, valid inputs) of the given points. Invalid points are skipped. Throws
// InvalidArgument when params.validate() does or an index is out of range.
void farthest_point_sampling(const PointCloud& cloud, const Indices& indices, const FarthestPointParams& params,
                             FarthestPointResult& out);
FarthestPointResult farthest_point_sampling(const PointCloud& cloud, const Indices& indices,
                                            const FarthestPointParams& params = {});

struct UnitSphereResult {
  PointCloud points;                                  // unorganised, (x - centroid) / radius
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero(); // the mean of eq. 3.8, metres
  float radius_m = 0.0f;                              // r of eq. 3.8
  Reason reason = Reason::ok;  // too_few_points: no valid point, or all points equal (r = 0)
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// Eq. 3.8 on the given points (invalid ones skipped), in their order; colours and labels are
// carried over when the cloud has them. The centroid is accumulated in double precision.
UnitSphereResult normalise_unit_sphere(const PointCloud& cloud, const Indices& indices);
UnitSphereResult normalise_unit_sphere(const PointCloud& cloud);

}  // namespace pose6d::segment
