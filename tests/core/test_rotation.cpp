#include "pose6d/core/rotation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"

using namespace pose6d;

namespace {

Eigen::Matrix3d elementary_product(double phi, double theta, double psi) {
  // [PointNetGrasp] eq. 2.3: Rx(phi) Ry(theta) Rz(psi), built independently with Eigen's angle-axis.
  return (Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

}  // namespace

TEST(Euler, ClosedFormEq25MatchesProductOfElementaryRotations) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> a(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const EulerXYZ e{a(rng), a(rng) / 2, a(rng)};
    EXPECT_LT((rotation_from_euler_xyz(e) - elementary_product(e.phi, e.theta, e.psi)).norm(), 1e-12);
  }
}

TEST(Euler, KnownQuarterTurnAboutZ) {
  const Eigen::Matrix3d R = rotation_from_euler_xyz({0, 0, M_PI / 2});
  // x axis goes to y axis.
  EXPECT_LT((R * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(Euler, RoundTripRecoversAnglesAwayFromGimbalLock) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> a(-M_PI + 1e-6, M_PI - 1e-6);
  std::uniform_real_distribution<double> t(-M_PI / 2 + 1e-3, M_PI / 2 - 1e-3);
  for (int i = 0; i < 500; ++i) {
    const EulerXYZ e{a(rng), t(rng), a(rng)};
    const EulerXYZ back = euler_xyz_from_rotation(rotation_from_euler_xyz(e));
    EXPECT_NEAR(back.phi, e.phi, 1e-9);
    EXPECT_NEAR(back.theta, e.theta, 1e-9);
    EXPECT_NEAR(back.psi, e.psi, 1e-9);
  }
}

TEST(Euler, GimbalLockGivesAnEquivalentRotation) {
  for (double theta : {M_PI / 2, -M_PI / 2}) {
    for (double phi : {-2.0, 0.3, 1.4}) {
      const Eigen::Matrix3d R = rotation_from_euler_xyz({phi, theta, 0.7});
      const EulerXYZ back = euler_xyz_from_rotation(R);
      EXPECT_NEAR(back.theta, theta, 1e-12);
      EXPECT_EQ(back.psi, 0.0);
      EXPECT_LT((rotation_from_euler_xyz(back) - R).norm(), 1e-9);
    }
  }
}

TEST(Euler, RejectsNonRotation) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M(0, 0) = 2.0;
  EXPECT_THROW(euler_xyz_from_rotation(M), InvalidArgument);
  EXPECT_THROW(euler_xyz_from_rotation(-Eigen::Matrix3d::Identity()), InvalidArgument);  // det -1
}

TEST(Quaternion, Eq315MatchesEigen) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector4d q(n(rng), n(rng), n(rng), n(rng));
    const Eigen::Quaterniond eq(q[0], q[1], q[2], q[3]);
    EXPECT_LT((rotation_from_quaternion(q) - eq.normalized().toRotationMatrix()).norm(), 1e-12);
  }
}

TEST(Quaternion, RoundTripIncludingHalfTurns) {
  std::mt19937 rng(4);
  std::vector<Eigen::Matrix3d> rotations;
  for (int i = 0; i < 300; ++i) rotations.push_back(random_rotation(rng));
  // Half turns (w = 0), where the naive trace formula divides by zero.
  rotations.push_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix());
  rotations.push_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix());
  rotations.push_back(Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix());
  rotations.push_back(Eigen::Matrix3d::Identity());
  for (const auto& R : rotations) {
    const Eigen::Vector4d q = quaternion_from_rotation(R);
    EXPECT_GE(q[0], 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-12);
    EXPECT_LT((rotation_from_quaternion(q) - R).norm(), 1e-12);
  }
}

TEST(Quaternion, ZeroAndNanAreRejected) {
  EXPECT_THROW(rotation_from_quaternion(Eigen::Vector4d::Zero()), InvalidArgument);
  EXPECT_THROW(rotation_from_quaternion(Eigen::Vector4d(NAN, 0, 0, 1)), InvalidArgument);
}

TEST(Rotation, NearestRotationRepairsANoisyMatrix) {
  std::mt19937 rng(5);
  const Eigen::Matrix3d R = random_rotation(rng);
  Eigen::Matrix3d noisy = R;
  noisy(0, 1) += 1e-3;
  noisy(2, 2) -= 2e-3;
  EXPECT_FALSE(is_rotation(noisy));
  const Eigen::Matrix3d fixed = nearest_rotation(noisy);
  EXPECT_TRUE(is_rotation(fixed, 1e-12));
  EXPECT_LT((fixed - R).norm(), 3e-3);
  // A reflection is mapped to a proper rotation, not kept as det -1.
  EXPECT_TRUE(is_rotation(nearest_rotation(-Eigen::Matrix3d::Identity()), 1e-12));
}

TEST(Rotation, AngleBetweenIsExactForSmallAndLargeAngles) {
  for (double angle : {1e-9, 1e-4, 0.5, 3.0, M_PI}) {
    const Eigen::Matrix3d B = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(rotation_angle_between(Eigen::Matrix3d::Identity(), B), angle, 1e-12 + 1e-9 * angle);
  }
}
