#include "pose6d/geometry/cloud_stats.hpp"

#include <algorithm>
#include <array>
#include <limits>

namespace pose6d::geometry {

CloudStats cloud_stats(const PointCloud& cloud) {
  CloudStats s;
  s.points = cloud.size();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f hi = -lo;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    const Eigen::Vector3f p(cloud.x[i], cloud.y[i], cloud.z[i]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    sum += p.cast<double>();
    ++s.valid;
  }
  if (s.valid > 0) {
    s.min = lo;
    s.max = hi;
    s.mean = (sum / static_cast<double>(s.valid)).cast<float>();
  }
  return s;
}

DepthStats depth_stats(const DepthImage& depth) {
  // A histogram over the 16-bit range: exact median in two passes, no sort, no copy.
  DepthStats s;
  s.pixels = depth.data.size();
  std::vector<std::uint32_t> histogram(65536, 0);
  for (std::uint16_t v : depth.data) ++histogram[v];
  s.valid = s.pixels - histogram[0];
  if (s.valid == 0) return s;
  std::size_t seen = 0;
  bool have_min = false;
  for (std::size_t v = 1; v < histogram.size(); ++v) {
    if (histogram[v] == 0) continue;
    if (!have_min) s.min = static_cast<std::uint16_t>(v), have_min = true;
    s.max = static_cast<std::uint16_t>(v);
    if (seen < (s.valid + 1) / 2 && seen + histogram[v] >= (s.valid + 1) / 2) s.median = static_cast<std::uint16_t>(v);
    seen += histogram[v];
  }
  return s;
}

}  // namespace pose6d::geometry
