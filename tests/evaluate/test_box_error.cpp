// evaluate/box_error.hpp: the yardstick of the locator's accuracy tests (tests/estimate,
// tests/cli) and of bench/eval_locate_synthetic. Every expected value here is worked out by hand
// from the pose and the sizes, not by running the functions.
#include "pose6d/evaluate/box_error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace pose6d;
using namespace pose6d::evaluate;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d pose(const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(0.3, -0.2, 1.1);  // the position plays no part
  return T;
}

Eigen::Vector3d on_table(double yaw_deg) { return Eigen::Vector3d(std::cos(yaw_deg * kDeg), std::sin(yaw_deg * kDeg), 0.0); }

}  // namespace

TEST(RestingFootprint, UprightBoxKeepsItsOwnAxes) {
  // Model z along the table normal: x (0.3 m) is the length, y (0.1 m) the width, z (0.2 m) the height.
  const RestingFootprint f = resting_footprint(pose(Eigen::Matrix3d::Identity()), {0.3, 0.1, 0.2}, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(f.length_axis, Eigen::Vector3d(1, 0, 0));
  EXPECT_DOUBLE_EQ(f.length, 0.3);
  EXPECT_DOUBLE_EQ(f.width, 0.1);
  EXPECT_DOUBLE_EQ(f.height, 0.2);
  // The longer in-plane axis is the length, whichever of x and y it is: here y (0.4 m).
  const RestingFootprint g = resting_footprint(pose(Eigen::Matrix3d::Identity()), {0.3, 0.4, 0.2}, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(g.length_axis, Eigen::Vector3d(0, 1, 0));
  EXPECT_DOUBLE_EQ(g.length, 0.4);
  EXPECT_DOUBLE_EQ(g.width, 0.3);
  EXPECT_DOUBLE_EQ(g.height, 0.2);
}

TEST(RestingFootprint, BoxOnItsSideAndTiltedUpVector) {
  // A quarter turn about x: model y points along +z (vertical, so y's 0.3 m is the height), model
  // z along -y and model x along +x lie on the table; z's 0.2 m beats x's 0.1 m as the length.
  Eigen::Matrix3d R;
  R << 1, 0, 0,  //
      0, 0, -1,  //
      0, 1, 0;
  const RestingFootprint f = resting_footprint(pose(R), {0.1, 0.3, 0.2}, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(f.length_axis, Eigen::Vector3d(0, -1, 0));
  EXPECT_DOUBLE_EQ(f.length, 0.2);
  EXPECT_DOUBLE_EQ(f.width, 0.1);
  EXPECT_DOUBLE_EQ(f.height, 0.3);
  // A camera-frame normal (OpenCV: up is -y for a level camera), the box upright in that frame:
  // the model axis nearest -y (model y, |dot| 1) is vertical, even with the normal tilted 20 degrees.
  const Eigen::Vector3d up(0.0, -std::cos(20 * kDeg), std::sin(20 * kDeg));
  const RestingFootprint c = resting_footprint(pose(Eigen::Matrix3d::Identity()), {0.25, 0.15, 0.05}, up);
  EXPECT_EQ(c.length_axis, Eigen::Vector3d(1, 0, 0));  // x (0.25 m) against z (0.05 m)
  EXPECT_DOUBLE_EQ(c.length, 0.25);
  EXPECT_DOUBLE_EQ(c.width, 0.05);
  EXPECT_DOUBLE_EQ(c.height, 0.15);
}

TEST(FootprintYawError, HalfTurnSymmetryOfARectangle) {
  RestingFootprint truth;  // length along x, 0.3 x 0.1
  truth.length = 0.3;
  truth.width = 0.1;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(10), truth, up), 10.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(-10), truth, up), 10.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(170), truth, up), 10.0, 1e-9);  // the box's half turn
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(190), truth, up), 10.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(95), truth, up), 85.0, 1e-9);   // not a quarter turn
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(90), truth, up), 90.0, 1e-9);   // the worst answer
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(180), truth, up), 0.0, 1e-9);
  // An estimated axis tilted out of the plane is projected onto it first: 30 degrees on the table.
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(30) + Eigen::Vector3d(0, 0, 0.7), truth, up), 30.0, 1e-9);
  // The truth's length axis may be tilted too (the model frame of a noisy ground truth).
  truth.length_axis = Eigen::Vector3d(1, 0, -0.4);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(25), truth, up), 25.0, 1e-9);
}

TEST(FootprintYawError, QuarterTurnSymmetryOfASquareWithinTheTolerance) {
  RestingFootprint square;
  square.length = 0.1;
  square.width = 0.1;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(80), square, up), 10.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(100), square, up), 10.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(45), square, up), 45.0, 1e-9);  // the worst answer
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(-260), square, up), 10.0, 1e-9);
  // 0.05 mm apart is still square (default tolerance 0.1 mm); 0.2 mm apart is a rectangle.
  square.width = 0.10005;
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(80), square, up), 10.0, 1e-9);
  square.width = 0.1002;
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(80), square, up), 80.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(on_table(80), square, up, 0.001), 10.0, 1e-9);  // a looser tolerance
}

TEST(FootprintYawError, AnyPlaneNormal) {
  // The table seen by a camera: up = -y. Axes on the table are x and z; a yaw of 15 degrees turns x
  // towards z (or away: the sign does not matter, the error is an absolute angle).
  RestingFootprint truth;
  truth.length = 0.2;
  truth.width = 0.12;
  const Eigen::Vector3d up(0, -1, 0);
  const Eigen::Vector3d est(std::cos(15 * kDeg), 0.0, std::sin(15 * kDeg));
  EXPECT_NEAR(footprint_yaw_error_deg(est, truth, up), 15.0, 1e-9);
  EXPECT_NEAR(footprint_yaw_error_deg(-est, truth, up), 15.0, 1e-9);
}
