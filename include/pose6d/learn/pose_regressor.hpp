#pragma once
// The three PointNet-like pose networks of [PointNetGrasp] section 3.5 (Figs. 3.5-3.7): each takes an
// object's unit-sphere points (object_points.hpp) with its class as a one-hot vector concatenated to
// every point ([PointNetGrasp] Fig. 3.4, the "point-class fusion"), and gives
//   translation  network 1: the object's origin, with residual blocks in its shared MLP;
//   rotation     network 2: (phi, theta, |psi|) of R = Rx(phi) Ry(theta) Rz(psi) (eq. 2.5), with a
//                feature transform (and its orthogonality regulariser, eq. 3.4), no residual; or,
//                beyond the source, the 6D head of [Zhou19]: six numbers that Gram-Schmidt turns
//                into R itself, sign of psi included (RotationHead);
//   sign         network 3: the probability that psi > 0 (sigmoid, eq. 3.11; trained with the binary
//                cross-entropy, eq. 3.12), shaped like network 1.
// The translation is regressed in the unit sphere's frame, (t - centroid) / r (eq. 3.8), and turned
// back into metres with the centroid and radius the object kept. Torch-free header.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose6d/learn/object_points.hpp"

namespace pose6d::learn {

enum class PoseTask { translation, rotation, sign };
const char* pose_task_name(PoseTask task);  // "translation", "rotation", "sign"
// Throws InvalidArgument naming `name` unless it is one of pose_task_name's.
PoseTask pose_task_from_name(const std::string& name);

// What the rotation network outputs.
//   euler  [PointNetGrasp] Fig. C.2: (phi, theta, |psi|), trained with L1 or L2 on the angles; the
//          sign network gives psi's sign. Table C.2's angles make the target jump where two poses
//          look the same (a cube at psi = +45 degrees is the cube at -45), so the loss averages them.
//   six_d  [Zhou19]: two 3-vectors, Gram-Schmidt gives R_world_obj (rotation_6d.hpp), trained on a
//          rotation distance minimised over the model's symmetries: continuous, so no jump, and the
//          sign of psi is part of R (the sign network is not needed for the rotation).
enum class RotationHead { euler, six_d };
const char* rotation_head_name(RotationHead head);  // "euler", "6d"
// Throws InvalidArgument naming `name` unless it is one of rotation_head_name's.
RotationHead rotation_head_from_name(const std::string& name);

struct RegressorConfig {
  PoseTask task = PoseTask::translation;
  // Task rotation only; the others ignore it. euler: the 6D head learnt slower on the primitives
  // (docs/learn.md "The rotation heads compared").
  RotationHead rotation_head = RotationHead::euler;
  int points = 256;           // points per object, in [16, 8192] (as ClassifierConfig::points)
  int global_features = 256;  // width g of the global feature ([PointNetGrasp]: 1024); layers are
                              // fixed fractions of it as in the classifier: a multiple of 16 in [64, 2048]
  int classes = 7;            // width of the one-hot class vector, >= 1
  // Width p of the per-point features, as ClassifierConfig::point_features: the point layers are
  // p, p | p, 2p, g (with the residual blocks or the rotation network's p x p feature T-Net).
  // 0: g / 16, the widths of the model folders before there was a choice; else in [4, g].
  int point_features = 0;
  int point_width() const { return point_features > 0 ? point_features : global_features / 16; }

  // Throws InvalidArgument naming the field, the allowed range and the value.
  void validate() const;
};

// One object's output; a network fills the fields of its task only.
struct PoseOutput {
  Eigen::Vector3d translation_m = Eigen::Vector3d::Zero();  // translation: T_cam_obj's t, camera frame
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();      // rotation, euler head: phi, theta, |psi| (radians)
  // rotation, 6D head: R_world_obj in the frame the data were made in (a camera looking straight
  // down, primitive_samples.hpp), with psi's sign; the identity for the euler head.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double psi_positive = 0.5;                                // sign: P(psi > 0)
};

class PointNetRegressor {
 public:
  // A fresh network, weights initialised from `seed`. Throws what config.validate() throws.
  explicit PointNetRegressor(const RegressorConfig& config, std::uint64_t seed = 0);
  ~PointNetRegressor();
  PointNetRegressor(PointNetRegressor&&) noexcept;
  PointNetRegressor& operator=(PointNetRegressor&&) noexcept;

  const RegressorConfig& config() const;

  // Inference (evaluation mode, no gradients), deterministic on one thread. labels[i] is object i's
  // class (the classifier's prediction, or the truth). Throws InvalidArgument naming the object whose
  // point count is not config().points or whose label is outside [0, classes), or for a count of
  // labels other than the count of objects.
  std::vector<PoseOutput> predict(const std::vector<ObjectPoints>& objects, const std::vector<int>& labels) const;

  // Writes the model folder (created if missing): model.json (task, "regressor" shape) and
  // <task>.pt. Throws IoError.
  void save(const std::string& dir) const;
  // Reads a folder `save` wrote: IoError naming a missing file, FormatError naming the file for another
  // format version, another task than the folder's, or weights that do not fit the stated shape.
  static PointNetRegressor load(const std::string& dir);

  // The network itself, for the learn stage's own sources; its type is private.
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose6d::learn
