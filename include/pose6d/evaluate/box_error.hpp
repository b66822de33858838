#pragma once
// Errors of a box located on a plane (the plane locator's output) against a ground-truth box model
// resting on that plane: what the demo and bench/eval_locate_synthetic report (issue 4's targets:
// centre error, yaw error modulo the box's symmetry, plane normal error).
#include <Eigen/Geometry>

namespace pose6d {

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

}  // namespace pose6d
