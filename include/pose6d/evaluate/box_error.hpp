#pragma once
// Errors of a box located on a plane (the plane locator's output) against a ground-truth box model
// resting on that plane: what the demo and bench/eval_locate_synthetic report (the locator's
// accuracy targets: centre error, yaw error modulo the box's symmetry, plane normal error).
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

namespace pose6d::evaluate {

// The footprint of a box model resting on a plane: of the model's three axes, the one nearest the
// plane normal is vertical; the other two lie in the plane, the longer one first.
struct RestingFootprint {
  Eigen::Vector3d length_axis = Eigen::Vector3d::UnitX();  // unit, in the frame of `up`
  double length = 0, width = 0, height = 0;                // metres, along the model's own axes
};

// T_frame_obj: the model's pose; size_m: its bounding-box extents along its x, y, z (metres); up:
// the plane normal in the same frame (unit).
RestingFootprint resting_footprint(const Eigen::Isometry3d& T_frame_obj, const Eigen::Vector3d& size_m,
                                   const Eigen::Vector3d& up);

// The angle (degrees) between an estimated x axis and the footprint's length axis, both projected
// onto the plane, modulo the footprint's symmetry: a half turn, or a quarter turn when length and
// width agree within square_tolerance_m (a square footprint, e.g. a cube).
double footprint_yaw_error_deg(const Eigen::Vector3d& estimated_x, const RestingFootprint& truth, const Eigen::Vector3d& up,
                               double square_tolerance_m = 1e-4);

// The angle (degrees) between an estimated plane normal and the true one, sign ignored.
double plane_normal_error_deg(const Eigen::Vector3d& estimated_normal, const Eigen::Vector3d& true_normal);

// A ground-truth box resting on the plane: its pose in the camera frame and its extents along its
// own x, y, z (metres).
struct TruthBox {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

struct BoxMatch {
  std::size_t truth = 0;       // index of the matched ground-truth box
  double centre_error_m = 0;   // distance between the centres
  double yaw_error_deg = 0;    // footprint_yaw_error_deg of the estimate's x axis
};

// Each located box (T_cam_obj, x along its length) matched to the ground-truth box with the nearest
// centre (the first of equally near ones), with its errors; up_cam is the plane normal in the camera
// frame. Throws InvalidArgument when `truth` is empty.
std::vector<BoxMatch> match_boxes(const std::vector<Eigen::Isometry3d>& located, const std::vector<TruthBox>& truth,
                                  const Eigen::Vector3d& up_cam);

}  // namespace pose6d::evaluate
