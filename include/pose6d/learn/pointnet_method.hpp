#pragma once
// The learned method "pointnet": the plane locator's segmentation ([PlaneIso]; estimate/locate_method.hpp)
// finds the objects, and each object's points go through the four networks of [PointNetGrasp]
// sections 3.3-3.5: FPS to the model's N points, the unit sphere (eq. 3.8), the classifier, then the
// translation, rotation and sign networks with the predicted class. Each Detection gets the class's
// name and probability and the networks' T_cam_obj (and T_world_obj). A rotation network with the 6D
// head (pose_regressor.hpp) gives the whole rotation, psi's sign included, and the sign network is
// then not run (its folder is still loaded, so that a folder works with either head).
//
// How it joins the estimator registry: the estimate stage cannot depend on this stage (learn comes
// after it and links libtorch), so a program that links learn calls register_pointnet_method() at
// start-up (estimate::add_method); `pose6d estimate --method pointnet` and `pose6d locate
// --classify` run in pose6d-learn, which does (docs/architecture.md "Adding an estimator").
#include <cstdint>
#include <string>

#include "pose6d/estimate/estimator.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/learn/classifier.hpp"
#include "pose6d/learn/pose_regressor.hpp"
#include "pose6d/learn/refine_pose.hpp"

namespace pose6d::learn {

// The model `--model` defaults to: the repository's models/pointnet (trained by `pose6d train
// --task all`, docs/learn.md "The shipped model"), by its path at build time.
std::string default_model_dir();

// The four networks of a `pose6d train --task all` folder: DIR/classify, DIR/translation,
// DIR/rotation, DIR/sign.
struct PointNetModel {
  PointNetClassifier classifier;
  PointNetRegressor translation, rotation, sign;
  int points() const { return classifier.config().points; }
  // Throws IoError naming a missing folder or file, FormatError naming the file for another format
  // version or task, or naming the folders when the four networks take different point counts or classes.
  static PointNetModel load(const std::string& dir);
};

// Runs the networks on each detection's points (Detection::pixels into the frame's depth, deprojected
// at full resolution with `depth`, or into its cloud): sets class_name and class_probability, and with
// `set_pose` T_cam_obj and T_world_obj (in T_world_cam, else in result.world_frame's). An object with
// fewer valid points than the model takes keeps the locator's pose and gets no class, with the
// reason in class_note naming the object. `seed`: FPS's first point. With `refine` (and set_pose)
// each pose is then refined against all of the object's points (refine_primitive_pose from the
// networks' pose and its psi-flipped twin); an object it cannot refine keeps the networks' pose,
// with the reason in class_note. Adds the stage "pointnet" (and "pointnet_icp") to the timings.
void classify_detections(const PointNetModel& model, const estimate::Frame& frame,
                         const geometry::DeprojectParams& depth, bool set_pose, std::uint64_t seed,
                         estimate::EstimateResult& result, const PoseRefineParams* refine = nullptr);

struct PointNetParams {
  std::string model_dir = default_model_dir();  // a `pose6d train --task all` folder
  // The segmentation (the locate method's parameters); its threads are torch's too, its
  // segment.seed FPS's first point.
  estimate::LocateParams locate;
  // Refine the networks' pose by ICP against the object's points (refine_pose.hpp; the method's
  // `icp`, on by default: on the test split it more than halves the networks' translation and
  // rotation errors, docs/learn.md "ICP refinement of the networks' pose").
  bool icp = true;
  PoseRefineParams refine;

  // Throws InvalidArgument naming the field: an empty model_dir, what LocateParams::validate
  // throws, or with icp what PoseRefineParams::validate throws.
  void validate() const;
};

class PointNetEstimator : public estimate::Estimator {
 public:
  // Loads the model (what PointNetModel::load throws). Throws what params.validate() throws.
  explicit PointNetEstimator(const PointNetParams& params);
  const std::string& name() const override;
  estimate::EstimateResult estimate(const estimate::Frame& frame) override;

 private:
  PointNetParams params_;
  estimate::LocateEstimator locate_;
  PointNetModel model_;
};

// "pointnet": its parameters are `model`, `icp` (on, off) and the locate method's.
estimate::MethodInfo pointnet_method();
// estimate::add_method(pointnet_method()), once per program (later calls do nothing).
void register_pointnet_method();

}  // namespace pose6d::learn
