#include "pose6d/geometry/exact_point_tree.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::geometry {

namespace {

// Squared distance from q to the box [lo, hi] (0 inside).
double box_distance2(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& q) {
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double gap = q[a] < lo[a] ? lo[a] - q[a] : (q[a] > hi[a] ? q[a] - hi[a] : 0.0);
    d2 += gap * gap;
  }
  return d2;
}

}  // namespace

ExactPointTree::ExactPointTree(const std::vector<Eigen::Vector3d>& model_points) {
  if (model_points.empty()) throw InvalidArgument("ExactPointTree: no points to index");
  for (std::size_t i = 0; i < model_points.size(); ++i) {
    if (!model_points[i].allFinite())
      throw InvalidArgument("ExactPointTree: point " + std::to_string(i) + " is not finite");
  }
  std::vector<std::uint32_t> order(model_points.size());
  std::iota(order.begin(), order.end(), 0u);
  build(order, model_points, 0, static_cast<std::uint32_t>(order.size()));
  points_.reserve(order.size());
  for (std::uint32_t i : order) points_.push_back(model_points[i]);
}

// Splits at the median of the widest axis of the bounding box.
std::int32_t ExactPointTree::build(std::vector<std::uint32_t>& order, const std::vector<Eigen::Vector3d>& model_points,
                                   std::uint32_t begin, std::uint32_t end) {
  Node node;
  node.begin = begin;
  node.end = end;
  node.lo = node.hi = model_points[order[begin]];
  for (std::uint32_t i = begin; i < end; ++i) {
    node.lo = node.lo.cwiseMin(model_points[order[i]]);
    node.hi = node.hi.cwiseMax(model_points[order[i]]);
  }
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back(node);
  if (end - begin <= kLeafSize) return id;
  int axis = 0;
  (node.hi - node.lo).maxCoeff(&axis);
  const std::uint32_t middle = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return model_points[a][axis] < model_points[b][axis]; });
  const std::int32_t left = build(order, model_points, begin, middle);
  const std::int32_t right = build(order, model_points, middle, end);
  nodes_[static_cast<std::size_t>(id)].left = left;
  nodes_[static_cast<std::size_t>(id)].right = right;
  return id;
}

double ExactPointTree::mean_closest_distance(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt) const {
  const Eigen::Matrix3d& A = T_est.linear();
  const Eigen::Vector3d& b = T_est.translation();
  // A model-frame box at distance r from q = A^-1 (p - b) holds no estimated point closer to p than
  // s_min r in the camera frame (s_min: A's smallest singular value, shrunk for its rounding).
  const double s_min = A.jacobiSvd().singularValues()(2) * (1.0 - 1e-12);
  const Eigen::Matrix3d A_inv = A.inverse();
  // Margins far above double rounding on sub-metre values keep every pruning and bound safe.
  constexpr double kQueryMargin = 1e-12;  // metres, on q
  constexpr double kRelative = 1e-12;

  // The estimated points in the camera frame, in leaf order, one array per coordinate.
  const std::size_t n = points_.size();
  std::vector<double> ex(n), ey(n), ez(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d e = T_est * points_[k];
    ex[k] = e.x();
    ey[k] = e.y();
    ez[k] = e.z();
  }

  double sum = 0.0;
  double previous = std::numeric_limits<double>::infinity();  // the previous query's answer
  Eigen::Vector3d previous_p = Eigen::Vector3d::Zero();
  std::array<std::int32_t, 128> stack{};  // depth <= log2(n / kLeafSize) + 1, far below 128
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d p = T_gt * points_[j];
    const Eigen::Vector3d q = A_inv * (p - b);
    // Upper bound: the closest distance moves by at most |p - previous_p| (1-Lipschitz).
    const double bound =
        std::isinf(previous) ? previous : (previous + (p - previous_p).norm()) * (1.0 + kRelative) + 1e-15;
    double best2 = bound * bound;
    double prune2 = std::pow(bound / s_min + kQueryMargin, 2);
    std::size_t top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
      if (box_distance2(node.lo, node.hi, q) > prune2) continue;
      if (node.left < 0) {
        double m = best2;
        for (std::uint32_t k = node.begin; k < node.end; ++k) {
          const double dx = ex[k] - p.x(), dy = ey[k] - p.y(), dz = ez[k] - p.z();
          const double d2 = dx * dx + dy * dy + dz * dz;
          m = d2 < m ? d2 : m;
        }
        if (m < best2) {
          best2 = m;
          prune2 = std::pow(std::sqrt(best2) / s_min + kQueryMargin, 2);
        }
        continue;
      }
      // The nearer child last, so that it is searched first.
      const Node& l = nodes_[static_cast<std::size_t>(node.left)];
      const Node& r = nodes_[static_cast<std::size_t>(node.right)];
      const bool left_first = box_distance2(l.lo, l.hi, q) < box_distance2(r.lo, r.hi, q);
      stack[top++] = left_first ? node.right : node.left;
      stack[top++] = left_first ? node.left : node.right;
    }
    previous = std::sqrt(best2);
    previous_p = p;
    sum += previous;
  }
  return sum / static_cast<double>(n);
}

}  // namespace pose6d::geometry
