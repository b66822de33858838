#pragma once
// Summaries of clouds and depth images, for `pose6d info` and for sanity checks in pipelines.
#include <Eigen/Core>
#include <cstddef>

#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::geometry {

struct CloudStats {
  std::size_t points = 0;
  std::size_t valid = 0;
  Eigen::Vector3f min = Eigen::Vector3f::Zero();  // bounding box of the valid points, metres
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
};
CloudStats cloud_stats(const PointCloud& cloud);

struct DepthStats {
  std::size_t pixels = 0;
  std::size_t valid = 0;    // non-zero pixels
  std::uint16_t min = 0;    // raw units, over valid pixels
  std::uint16_t max = 0;
  std::uint16_t median = 0;
};
DepthStats depth_stats(const DepthImage& depth);

}  // namespace pose6d::geometry
