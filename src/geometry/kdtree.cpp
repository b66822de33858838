#include "pose6d/geometry/kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::geometry {

namespace {

using Neighbour = KdTree::Neighbour;

// Orders answers by squared distance (held in `distance` during the search), then by index.
bool closer(const Neighbour& a, const Neighbour& b) {
  return a.distance < b.distance || (a.distance == b.distance && a.index < b.index);
}

// A nanoflann result set that keeps the `capacity` nearest points within radius^2 (capacity 0 =
// all of them), so that one class serves knn, radius and bounded-radius search. nanoflann's own
// sets keep whichever of two equally distant points they meet first, which depends on the tree's
// split; this one decides ties by index, and reports a worst distance one step above the current
// one so that nanoflann still visits (and offers) points at exactly that distance.
class SortedResults {
 public:
  SortedResults(std::vector<Neighbour>& out, std::size_t capacity, float radius2)
      : out_(out), capacity_(capacity), radius2_(radius2) {
    out_.clear();
    if (capacity_ > 0) out_.reserve(capacity_ + 1);
  }

  std::size_t size() const { return out_.size(); }
  bool full() const { return capacity_ > 0 && out_.size() == capacity_; }

  // nanoflann prunes a subtree when its (incrementally summed, so slightly inexact) distance bound
  // exceeds this: a margin of a few float steps keeps equally distant points in the search.
  float worstDist() const {
    const float worst = full() ? out_.back().distance : radius2_;
    return std::nextafter(worst * (1.0f + 8.0f * std::numeric_limits<float>::epsilon()),
                          std::numeric_limits<float>::infinity());
  }

  bool addPoint(float d2, std::uint32_t i) {
    if (d2 > radius2_) return true;
    const Neighbour n{i, d2};
    if (capacity_ == 0) {
      out_.push_back(n);  // sorted once at the end
      return true;
    }
    if (full() && !closer(n, out_.back())) return true;
    out_.insert(std::upper_bound(out_.begin(), out_.end(), n, closer), n);
    if (out_.size() > capacity_) out_.pop_back();
    return true;
  }

  void finish() {
    if (capacity_ == 0) std::sort(out_.begin(), out_.end(), closer);
  }

 private:
  std::vector<Neighbour>& out_;
  std::size_t capacity_;
  float radius2_;
};

void check_query(const Eigen::Vector3f& query, const char* what) {
  if (!query.allFinite()) throw InvalidArgument(std::string(what) + ": the query point is not finite");
}

}  // namespace

// Points are copied into one contiguous array (structure of arrays would cost nanoflann three
// cache lines per distance; interleaved x, y, z costs one), with a map back to the caller's indices.
// The map is increasing, so ordering ties by the tree's index orders them by the caller's.
struct KdTree::Impl {
  std::vector<float> xyz;            // 3 floats per indexed point
  std::vector<std::uint32_t> index;  // indexed point -> caller's index

  // nanoflann's dataset adaptor interface.
  std::size_t kdtree_get_point_count() const { return index.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return xyz[3 * i + dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }

  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Impl>, Impl, 3, std::uint32_t>;
  std::unique_ptr<Tree> tree;

  void build() {
    // Leaves of up to 16 points: within nanoflann's suggested range (10-50) for 3D.
    tree = std::make_unique<Tree>(3, *this, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree->buildIndex();
  }

  // Runs the search and turns tree indices and squared distances into the caller's.
  void search(const Eigen::Vector3f& query, std::size_t capacity, float radius2, std::vector<Neighbour>& out) const {
    SortedResults results(out, capacity, radius2);
    if (!index.empty()) tree->findNeighbors(results, query.data(), nanoflann::SearchParams());
    results.finish();
    for (Neighbour& n : out) {
      n.index = index[n.index];
      n.distance = std::sqrt(n.distance);
    }
  }
};

KdTree::KdTree(const PointCloud& cloud) : impl_(std::make_unique<Impl>()) {
  if (cloud.y.size() != cloud.size() || cloud.z.size() != cloud.size()) {
    throw InvalidArgument("KdTree: cloud: x, y and z must have the same size");
  }
  impl_->xyz.reserve(3 * cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    impl_->xyz.insert(impl_->xyz.end(), {cloud.x[i], cloud.y[i], cloud.z[i]});
    impl_->index.push_back(static_cast<std::uint32_t>(i));
  }
  impl_->build();
}

KdTree::KdTree(const std::vector<Eigen::Vector3f>& points) : impl_(std::make_unique<Impl>()) {
  impl_->xyz.reserve(3 * points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    impl_->xyz.insert(impl_->xyz.end(), {points[i].x(), points[i].y(), points[i].z()});
    impl_->index.push_back(static_cast<std::uint32_t>(i));
  }
  impl_->build();
}

KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;

std::size_t KdTree::size() const { return impl_->index.size(); }

KdTree::Neighbour KdTree::nearest(const Eigen::Vector3f& query) const {
  if (size() == 0) throw InvalidArgument("KdTree::nearest: the tree holds no points");
  check_query(query, "KdTree::nearest");
  std::vector<Neighbour> one;
  impl_->search(query, 1, std::numeric_limits<float>::infinity(), one);
  return one.front();
}

std::vector<KdTree::Neighbour> KdTree::knn(const Eigen::Vector3f& query, std::size_t k) const {
  std::vector<Neighbour> out;
  knn(query, k, out);
  return out;
}

void KdTree::knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbour>& out) const {
  if (size() == 0) throw InvalidArgument("KdTree::knn: the tree holds no points");
  if (k == 0) throw InvalidArgument("KdTree::knn: k must be >= 1, got 0");
  check_query(query, "KdTree::knn");
  impl_->search(query, std::min(k, size()), std::numeric_limits<float>::infinity(), out);
}

std::vector<KdTree::Neighbour> KdTree::within(const Eigen::Vector3f& query, float radius, std::size_t max_count) const {
  std::vector<Neighbour> out;
  within(query, radius, max_count, out);
  return out;
}

void KdTree::within(const Eigen::Vector3f& query, float radius, std::size_t max_count,
                    std::vector<Neighbour>& out) const {
  if (!std::isfinite(radius) || radius < 0.0f) {
    throw InvalidArgument("KdTree::within: radius must be finite and >= 0 metres, got " + std::to_string(radius));
  }
  check_query(query, "KdTree::within");
  impl_->search(query, max_count, radius * radius, out);
}

}  // namespace pose6d::geometry
