#pragma once
// An exact, double-precision closest-point search over a fixed point set: the search behind ADD-S
// ([Hinterstoisser12]; the BOP toolkit's pose_error.adi, [BOP]), built once per object model
// (model::ObjectModel::eval_tree) and asked for the mean closest distance of a whole posed point set.
//
// ADD-S asks, for every model point x posed by the ground truth, for the closest model point y
// posed by the estimate: N queries against N points, for every estimate. pose6d::KdTree (nanoflann,
// float) answers one query at a time from scratch, and its float distances need a second radius
// search to be exact. This k-d tree answers the N queries of one estimate in its own leaf order
// (neighbouring queries one after the other), starting each search with the bound that the previous
// query's answer gives (the distance to the closest point is 1-Lipschitz: it grows by at most the
// step from the previous query), and compares double-precision distances in the camera frame, so
// the answer is exact without a second search. On the 216 symmetric-object estimates of the
// MegaPose LM-O file it takes 0.46 s against 1.02 s for KdTree (bench/bench_eval.cpp,
// BM_AddsSymmetricObjects, measures both side by side).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace pose6d::geometry {

class ExactPointTree {
 public:
  // Indexes a copy of the points (model frame, metres). Throws InvalidArgument for no points or a
  // non-finite point (naming its index).
  explicit ExactPointTree(const std::vector<Eigen::Vector3d>& model_points);

  std::size_t size() const { return points_.size(); }

  // ADD-S: the mean over the model points x of min over y of |T_est y - T_gt x|, metres.
  // T_est's linear part must be invertible; any such matrix works (the search bounds use its
  // smallest singular value), a rotation is the fast case.
  double mean_closest_distance(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt) const;

  // Points per leaf: large leaves scan fast (contiguous, branch-free), small ones prune better; 48
  // was the fastest on the LM-O models (24 .. 128 tried).
  static constexpr std::uint32_t kLeafSize = 48;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;              // bounding box of the node's points, model frame
    std::uint32_t begin = 0, end = 0;    // its points: points_[begin, end)
    std::int32_t left = -1, right = -1;  // children; -1 for a leaf
  };
  std::int32_t build(std::vector<std::uint32_t>& order, const std::vector<Eigen::Vector3d>& model_points,
                     std::uint32_t begin, std::uint32_t end);

  std::vector<Node> nodes_;              // nodes_[0] is the root
  std::vector<Eigen::Vector3d> points_;  // the model points in leaf order
};

}  // namespace pose6d::geometry
