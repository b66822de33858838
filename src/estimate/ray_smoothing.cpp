#include "pose6d/estimate/ray_smoothing.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::estimate {

namespace {

void check_inputs(const std::vector<std::uint32_t>& pixels, std::uint32_t width, int radius_px,
                  const std::vector<Eigen::Vector3f>& points) {
  if (pixels.size() != points.size()) {
    throw InvalidArgument("smooth_along_rays: " + std::to_string(pixels.size()) + " pixels for " +
                          std::to_string(points.size()) + " points (one pixel per point)");
  }
  if (width == 0) throw InvalidArgument("smooth_along_rays: the image width is 0");
  if (radius_px < 0) throw InvalidArgument("smooth_along_rays: radius_px must be >= 0, got " + std::to_string(radius_px));
}

bool counts(const Eigen::Vector3f& p) { return p.allFinite() && p.z() > 0.0f; }

// The object's inverse depths on a grid over its bounding rectangle: per pixel, how many of its
// points lie there (one, unless a caller repeats a pixel) and the sum of their 1/z. Floats: 1/z of a
// float z is no more precise than a float, and the window sums are taken in doubles.
struct InverseDepthGrid {
  std::uint32_t u0 = 0, v0 = 0;
  std::size_t w = 0, h = 0;
  std::vector<float> count, inverse_z;
  // Summed-area tables ((w + 1) x (h + 1), row 0 and column 0 zero) of the cells holding exactly one
  // point and of inverse_z, so that a full window inside a face is four lookups instead of a
  // 25-cell sum (the smoothing was an eighth of a real frame's instructions). In double the table
  // is exact: each cell is a float (24 significant bits), one object's 1/z differ by far less than
  // a factor of 2^10, and its rectangle has fewer than 2^19 cells, so every partial sum fits in
  // 24 + 10 + 19 = 53 bits. A window's sum is then the direct sum to the bit, and so is the smoothed
  // point. Empty when not built.
  std::vector<std::uint32_t> single_table;
  std::vector<double> inverse_table;
};

// Builds the summed-area tables of g (see InverseDepthGrid).
void build_window_tables(InverseDepthGrid& g) {
  const std::size_t stride = g.w + 1;
  g.single_table.assign(stride * (g.h + 1), 0u);
  g.inverse_table.assign(stride * (g.h + 1), 0.0);
  for (std::size_t y = 0; y < g.h; ++y) {
    std::uint32_t row_single = 0;
    double row_inverse = 0;
    const std::size_t cell = y * g.w, above = y * stride, here = (y + 1) * stride;
    for (std::size_t x = 0; x < g.w; ++x) {
      row_single += g.count[cell + x] == 1.0f ? 1u : 0u;
      row_inverse += g.inverse_z[cell + x];
      g.single_table[here + x + 1] = g.single_table[above + x + 1] + row_single;
      g.inverse_table[here + x + 1] = g.inverse_table[above + x + 1] + row_inverse;
    }
  }
}

InverseDepthGrid make_grid(const std::vector<std::uint32_t>& pixels, std::uint32_t width,
                           const std::vector<Eigen::Vector3f>& points) {
  InverseDepthGrid g;
  std::uint32_t u0 = width, v0 = UINT32_MAX, u1 = 0, v1 = 0;
  for (std::uint32_t i : pixels) {
    const std::uint32_t u = i % width, v = i / width;
    u0 = std::min(u0, u), u1 = std::max(u1, u);
    v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  g.u0 = u0, g.v0 = v0, g.w = u1 - u0 + 1, g.h = v1 - v0 + 1;
  g.count.assign(g.w * g.h, 0.0f);
  g.inverse_z.assign(g.w * g.h, 0.0f);
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    if (!counts(points[k])) continue;
    const std::size_t cell = (pixels[k] / width - v0) * g.w + (pixels[k] % width - u0);
    g.count[cell] += 1.0f;
    g.inverse_z[cell] += 1.0f / points[k].z();
  }
  return g;
}

// The point on pixel `pixel` scaled along its ray to the window's plane fit (as the header says).
// The moments are summed directly about the point's own pixel, so that the fit's constant term is
// the value there, and only that term of the 3 x 3 normal equations is solved (Cramer's rule).
Eigen::Vector3f smoothed_point(const InverseDepthGrid& g, std::uint32_t pixel, std::uint32_t width, int radius_px,
                               const Eigen::Vector3f& p) {
  if (!counts(p)) return p;
  const auto x = static_cast<std::ptrdiff_t>(pixel % width - g.u0), y = static_cast<std::ptrdiff_t>(pixel / width - g.v0);
  const std::ptrdiff_t r = radius_px;
  const std::ptrdiff_t xa = std::max<std::ptrdiff_t>(0, x - r), xb = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(g.w) - 1, x + r);
  const std::ptrdiff_t ya = std::max<std::ptrdiff_t>(0, y - r), yb = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(g.h) - 1, y + r);
  // Inside a face every pixel of the window holds one point: the moments of the pixel offsets are
  // then symmetric (sx = sy = sxy = 0), and the plane's value at the centre is the window's mean.
  // Most points are such, and this sum is all they need.
  if (xb - xa == 2 * r && yb - ya == 2 * r && !g.inverse_table.empty()) {
    const std::size_t stride = g.w + 1;
    const std::size_t a = static_cast<std::size_t>(ya) * stride + static_cast<std::size_t>(xa);
    const std::size_t b = static_cast<std::size_t>(ya) * stride + static_cast<std::size_t>(xb + 1);
    const std::size_t c = static_cast<std::size_t>(yb + 1) * stride + static_cast<std::size_t>(xa);
    const std::size_t d = static_cast<std::size_t>(yb + 1) * stride + static_cast<std::size_t>(xb + 1);
    const std::uint32_t singles = g.single_table[d] - g.single_table[b] - g.single_table[c] + g.single_table[a];
    if (singles == static_cast<std::uint32_t>((2 * r + 1) * (2 * r + 1))) {
      const double sum = g.inverse_table[d] - g.inverse_table[b] - g.inverse_table[c] + g.inverse_table[a];
      const double iw = sum / static_cast<double>(singles);
      return iw > 0 ? Eigen::Vector3f(p * (static_cast<float>(1.0 / iw) / p.z())) : p;
    }
  } else if (xb - xa == 2 * r && yb - ya == 2 * r) {
    double ones = 0, sum = 0;
    bool single = true;
    for (std::ptrdiff_t yy = ya; yy <= yb; ++yy) {
      const std::size_t row = static_cast<std::size_t>(yy) * g.w;
      for (std::ptrdiff_t xx = xa; xx <= xb; ++xx) {
        const float c = g.count[row + static_cast<std::size_t>(xx)];
        single = single && c == 1.0f;
        ones += c;
        sum += g.inverse_z[row + static_cast<std::size_t>(xx)];
      }
    }
    if (single) {
      const double iw = sum / ones;
      return iw > 0 ? Eigen::Vector3f(p * (static_cast<float>(1.0 / iw) / p.z())) : p;
    }
  }
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sw = 0, sxw = 0, syw = 0;
  for (std::ptrdiff_t yy = ya; yy <= yb; ++yy) {
    const std::size_t row = static_cast<std::size_t>(yy) * g.w;
    const auto dy = static_cast<double>(yy - y);
    for (std::ptrdiff_t xx = xa; xx <= xb; ++xx) {
      const float c = g.count[row + static_cast<std::size_t>(xx)];
      if (c == 0.0f) continue;
      const double iw = g.inverse_z[row + static_cast<std::size_t>(xx)], dx = static_cast<double>(xx - x);
      n += c, sx += c * dx, sy += c * dy, sxx += c * dx * dx, syy += c * dy * dy, sxy += c * dx * dy;
      sw += iw, sxw += dx * iw, syw += dy * iw;
    }
  }
  // The cofactors of the first column of [n sx sy; sx sxx sxy; sy sxy syy].
  const double c0 = sxx * syy - sxy * sxy, c1 = sy * sxy - sx * syy, c2 = sx * sxy - sy * sxx;
  const double det = n * c0 + sx * c1 + sy * c2;
  double iw = sw / n;  // too few or collinear pixels (a one-pixel line): the mean
  if (n >= 4 && std::abs(det) > 1e-6 * n * n * n) iw = (sw * c0 + sxw * c1 + syw * c2) / det;
  if (!(iw > 0)) return p;
  return p * (static_cast<float>(1.0 / iw) / p.z());
}

}  // namespace

// Inverse depth, not depth, because it is exactly linear in the pixel coordinates on a flat face
// (and a stereo camera's noise is Gaussian in disparity, which is proportional to it); a plane, not
// the window's mean, because at the object's edges the window is one-sided (the table under a front
// face is not the object's), and a mean there moved the bottom rows of every front face towards the
// camera (3 mm on noise-free rendered cubes).
void smooth_along_rays(const std::vector<std::uint32_t>& pixels, std::uint32_t width, int radius_px,
                       std::vector<Eigen::Vector3f>& points) {
  check_inputs(pixels, width, radius_px, points);
  if (radius_px == 0 || points.empty()) return;
  InverseDepthGrid g = make_grid(pixels, width, points);
  build_window_tables(g);
  // The grid holds the points as given, so every fit sees them unmoved.
  for (std::size_t k = 0; k < points.size(); ++k) points[k] = smoothed_point(g, pixels[k], width, radius_px, points[k]);
}

std::vector<Eigen::Vector3f> smoothed_along_rays(const std::vector<std::uint32_t>& pixels, std::uint32_t width,
                                                 int radius_px, const std::vector<Eigen::Vector3f>& points,
                                                 const std::vector<std::size_t>& selected) {
  check_inputs(pixels, width, radius_px, points);
  for (std::size_t k : selected) {
    if (k >= points.size()) {
      throw InvalidArgument("smoothed_along_rays: selected index " + std::to_string(k) + " is not below the " +
                            std::to_string(points.size()) + " points");
    }
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(selected.size());
  if (radius_px == 0 || selected.empty()) {
    for (std::size_t k : selected) out.push_back(points[k]);
    return out;
  }
  InverseDepthGrid g = make_grid(pixels, width, points);
  // The tables cost a pass over the bounding rectangle at about a tenth of a window sum per cell;
  // they pay once the selected points' windows cover it twice (the locator smooths up to
  // max_pose_points of an object, every few pixels of a large one).
  const std::size_t window = static_cast<std::size_t>(2 * radius_px + 1) * static_cast<std::size_t>(2 * radius_px + 1);
  if (selected.size() * window >= 2 * g.w * g.h) build_window_tables(g);
  for (std::size_t k : selected) out.push_back(smoothed_point(g, pixels[k], width, radius_px, points[k]));
  return out;
}

}  // namespace pose6d::estimate
