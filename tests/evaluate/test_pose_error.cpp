// The pose errors: hand-computed cases (a cube, a few points), properties (zero for identical
// poses, invariance to declared symmetries, growth with known perturbations) and ADD-S against the
// brute-force definition.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/model/symmetry.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/ply.hpp"
#include "test_support.hpp"

namespace pose6d::evaluate {
namespace {

using model::make_point_model;
using model::ObjectModel;
using model::symmetry_transformations;

Eigen::Isometry3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

// The eight corners of a cube of side 2a centred at the origin.
std::vector<Eigen::Vector3d> cube_corners(double a) {
  std::vector<Eigen::Vector3d> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back(i & 1 ? a : -a, i & 2 ? a : -a, i & 4 ? a : -a);
  return corners;
}

// A quarter turn about z with exact 0 / +-1 entries (a symmetry of the cube).
Eigen::Isometry3d quarter_turn_z(int k) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int i = 0; i < k; ++i) {
    Eigen::Matrix3d q;
    q << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    R = q * R;
  }
  return pose(R, Eigen::Vector3d::Zero());
}

const Eigen::Isometry3d kGt = pose(rot({1, 2, 3}, 0.7), {0.05, -0.02, 0.8});

CameraIntrinsics camera_100px() {
  CameraIntrinsics c;
  c.fx = c.fy = 100.0;
  c.cx = c.cy = 0.0;
  return c;
}

std::vector<Eigen::Vector3d> random_points(std::size_t n, unsigned seed, double extent) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  return points;
}

double adds_brute_force(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt,
                        const std::vector<Eigen::Vector3d>& pts) {
  double sum = 0.0;
  for (const Eigen::Vector3d& x : pts) {
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& y : pts) best = std::min(best, (T_est * y - T_gt * x).norm());
    sum += best;
  }
  return sum / pts.size();
}

// ---------------------------------------------------------------------------------------------
// Hand-computed cases.

TEST(PoseErrorByHand, CubeShiftedAndTurned) {
  const double a = 0.05;
  const ObjectModel cube = make_point_model(cube_corners(a), 2 * a * std::sqrt(3.0));
  const Eigen::Isometry3d T_gt = pose(Eigen::Matrix3d::Identity(), {0, 0, 1});
  // Shifted 1 cm along x: every corner moves 1 cm.
  const Eigen::Isometry3d shifted = pose(Eigen::Matrix3d::Identity(), {0.01, 0, 1});
  EXPECT_DOUBLE_EQ(add_error(shifted, T_gt, cube), 0.01);
  EXPECT_DOUBLE_EQ(mssd_error(shifted, T_gt, cube), 0.01);
  EXPECT_DOUBLE_EQ(translation_error_m(shifted.translation(), T_gt.translation()), 0.01);
  EXPECT_DOUBLE_EQ(rotation_error_deg(shifted.linear(), T_gt.linear()), 0.0);
  // ADD-S: the closest corner of the shifted cube is the same corner, 1 cm away (the side is 10 cm).
  EXPECT_DOUBLE_EQ(adds_error(shifted, T_gt, cube), 0.01);
  // A quarter turn about z: each corner (x, y, z) goes to (-y, x, z), |diff| = sqrt(2 (x^2 + y^2)) = 2a.
  const Eigen::Isometry3d turned = T_gt * quarter_turn_z(1);
  EXPECT_DOUBLE_EQ(add_error(turned, T_gt, cube), 2 * a);
  EXPECT_DOUBLE_EQ(mssd_error(turned, T_gt, cube), 2 * a);
  EXPECT_DOUBLE_EQ(rotation_error_deg(turned.linear(), T_gt.linear()), 90.0);
  // ... but the turned cube's corners are the same corners: ADD-S is 0.
  EXPECT_EQ(adds_error(turned, T_gt, cube), 0.0);
}

TEST(PoseErrorByHand, AddsOnTwoPoints) {
  // Points 0 and 1 m along x. Estimate shifted by s along x: its points are s and 1 + s.
  const ObjectModel two = make_point_model({{0, 0, 0}, {1, 0, 0}}, 1.0);
  const Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
  // s = 0.3: closest to 0 is 0.3 (0.3), closest to 1 is 1.3 (0.3): ADD-S 0.3, ADD 0.3.
  EXPECT_DOUBLE_EQ(adds_error(pose(Eigen::Matrix3d::Identity(), {0.3, 0, 0}), T_gt, two), 0.3);
  // s = 0.6: closest to 0 is 0.6 (0.6), closest to 1 is 0.6 (0.4): ADD-S 0.5, ADD 0.6.
  const Eigen::Isometry3d s06 = pose(Eigen::Matrix3d::Identity(), {0.6, 0, 0});
  EXPECT_DOUBLE_EQ(adds_error(s06, T_gt, two), 0.5);
  EXPECT_DOUBLE_EQ(add_error(s06, T_gt, two), 0.6);
  EXPECT_DOUBLE_EQ(add_s_error(s06, T_gt, two), 0.6);  // no symmetry declared: ADD
  const ObjectModel two_symmetric = make_point_model(
      {{0, 0, 0}, {1, 0, 0}}, 1.0, {Eigen::Isometry3d::Identity(), pose(rot({0, 0, 1}, M_PI), {1, 0, 0})});
  EXPECT_DOUBLE_EQ(add_s_error(s06, T_gt, two_symmetric), 0.5);  // symmetric: ADD-S
}

TEST(PoseErrorByHand, MspdAndProjectionErrorInPixels) {
  // fx = fy = 100, principal point 0: a point at depth z shifted by 1 cm along x moves 1 / z px.
  const ObjectModel m = make_point_model({{0, 0, 1}, {0, 0, 2}}, 1.0);
  const Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d shifted = pose(Eigen::Matrix3d::Identity(), {0.01, 0, 0});
  EXPECT_DOUBLE_EQ(mspd_error(shifted, T_gt, camera_100px(), m), 1.0);         // max(1, 0.5)
  EXPECT_DOUBLE_EQ(projection_error(shifted, T_gt, camera_100px(), m), 0.75);  // mean(1, 0.5)
  // A point projected from z = 0 makes MSPD NaN, as numpy's max does.
  const ObjectModel at_centre = make_point_model({{0, 0, 0}, {0, 0, 1}}, 1.0);
  EXPECT_TRUE(std::isnan(mspd_error(shifted, T_gt, camera_100px(), at_centre)));
  // A camera with fx = 0 would project every point onto the principal point (MSPD 0 for any pose):
  // it is refused.
  CameraIntrinsics flat = camera_100px();
  flat.fx = 0;
  EXPECT_THROW(mspd_error(shifted, T_gt, flat, m), InvalidArgument);
  EXPECT_THROW(projection_error(shifted, T_gt, flat, m), InvalidArgument);
}

TEST(PoseErrorByHand, MssdIsTheLargestPointDistanceAndMinimumOverSymmetries) {
  // Points (0.1, 0, 0) and (-0.2, 0, 0); a half turn about z maps x to -x.
  const std::vector<Eigen::Vector3d> pts{{0.1, 0, 0}, {-0.2, 0, 0}};
  const Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
  const Eigen::Isometry3d half = pose(rot({0, 0, 1}, M_PI), Eigen::Vector3d::Zero());
  // Without symmetry: the half turn moves the points by 0.2 and 0.4: MSSD 0.4, ADD 0.3.
  const ObjectModel plain = make_point_model(pts, 0.3);
  EXPECT_NEAR(mssd_error(half, T_gt, plain), 0.4, 1e-15);
  EXPECT_NEAR(add_error(half, T_gt, plain), 0.3, 1e-15);
  // With the half turn declared a symmetry, the estimate is exact.
  const ObjectModel symmetric = make_point_model(pts, 0.3, {Eigen::Isometry3d::Identity(), half});
  EXPECT_EQ(mssd_error(T_gt * half, T_gt, symmetric), 0.0);
}

TEST(PoseErrorByHand, RotationErrorViaTheTrace) {
  const Eigen::Matrix3d R = rot({1, 2, 3}, 0.4);
  for (double deg : {1e-6, 0.5, 5.0, 90.0, 179.0, 180.0}) {
    EXPECT_NEAR(rotation_error_deg(rot({0, 1, 1}, deg * M_PI / 180.0) * R, R), deg, 1e-9) << deg;
  }
  // A scaled ground truth (LM-O: up to 0.47 %) does not read as a rotation: acos of the trace of
  // R_est R_gt^-1 would give 6.8 degrees here.
  const Eigen::Matrix3d scaled = 1.0047 * R;
  EXPECT_NEAR(rotation_error_deg(R, scaled), 0.0, 1e-12);
  const double acos_trace = std::acos(std::min(1.0, 0.5 * ((R * scaled.inverse()).trace() - 1.0))) * 180.0 / M_PI;
  EXPECT_GT(acos_trace, 6.5);
}

TEST(PoseErrorByHand, CmDegIsStrictlyBelowBothLimits) {
  EXPECT_TRUE(meets_cm_deg({4.99, 0.0499}));
  EXPECT_FALSE(meets_cm_deg({5.0, 0.01}));
  EXPECT_FALSE(meets_cm_deg({1.0, 0.05}));
  EXPECT_TRUE(meets_cm_deg({9.0, 0.09}, {0.1, 10.0}));
}

TEST(PoseErrorByHand, BadModelsAreNamedErrors) {
  test::expect_error<InvalidArgument>([] { make_point_model({}, 1.0); }, {"no points"});
  test::expect_error<InvalidArgument>([] { make_point_model({{0, 0, 0}}, 0.0); }, {"diameter"});
  test::expect_error<InvalidArgument>([] { make_point_model({{0, 0, std::nan("")}}, 1.0); }, {"point 0"});
  test::expect_error<InvalidArgument>([] { make_point_model({{0, 0, 0}}, 1.0, {}); }, {"symmetry"});
}

// ---------------------------------------------------------------------------------------------
// Properties.

TEST(PoseErrorProperties, IdenticalPosesScoreExactlyZero) {
  const ObjectModel m = make_point_model(random_points(500, 1, 0.1), 0.35);
  // A non-orthonormal ground truth as in LM-O: used as it is, still exactly zero against itself.
  Eigen::Isometry3d T = kGt;
  T.linear() *= 1.0047;
  for (const Eigen::Isometry3d& P : {kGt, T}) {
    EXPECT_EQ(add_error(P, P, m), 0.0);
    EXPECT_EQ(adds_error(P, P, m), 0.0);
    EXPECT_EQ(mssd_error(P, P, m), 0.0);
    EXPECT_EQ(mspd_error(P, P, camera_100px(), m), 0.0);
    EXPECT_EQ(projection_error(P, P, camera_100px(), m), 0.0);
    EXPECT_EQ(rotation_error_deg(P.linear(), P.linear()), 0.0);
    EXPECT_EQ(translation_error_m(P.translation(), P.translation()), 0.0);
  }
}

TEST(PoseErrorProperties, AnEstimateRotatedByADeclaredSymmetryScoresAsExact) {
  // The cube with its four quarter turns about z declared.
  std::vector<Eigen::Isometry3d> turns;
  for (int k = 0; k < 4; ++k) turns.push_back(quarter_turn_z(k));
  const ObjectModel cube = make_point_model(cube_corners(0.05), 0.1 * std::sqrt(3.0), turns);
  const CameraIntrinsics camera = camera_100px();
  for (int k = 1; k < 4; ++k) {
    const Eigen::Isometry3d T_est = kGt * turns[k];
    EXPECT_EQ(mssd_error(T_est, kGt, cube), 0.0) << k;
    EXPECT_EQ(mspd_error(T_est, kGt, camera, cube), 0.0) << k;
    EXPECT_EQ(projection_error(T_est, kGt, camera, cube), 0.0) << k;
    const RotationTranslationError rt = rotation_translation_error(T_est, kGt, cube.symmetry_transforms);
    EXPECT_EQ(rt.rotation_deg, 0.0) << k;
    EXPECT_EQ(rt.translation_m, 0.0) << k;
    EXPECT_TRUE(meets_cm_deg(rt));
    EXPECT_NEAR(add_s_error(T_est, kGt, cube), 0.0, 1e-16) << k;  // corners onto corners
    // Without the declaration the same estimate is a quarter turn off.
    EXPECT_NEAR(rotation_error_deg(T_est.linear(), kGt.linear()), 90.0 * (k == 2 ? 2 : 1), 1e-9) << k;
  }
}

TEST(PoseErrorProperties, LmoEggboxDeclaredSymmetryScoresAsExact) {
  POSE6D_REQUIRE_DATA();
  const auto info = io::read_models_info(test::shared_data("lmo/models_eval/models_info.json")).at(10);
  const TriangleMesh mesh = io::read_ply_mesh(test::shared_data("lmo/models_eval/obj_000010.ply"), 0.001);
  std::vector<Eigen::Vector3d> points;
  for (const auto& v : mesh.vertices) points.push_back(v.cast<double>());
  const ObjectModel eggbox = make_point_model(points, info.diameter, symmetry_transformations(info));
  ASSERT_EQ(eggbox.symmetry_transforms.size(), 2u);
  const Eigen::Isometry3d T_est = kGt * eggbox.symmetry_transforms[1];  // turned 180 degrees about z
  EXPECT_EQ(mssd_error(T_est, kGt, eggbox), 0.0);
  EXPECT_EQ(mspd_error(T_est, kGt, CameraIntrinsics{}, eggbox), 0.0);
  EXPECT_EQ(rotation_translation_error(T_est, kGt, eggbox.symmetry_transforms).rotation_deg, 0.0);
  // The mesh is only nearly symmetric: ADD-S is small (2.1 mm) but not zero, plain ADD is large.
  EXPECT_LT(adds_error(T_est, kGt, eggbox), 0.003);
  EXPECT_GT(adds_error(T_est, kGt, eggbox), 0.0);
  EXPECT_GT(add_error(T_est, kGt, eggbox), 0.05);
}

TEST(PoseErrorProperties, ErrorsGrowAsExpectedWithKnownPerturbations) {
  const double a = 0.05;
  const ObjectModel cube = make_point_model(cube_corners(a), 2 * a * std::sqrt(3.0));
  double previous_add = 0.0;
  for (double d : {0.001, 0.01, 0.05}) {
    // A translation by d along any direction moves every point by d.
    const Eigen::Isometry3d T = pose(kGt.linear(), kGt.translation() + d * Eigen::Vector3d(1, 2, 2) / 3.0);
    EXPECT_NEAR(add_error(T, kGt, cube), d, 1e-15);
    EXPECT_NEAR(mssd_error(T, kGt, cube), d, 1e-15);
    EXPECT_NEAR(translation_error_m(T.translation(), kGt.translation()), d, 1e-15);
  }
  for (double deg : {1.0, 5.0, 30.0, 60.0}) {
    // A rotation by theta about the model's z axis moves each corner by 2 sin(theta / 2) a sqrt(2).
    const double theta = deg * M_PI / 180.0;
    const Eigen::Isometry3d T = kGt * pose(rot({0, 0, 1}, theta), Eigen::Vector3d::Zero());
    const double moved = 2.0 * std::sin(theta / 2.0) * a * std::sqrt(2.0);
    EXPECT_NEAR(add_error(T, kGt, cube), moved, 1e-15);
    EXPECT_NEAR(mssd_error(T, kGt, cube), moved, 1e-15);
    EXPECT_NEAR(rotation_error_deg(T.linear(), kGt.linear()), deg, 1e-9);
    EXPECT_GT(add_error(T, kGt, cube), previous_add);
    previous_add = add_error(T, kGt, cube);
  }
}

TEST(PoseErrorProperties, AddsEqualsTheBruteForceDefinition) {
  const std::vector<Eigen::Vector3d> pts = random_points(700, 7, 0.08);
  const ObjectModel m = make_point_model(pts, 0.28);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d T_est =
        kGt * pose(rot({n(rng), n(rng), n(rng)}, 0.05 * i), 0.004 * i * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    if (i % 5 == 4) T_est.linear() *= 1.01;  // not orthonormal: the bounds use the singular values
    if (i % 5 == 3) T_est.linear() = T_est.linear() * Eigen::Vector3d(1.0, 1.3, 0.8).asDiagonal();  // sheared
    const double expected = adds_brute_force(T_est, kGt, pts);
    EXPECT_NEAR(adds_error(T_est, kGt, m), expected, 1e-14) << i;
  }
  // Far from any rotation (singular values 1 and 0.1): the point-by-point fallback, same value.
  Eigen::Isometry3d flat = kGt;
  flat.linear() = flat.linear() * Eigen::Vector3d(1.0, 1.0, 0.1).asDiagonal();
  EXPECT_NEAR(adds_error(flat, kGt, m), adds_brute_force(flat, kGt, pts), 1e-15);
}

}  // namespace
}  // namespace pose6d::evaluate
