#include "pose6d/refine/pose_filter.hpp"

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"

#include <cmath>
#include <string>

namespace pose6d::refine {

void PoseFilterParams::validate() const {
  if (window == 0) throw InvalidArgument("PoseFilterParams.window must be >= 1 frame, got 0");
  if (symmetries.empty()) throw InvalidArgument("PoseFilterParams.symmetries must hold at least the identity, got none");
  for (std::size_t k = 0; k < symmetries.size(); ++k) {
    if (!symmetries[k].matrix().allFinite() || !is_rotation(symmetries[k].linear(), 1e-6)) {
      throw InvalidArgument("PoseFilterParams.symmetries[" + std::to_string(k) +
                            "] must be a rigid transform (a rotation and a finite translation)");
    }
  }
}

std::vector<Eigen::Isometry3d> box_symmetries() {
  Eigen::Isometry3d half_turn = Eigen::Isometry3d::Identity();
  half_turn.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return {Eigen::Isometry3d::Identity(), half_turn};
}

Eigen::Isometry3d nearest_symmetric_pose(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& reference,
                                         const std::vector<Eigen::Isometry3d>& symmetries) {
  Eigen::Isometry3d best = pose;
  double best_angle = rotation_angle_between(pose.linear(), reference.linear());
  for (const Eigen::Isometry3d& S : symmetries) {
    const Eigen::Isometry3d candidate = pose * S;
    const double angle = rotation_angle_between(candidate.linear(), reference.linear());
    if (angle < best_angle) {
      best = candidate;
      best_angle = angle;
    }
  }
  return best;
}

MovingAveragePoseFilter::MovingAveragePoseFilter(const PoseFilterParams& params) : params_(params) {
  params_.validate();
}

Eigen::Isometry3d MovingAveragePoseFilter::add(const Eigen::Isometry3d& pose) {
  if (!is_rotation(pose.linear(), 1e-6) || !pose.translation().allFinite()) {
    throw InvalidArgument("MovingAveragePoseFilter::add: pose must have a rotation and a finite translation");
  }
  if (params_.window == 1) return pose;  // no smoothing: the pose as given (not re-orthonormalised)
  history_.push_back(have_last_ ? nearest_symmetric_pose(pose, last_, params_.symmetries) : pose);
  while (history_.size() > params_.window) history_.pop_front();
  last_ = average_poses(history_);
  have_last_ = true;
  return last_;
}

Eigen::Isometry3d average_poses(const std::deque<Eigen::Isometry3d>& poses) {
  if (poses.empty()) throw InvalidArgument("average_poses: no poses");
  const Eigen::Vector4d reference = quaternion_from_rotation(poses.back().linear());
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  for (const auto& p : poses) {
    Eigen::Vector4d q = quaternion_from_rotation(p.linear());
    if (q.dot(reference) < 0) q = -q;  // same hemisphere as the newest pose
    q_sum += q;
    t_sum += p.translation();
  }
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  mean.linear() = rotation_from_quaternion(q_sum);  // normalises
  mean.translation() = t_sum / static_cast<double>(poses.size());
  return mean;
}

}  // namespace pose6d::refine
