#pragma once
// Small 2D helpers shared by the stable-pose test and the tabletop and room layouts (private header).
#include <Eigen/Core>
#include <cmath>
#include <algorithm>
#include <vector>

namespace pose6d::synth::detail {

// Twice the signed area of (o, a, b): > 0 when o -> a -> b turns counter-clockwise.
inline double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain (Andrew, Inf. Proc. Letters 9(5), 1979): the convex hull,
// counter-clockwise, collinear points dropped. Fewer than 3 points come back sorted.
inline std::vector<Eigen::Vector2d> hull_2d(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& p : pts) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], p) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

// A footprint: the convex outline, seen from above, of an object placed with its origin at (0, 0).
using Polygon = std::vector<Eigen::Vector2d>;

inline Polygon footprint(const std::vector<Eigen::Vector3d>& hull_vertices, const Eigen::Matrix3d& R) {
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(hull_vertices.size());
  for (const Eigen::Vector3d& v : hull_vertices) pts.push_back((R * v).head<2>());
  return detail::hull_2d(pts);
}

// Separating-axis test for convex polygons A + a and B + b: true when some edge normal of either
// separates them by at least `gap` (then they are at least `gap` apart).
inline bool separated(const Polygon& A, const Eigen::Vector2d& a, const Polygon& B, const Eigen::Vector2d& b, double gap) {
  auto try_axes = [&](const Polygon& P) {
    for (std::size_t i = 0; i < P.size(); ++i) {
      const Eigen::Vector2d e = P[(i + 1) % P.size()] - P[i];
      const Eigen::Vector2d n(e.y(), -e.x());  // outward for counter-clockwise P
      const double len = n.norm();
      if (len == 0.0) continue;
      double a_lo = INFINITY, a_hi = -INFINITY, b_lo = INFINITY, b_hi = -INFINITY;
      for (const Eigen::Vector2d& p : A) {
        const double s = n.dot(p + a) / len;
        a_lo = std::min(a_lo, s), a_hi = std::max(a_hi, s);
      }
      for (const Eigen::Vector2d& p : B) {
        const double s = n.dot(p + b) / len;
        b_lo = std::min(b_lo, s), b_hi = std::max(b_hi, s);
      }
      if (b_lo - a_hi >= gap || a_lo - b_hi >= gap) return true;
    }
    return false;
  };
  return try_axes(A) || try_axes(B);
}

}  // namespace pose6d::synth::detail
