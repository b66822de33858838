#include "pose6d/refine/pose_filter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/core/transform.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::refine;
using pose6d::test::expect_error;

namespace {
Eigen::Isometry3d pose(double angle, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}
}  // namespace

TEST(PoseFilter, AveragesTheLastWindowOfPoses) {
  MovingAveragePoseFilter filter({3});
  filter.add(pose(0.0, Eigen::Vector3d::UnitZ(), {0, 0, 0}));
  filter.add(pose(0.1, Eigen::Vector3d::UnitZ(), {0.3, 0, 0}));
  const Eigen::Isometry3d m3 = filter.add(pose(0.2, Eigen::Vector3d::UnitZ(), {0.6, 0, 0}));
  EXPECT_NEAR(m3.translation().x(), 0.3, 1e-12);
  // Rotations about one axis: the quaternion mean of 0, 0.1, 0.2 rad is 0.1 rad.
  EXPECT_NEAR(rotation_distance(m3, pose(0.1, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())), 0.0, 1e-9);
  const Eigen::Isometry3d m4 = filter.add(pose(0.3, Eigen::Vector3d::UnitZ(), {0.9, 0, 0}));  // drops the first
  EXPECT_EQ(filter.size(), 3u);
  EXPECT_NEAR(m4.translation().x(), 0.6, 1e-12);
  EXPECT_NEAR(rotation_distance(m4, pose(0.2, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())), 0.0, 1e-9);
}

TEST(PoseFilter, OppositeQuaternionSignsDoNotCancel) {
  // Near a half turn, quaternion_from_rotation's w >= 0 convention flips the vector part between
  // 179 and 181 degrees: without sign alignment the mean would be far off.
  MovingAveragePoseFilter filter({2});
  filter.add(pose(M_PI - 0.01, Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()));
  const Eigen::Isometry3d m = filter.add(pose(M_PI + 0.01, Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()));
  EXPECT_NEAR(rotation_distance(m, pose(M_PI, Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero())), 0.0, 1e-9);
}

TEST(PoseFilter, ReducesNoiseOnAStaticObject) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  MovingAveragePoseFilter filter;  // window 15
  const Eigen::Isometry3d truth = pose(0.7, Eigen::Vector3d(1, 2, 3), {0.1, 0.2, 0.8});
  double raw_err = 0, filtered_err = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d axis(n(rng), n(rng), n(rng));
    const Eigen::Isometry3d noisy = truth * pose(0.02 * n(rng), axis, 0.005 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Isometry3d f = filter.add(noisy);
    if (i >= 15) {
      raw_err += rotation_distance(noisy, truth);
      filtered_err += rotation_distance(f, truth);
    }
  }
  // Averaging 15 independent samples shrinks the error by about sqrt(15) = 3.9.
  EXPECT_LT(filtered_err, raw_err / 3.0);
}

TEST(PoseFilter, BadInput) {
  EXPECT_THROW(MovingAveragePoseFilter({0}), InvalidArgument);
  MovingAveragePoseFilter filter;
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.linear() *= 2.0;
  EXPECT_THROW(filter.add(bad), InvalidArgument);
  EXPECT_THROW(average_poses({}), InvalidArgument);
  filter.add(Eigen::Isometry3d::Identity());
  filter.reset();
  EXPECT_EQ(filter.size(), 0u);
}

TEST(PoseFilter, SymmetricPosesAreAlignedBeforeAveraging) {
  // A box's yaw reported near 0 and near pi alternately (the same box: a half-turn symmetry).
  // Without its symmetries the mean of 0.02 and pi - 0.02 about z is a quarter turn; with them each
  // new pose is first turned to the equivalent nearest the last filtered pose.
  PoseFilterParams params;
  params.window = 4;
  params.symmetries = box_symmetries();
  MovingAveragePoseFilter filter(params);
  Eigen::Isometry3d out;
  for (int k = 0; k < 6; ++k) {
    const double yaw = k % 2 == 0 ? 0.02 : M_PI - 0.02;
    out = filter.add(pose(yaw, Eigen::Vector3d::UnitZ(), {0.1, 0, 1}));
  }
  // The equivalents of the six yaws nearest the first: 0.02 and -0.02 alternately, mean 0.
  EXPECT_LT(rotation_distance(out, pose(0.0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())), 1e-9);
  MovingAveragePoseFilter plain({4});
  for (int k = 0; k < 6; ++k) out = plain.add(pose(k % 2 == 0 ? 0.02 : M_PI - 0.02, Eigen::Vector3d::UnitZ(), {0.1, 0, 1}));
  EXPECT_NEAR(rotation_distance(out, pose(0.0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())), M_PI / 2, 0.05);

  const Eigen::Isometry3d turned = nearest_symmetric_pose(pose(M_PI - 0.1, Eigen::Vector3d::UnitZ(), {0, 0, 0}),
                                                          Eigen::Isometry3d::Identity(), box_symmetries());
  EXPECT_NEAR(rotation_distance(turned, pose(-0.1, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())), 0.0, 1e-9);
  PoseFilterParams none;
  none.symmetries.clear();
  expect_error<InvalidArgument>([&] { MovingAveragePoseFilter f(none); }, {"PoseFilterParams.symmetries"});
  PoseFilterParams zero;
  zero.window = 0;
  expect_error<InvalidArgument>([&] { MovingAveragePoseFilter f(zero); }, {"PoseFilterParams.window must be >= 1"});
}
