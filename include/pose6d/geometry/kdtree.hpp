#pragma once
// Nearest-neighbour, k-nearest and radius search over 3D points in single precision (nanoflann
// underneath, hidden behind this small interface so that callers never see its templates). Used by
// normal estimation (normals.hpp), clustering and the model-based estimators. For the exact
// double-precision nearest neighbour that ADD-S needs, see the evaluate stage's own tree.
//
// Cost, for n indexed points: building O(n log n) time and O(n) memory; a query visits O(log n)
// nodes on well-spread points (more on degenerate ones, up to O(n) when all points coincide) plus
// O(k log k) for the k answers it sorts. Queries are const and keep their state on the stack or in
// the caller's output vector: one tree may be queried from any number of threads at once.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "pose6d/core/point_cloud.hpp"

namespace pose6d::geometry {

class KdTree {
 public:
  // Indexes the valid (finite) points of `cloud`; results refer to indices in `cloud`.
  explicit KdTree(const PointCloud& cloud);
  // Indexes the finite points of the list; results refer to indices in the list.
  explicit KdTree(const std::vector<Eigen::Vector3f>& points);
  ~KdTree();
  KdTree(KdTree&&) noexcept;
  KdTree& operator=(KdTree&&) noexcept;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  // Number of indexed (finite) points.
  std::size_t size() const;

  struct Neighbour {
    std::uint32_t index = 0;  // into the indexed cloud / point list
    float distance = 0.0f;    // metres (Euclidean, not squared)
  };

  // Every answer below is sorted by distance, equal distances by index (so the result does not
  // depend on how the tree was split). Distances are compared squared, in float.
  // Throws InvalidArgument when the query is not finite.

  // The nearest indexed point (the lowest index among equally near ones). Throws InvalidArgument
  // when the tree is empty.
  Neighbour nearest(const Eigen::Vector3f& query) const;
  // The k nearest indexed points (all of them when k > size()). Throws InvalidArgument when the tree
  // is empty or k == 0.
  std::vector<Neighbour> knn(const Eigen::Vector3f& query, std::size_t k) const;
  void knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbour>& out) const;
  // The indexed points within `radius` metres (distance <= radius); with max_count > 0 only the
  // max_count nearest of them (a k-nearest search bounded by the radius). An empty tree has none.
  // Throws InvalidArgument when radius is negative or not finite.
  std::vector<Neighbour> within(const Eigen::Vector3f& query, float radius, std::size_t max_count = 0) const;
  void within(const Eigen::Vector3f& query, float radius, std::size_t max_count, std::vector<Neighbour>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose6d::geometry
