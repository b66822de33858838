#pragma once
// A moving-average filter for a stream of poses ([Deep3DPose] smooths its estimates over the last 15
// frames). Translations are averaged directly; rotations as unit quaternions: each is first put on
// the same hemisphere as the newest one (q and -q are the same rotation, and averaging them would
// cancel), then the normalised mean is taken. For rotations within a few tens of degrees of each
// other, which is what one object's stream holds, this is the chordal L2 mean to second order.
#include <Eigen/Geometry>
#include <cstddef>
#include <deque>
#include <vector>

namespace pose6d::refine {

struct PoseFilterParams {
  std::size_t window = 15;  // frames averaged ([Deep3DPose] uses 15); 1 = no smoothing (poses returned as given)
  // The object's symmetries: transformations S of its own frame with T S looking the same as T
  // (identity first; evaluate::symmetry_transformations gives them for a BOP model). A located box
  // has a half turn about its z axis (box_symmetries()). Each new pose is replaced by the T S nearest
  // in rotation to the last filtered pose before it is averaged, so that a yaw near 0 / pi does not
  // flip between frames and average to a quarter turn.
  std::vector<Eigen::Isometry3d> symmetries{Eigen::Isometry3d::Identity()};

  // Throws InvalidArgument naming the field: window 0, no symmetries, or a symmetry that is not a
  // rigid transform.
  void validate() const;
};

// The symmetries of a box located on a plane: the identity and the half turn about z.
std::vector<Eigen::Isometry3d> box_symmetries();

// Of the poses pose * S (S in symmetries, identity first), the one whose rotation is nearest to the
// reference's (the first of equally near ones).
Eigen::Isometry3d nearest_symmetric_pose(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& reference,
                                         const std::vector<Eigen::Isometry3d>& symmetries);

class MovingAveragePoseFilter {
 public:
  // Throws InvalidArgument for invalid params (PoseFilterParams::validate).
  explicit MovingAveragePoseFilter(const PoseFilterParams& params = {});

  // Adds a pose (throws InvalidArgument if its rotation is not a rotation), aligned by the
  // symmetries to the last filtered pose, and returns the average of the last `window` poses, this
  // one included.
  Eigen::Isometry3d add(const Eigen::Isometry3d& pose);
  // Forgets the history (e.g. when the tracked object changes).
  void reset() {
    history_.clear();
    have_last_ = false;
  }
  std::size_t size() const { return history_.size(); }

 private:
  PoseFilterParams params_;
  std::deque<Eigen::Isometry3d> history_;
  Eigen::Isometry3d last_ = Eigen::Isometry3d::Identity();  // the last filtered pose
  bool have_last_ = false;
};

// The average of a set of poses as above, aligned to the last one. Throws InvalidArgument if empty.
Eigen::Isometry3d average_poses(const std::deque<Eigen::Isometry3d>& poses);

}  // namespace pose6d::refine
