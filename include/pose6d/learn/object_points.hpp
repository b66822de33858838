#pragma once
// What the networks take from one segmented object ([PointNetGrasp] sections 3.3-3.4): a fixed
// number of its points chosen by farthest point sampling, normalised to the unit sphere (eq. 3.8),
// with the centre and radius kept so that a predicted translation can be turned back into metres.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::learn {

struct ObjectPoints {
  std::vector<float> xyz;                             // N x 3, row-major, (x - centroid) / radius
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero(); // metres, camera frame
  float radius_m = 0.0f;                              // r of eq. 3.8
  std::size_t count() const { return xyz.size() / 3; }
};

struct ObjectPointsResult {
  ObjectPoints points;
  segment::Reason reason = segment::Reason::ok;  // too_few_points: fewer valid points than asked for
  std::string message;
  bool ok() const { return reason == segment::Reason::ok; }
};

// FPS to exactly `count` points (segment::farthest_point_sampling, first point drawn with `seed`),
// then segment::normalise_unit_sphere. An object with fewer than `count` valid points gives
// too_few_points (the networks take a fixed count; repeating points would change what they see).
// Throws InvalidArgument for count < 1 or an index out of range.
ObjectPointsResult object_points(const PointCloud& cloud, const segment::Indices& indices, int count,
                                 std::uint64_t seed = 0);

}  // namespace pose6d::learn
