#include "pose6d/estimate/ray_smoothing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <Eigen/Dense>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::estimate {

void smooth_along_rays(const std::vector<std::uint32_t>& pixels, std::uint32_t width, int radius_px,
                       std::vector<Eigen::Vector3f>& points) {
  if (pixels.size() != points.size()) {
    throw InvalidArgument("smooth_along_rays: " + std::to_string(pixels.size()) + " pixels for " +
                          std::to_string(points.size()) + " points (one pixel per point)");
  }
  if (width == 0) throw InvalidArgument("smooth_along_rays: the image width is 0");
  if (radius_px < 0) throw InvalidArgument("smooth_along_rays: radius_px must be >= 0, got " + std::to_string(radius_px));
  if (radius_px == 0 || points.empty()) return;
  // The object's bounding rectangle on the grid, and summed-area tables over it of the moments a
  // least-squares plane w = a + b x + c y needs (w = 1/z, x, y the pixel's column and row in the
  // rectangle): each window's fit is then a few lookups and a 3 x 3 solve, whatever the radius.
  // Inverse depth, not depth, because it is exactly linear in the pixel coordinates on a flat face
  // (and a stereo camera's noise is Gaussian in disparity, which is proportional to it); a plane,
  // not the window's mean, because at the object's edges the window is one-sided (the table under
  // a front face is not the object's), and a mean there moved the bottom rows of every front face
  // towards the camera (3 mm on noise-free rendered cubes).
  std::uint32_t u0 = width, v0 = UINT32_MAX, u1 = 0, v1 = 0;
  for (std::uint32_t i : pixels) {
    const std::uint32_t u = i % width, v = i / width;
    u0 = std::min(u0, u), u1 = std::max(u1, u);
    v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const std::size_t w = u1 - u0 + 1, h = v1 - v0 + 1, stride = w + 1;
  enum Moment { kN, kX, kY, kXX, kYY, kXY, kW, kXW, kYW, kMoments };
  std::vector<std::array<double, kMoments>> table((w + 1) * (h + 1), std::array<double, kMoments>{});
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    if (!points[k].allFinite() || !(points[k].z() > 0.0f)) continue;
    const double x = pixels[k] % width - u0, y = pixels[k] / width - v0, iw = 1.0 / points[k].z();
    std::array<double, kMoments>& t = table[(static_cast<std::size_t>(y) + 1) * stride + static_cast<std::size_t>(x) + 1];
    t[kN] += 1, t[kX] += x, t[kY] += y, t[kXX] += x * x, t[kYY] += y * y, t[kXY] += x * y;
    t[kW] += iw, t[kXW] += x * iw, t[kYW] += y * iw;
  }
  for (std::size_t y = 1; y <= h; ++y) {
    for (std::size_t x = 1; x <= w; ++x) {
      std::array<double, kMoments>& t = table[y * stride + x];
      const std::array<double, kMoments>&l = table[y * stride + x - 1], &a = table[(y - 1) * stride + x],
                                        &la = table[(y - 1) * stride + x - 1];
      for (int m = 0; m < kMoments; ++m) t[m] += l[m] + a[m] - la[m];
    }
  }
  const auto r = static_cast<std::ptrdiff_t>(radius_px);
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    Eigen::Vector3f& p = points[k];
    if (!p.allFinite() || !(p.z() > 0.0f)) continue;
    const auto x = static_cast<std::ptrdiff_t>(pixels[k] % width - u0), y = static_cast<std::ptrdiff_t>(pixels[k] / width - v0);
    const auto xa = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, x - r));
    const auto ya = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, y - r));
    const auto xb = static_cast<std::size_t>(std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(w) - 1, x + r)) + 1;
    const auto yb = static_cast<std::size_t>(std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(h) - 1, y + r)) + 1;
    double m[kMoments];
    for (int i = 0; i < kMoments; ++i) {
      m[i] = table[yb * stride + xb][i] - table[ya * stride + xb][i] - table[yb * stride + xa][i] + table[ya * stride + xa][i];
    }
    const double n = m[kN];
    if (n < 1) continue;
    // The moments about the point's own pixel, so that the fit's constant term is its value there.
    const double cx = static_cast<double>(x), cy = static_cast<double>(y);
    const double sx = m[kX] - n * cx, sy = m[kY] - n * cy;
    const double sxx = m[kXX] - 2 * cx * m[kX] + n * cx * cx, syy = m[kYY] - 2 * cy * m[kY] + n * cy * cy;
    const double sxy = m[kXY] - cx * m[kY] - cy * m[kX] + n * cx * cy;
    const double sw = m[kW], sxw = m[kXW] - cx * m[kW], syw = m[kYW] - cy * m[kW];
    Eigen::Matrix3d A;
    A << n, sx, sy, sx, sxx, sxy, sy, sxy, syy;
    double iw = sw / n;  // too few or collinear pixels (a one-pixel line): the mean
    if (n >= 4 && std::abs(A.determinant()) > 1e-6 * n * n * n) iw = A.ldlt().solve(Eigen::Vector3d(sw, sxw, syw))(0);
    if (!(iw > 0)) continue;
    p *= static_cast<float>(1.0 / iw) / p.z();
  }
}

}  // namespace pose6d::estimate
