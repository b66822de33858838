// NeighbourhoodParams (its checks) and the focal length of an organised cloud (neighbourhood.hpp).
#include "pose6d/segment/neighbourhood.hpp"

#include <algorithm>
#include <cmath>

#include "param_checks.hpp"

namespace pose6d::segment {

void NeighbourhoodParams::validate() const { validate("NeighbourhoodParams"); }

void NeighbourhoodParams::validate(const std::string& path) const {
  // 15 is the cap: the window searches' stack buffers hold a 31 x 31 window (detail.hpp,
  // kMaxWindowOffsets).
  detail::check_field(max_window_px >= 1 && max_window_px <= 15, path, "max_window_px", "in [1, 15]",
                      std::to_string(max_window_px));
  detail::check_field(std::isfinite(focal_px) && focal_px >= 0.0, path, "focal_px", "finite and >= 0 (0 = estimate)",
                      detail::num(focal_px));
}

double estimate_focal_px(const PointCloud& cloud) {
  if (cloud.height <= 1 || cloud.width == 0 || static_cast<std::size_t>(cloud.width) * cloud.height != cloud.size()) {
    return 0.0;
  }
  // Least squares of a = x / z against u (slope 1 / fx) and b = y / z against v (slope 1 / fy) on
  // a regular sample of about 64 x 64 pixels.
  const std::uint32_t su = std::max<std::uint32_t>(1, cloud.width / 64);
  const std::uint32_t sv = std::max<std::uint32_t>(1, cloud.height / 64);
  double n = 0, su_ = 0, sa = 0, suu = 0, sua = 0, sv_ = 0, sb = 0, svv = 0, svb = 0;
  for (std::uint32_t v = sv / 2; v < cloud.height; v += sv) {
    for (std::uint32_t u = su / 2; u < cloud.width; u += su) {
      const std::size_t i = static_cast<std::size_t>(v) * cloud.width + u;
      const float z = cloud.z[i];
      if (!(z > 0.0f) || !std::isfinite(cloud.x[i]) || !std::isfinite(cloud.y[i]) || !std::isfinite(z)) continue;
      const double a = cloud.x[i] / z, b = cloud.y[i] / z;
      n += 1;
      su_ += u;
      sa += a;
      suu += double(u) * u;
      sua += u * a;
      sv_ += v;
      sb += b;
      svv += double(v) * v;
      svb += v * b;
    }
  }
  if (n < 16) return 0.0;
  const double du = suu - su_ * su_ / n, dv = svv - sv_ * sv_ / n;
  double sum = 0.0;
  int parts = 0;
  if (du > 1e-9 * n) {
    const double slope = (sua - su_ * sa / n) / du;
    if (slope > 0 && std::isfinite(1.0 / slope)) {
      sum += 1.0 / slope;
      ++parts;
    }
  }
  if (dv > 1e-9 * n) {
    const double slope = (svb - sv_ * sb / n) / dv;
    if (slope > 0 && std::isfinite(1.0 / slope)) {
      sum += 1.0 / slope;
      ++parts;
    }
  }
  return parts ? sum / parts : 0.0;
}

}  // namespace pose6d::segment
