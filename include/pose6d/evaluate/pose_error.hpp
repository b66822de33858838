#pragma once
// Pose errors: how far an estimated pose T_est is from the ground truth T_gt, for one object model
// (model::ObjectModel: its eval_points, diameter_m, symmetry_transforms and eval_tree).
// Every function takes poses T_cam_obj (x_cam = R x_model + t, metres) and returns metres, pixels
// or degrees as its name says. The definitions are those of the BOP toolkit
// (bop_toolkit_lib/pose_error.py), cited at each function; where one departs from the toolkit, the
// comment says how and why.
//
// Symmetry: MSSD, MSPD, the 2D projection error and the rotation/translation pair take the minimum
// over the model's symmetry transformations S (model::symmetry_transformations), so an
// estimate T_gt * S scores exactly like T_gt itself. ADD-S is symmetry-aware by construction
// (closest points), and ADD(-S) picks it for models that declare a symmetry.
//
// Rotations are used as they are, not re-orthonormalised (io::kBopRotationTolerance explains why
// the BOP ground truth is not orthonormal to its last digits).
#include <Eigen/Geometry>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/model/object_model.hpp"

namespace pose6d::evaluate {

// ADD, the average distance of model points ([Hinterstoisser12]; pose_error.add; [Deep3DPose]
// eq. 4.1): mean over the points x of |T_est x - T_gt x|, metres.
double add_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model);

// ADD-S, the average closest-point distance (pose_error.adi): mean over the points x of
// min over y of |T_est y - T_gt x|, metres. Exact: the model's eval_tree (geometry::ExactPointTree)
// prunes with bounds that hold for any invertible linear part and compares double-precision
// camera-frame distances (an R far from a rotation, smallest singular value below half the largest,
// is searched point by point).
double adds_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model);

// ADD(-S): ADD-S when the model declares a symmetry, ADD otherwise (the BOP toolkit's "ad" error in
// scripts/eval_calc_errors.py, which takes ADD-S for the dataset's symmetric objects; for LM-O those
// are exactly the objects whose models_info declares a symmetry, 10 and 11).
double add_s_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model);

// MSSD, the maximum symmetry-aware surface distance (pose_error.mssd, BOP Challenge 2019):
// min over S of max over x of |T_est x - T_gt S x|, metres.
double mssd_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model);

// MSPD, the maximum symmetry-aware projection distance (pose_error.mspd): min over S of max over x
// of |pi(T_est x) - pi(T_gt S x)|, pixels, pi the pinhole projection of `camera` (its K only).
// A point projected from z = 0 makes that symmetry's distance NaN, as in the toolkit (numpy's max
// propagates NaN; the minimum keeps the first value unless a later one is smaller, as Python's min).
// Throws InvalidArgument for an invalid camera (CameraIntrinsics::validate), as projection_error.
double mspd_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const CameraIntrinsics& camera,
                  const model::ObjectModel& model);

// The 2D projection error (Brachmann et al., CVPR'16; pose_error.proj): mean over x of
// |pi(T_est x) - pi(T_gt S x)|, pixels, minimised over the symmetries S (the toolkit's proj has no
// symmetries: with the identity alone this is exactly it).
double projection_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const CameraIntrinsics& camera,
                        const model::ObjectModel& model);

// Rotation error, degrees in [0, 180]: the angle of R_gt^T R_est from its trace and its
// antisymmetric part (pose6d::rotation_angle_between). For rotation matrices this is the toolkit's
// pose_error.re (acos((trace(R_est R_gt^-1) - 1) / 2)); unlike acos of the trace alone it does not
// read a scaled matrix as a rotation: the LM-O ground truth carries scales up to 0.47 %, and acos of
// the trace would give a perfect orthonormal estimate of the can 6.8 degrees of error.
double rotation_error_deg(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt);

// Translation error |t_est - t_gt|, metres (pose_error.te).
double translation_error_m(const Eigen::Vector3d& t_est, const Eigen::Vector3d& t_gt);

// The rotation and translation errors of T_est against T_gt * S for the symmetry S with the smallest
// rotation error (the first such S on ties): symmetry-aware, and the plain pair for the identity.
struct RotationTranslationError {
  double rotation_deg = 0.0;
  double translation_m = 0.0;
};
RotationTranslationError rotation_translation_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt,
                                                    const std::vector<Eigen::Isometry3d>& symmetries);

// The n cm / n degree criterion (Shotton et al., CVPR'13; [DGLL] Table III: "less than 5 cm and
// 5 degrees"): both errors strictly below their limits.
struct CmDegCriterion {
  double max_translation_m = 0.05;  // 5 cm
  double max_rotation_deg = 5.0;    // 5 degrees
};
bool meets_cm_deg(const RotationTranslationError& error, const CmDegCriterion& criterion = {});

}  // namespace pose6d::evaluate
