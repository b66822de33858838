#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/refine/rigid_fit.hpp"
#include "refine_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::refine;
using test::angle_deg;
using test::expect_error;

std::vector<Eigen::Vector3d> random_points(std::size_t n, double extent_m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-extent_m, extent_m);
  std::vector<Eigen::Vector3d> points(n);
  for (Eigen::Vector3d& p : points) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return points;
}

std::vector<Eigen::Vector3d> moved(const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& T) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : points) out.push_back(T * p);
  return out;
}

Eigen::Isometry3d some_pose(std::mt19937_64& rng) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = test::random_rotation(rng);
  T.translation() = Eigen::Vector3d(0.05, -0.1, 0.9);
  return T;
}

TEST(RigidFit, RecoversAnExactMotionOfModelPoints) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(7);
  for (const model::ObjectModel& m : test::lmo_models()) {
    const Eigen::Isometry3d T = some_pose(rng);
    const std::vector<Eigen::Vector3d> target = moved(m.eval_points, T);
    const RigidFit f = fit_rigid(m.eval_points, target);
    ASSERT_TRUE(f.ok()) << m.obj_id;
    EXPECT_LT((f.T.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-9) << m.obj_id;
    EXPECT_LT(f.rms_m, 1e-9);
  }
}

TEST(RigidFit, IsTheLeastSquaresOptimumUnderNoise) {
  std::mt19937_64 rng(11);
  const std::vector<Eigen::Vector3d> source = random_points(500, 0.1, rng);
  const Eigen::Isometry3d T = some_pose(rng);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<Eigen::Vector3d> target = moved(source, T);
  for (Eigen::Vector3d& d : target) d += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const RigidFit f = fit_rigid(source, target);
  ASSERT_TRUE(f.ok());
  // The true motion cannot fit better than the least-squares one, nor any small turn of it.
  auto rms = [&](const Eigen::Isometry3d& X) {
    double s = 0.0;
    for (std::size_t i = 0; i < source.size(); ++i) s += (X * source[i] - target[i]).squaredNorm();
    return std::sqrt(s / source.size());
  };
  EXPECT_NEAR(f.rms_m, rms(f.T), 1e-12);
  EXPECT_LE(f.rms_m, rms(T));
  for (int k = 0; k < 3; ++k) {
    Eigen::Isometry3d turned = f.T;
    turned.linear() = Eigen::AngleAxisd(1e-3, Eigen::Vector3d::Unit(k)).toRotationMatrix() * f.T.linear();
    EXPECT_LT(f.rms_m, rms(turned));
  }
  EXPECT_LT(angle_deg(f.T.linear(), T.linear()), 0.5);
  EXPECT_LT((f.T.translation() - T.translation()).norm(), 0.001);
}

TEST(RigidFit, WeightZeroLeavesAPairOutAndWeightsMatchTheSubsetFit) {
  std::mt19937_64 rng(3);
  const std::vector<Eigen::Vector3d> source = random_points(40, 0.1, rng);
  const Eigen::Isometry3d T = some_pose(rng);
  std::vector<Eigen::Vector3d> target = moved(source, T);
  std::vector<double> weights(source.size(), 1.0);
  for (std::size_t i = 0; i < 10; ++i) {  // ten wrong pairs, weight 0
    target[i] += Eigen::Vector3d(0.05, 0.02, -0.03);
    weights[i] = 0.0;
  }
  const RigidFit weighted = fit_rigid(source, target, weights);
  ASSERT_TRUE(weighted.ok());
  EXPECT_LT((weighted.T.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  const RigidFit plain = fit_rigid(source, target);
  EXPECT_GT((plain.T.matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-3);  // the wrong pairs pull it off

  // Weight 2 on a pair is the pair counted twice.
  std::mt19937_64 rng2(5);
  std::normal_distribution<double> noise(0.0, 0.003);
  std::vector<Eigen::Vector3d> noisy = moved(source, T);
  for (Eigen::Vector3d& d : noisy) d += Eigen::Vector3d(noise(rng2), noise(rng2), noise(rng2));
  std::vector<double> twice(source.size(), 1.0);
  twice[0] = 2.0;
  std::vector<Eigen::Vector3d> source_dup = source, target_dup = noisy;
  source_dup.push_back(source[0]);
  target_dup.push_back(noisy[0]);
  const RigidFit a = fit_rigid(source, noisy, twice);
  const RigidFit b = fit_rigid(source_dup, target_dup);
  EXPECT_LT((a.T.matrix() - b.T.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RigidFit, GivesARotationWhereTheCrossCovarianceIsAReflection) {
  // Points on the plane z = 0 mirrored in x: plain SVD gives the reflection diag(-1, 1, 1), but the
  // half turn about y maps them the same, and that is the rigid answer ([Umeyama]'s correction).
  std::vector<Eigen::Vector3d> source, target;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int i = 0; i < 30; ++i) {
    source.emplace_back(u(rng), u(rng), 0.0);
    target.emplace_back(-source.back().x(), source.back().y(), 0.0);
  }
  const RigidFit f = fit_rigid(source, target);
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(f.T.linear().determinant(), 1.0, 1e-12);
  EXPECT_LT(f.rms_m, 1e-12);
  EXPECT_NEAR(angle_deg(f.T.linear(), Eigen::Matrix3d::Identity()), 180.0, 1e-6);
}

TEST(RigidFit, ReportsTooFewAndCollinearPoints) {
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(fit_rigid(two, two).status, RigidFitStatus::too_few_points);
  const std::vector<Eigen::Vector3d> three{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  EXPECT_EQ(fit_rigid(three, three, {1.0, 0.0, 1.0}).status, RigidFitStatus::too_few_points);
  EXPECT_TRUE(fit_rigid(three, three).ok());

  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(0.01 * i, 0.02 * i, -0.01 * i);
  const RigidFit on_line = fit_rigid(line, line);
  EXPECT_EQ(on_line.status, RigidFitStatus::degenerate);
  EXPECT_STREQ(rigid_fit_status_name(on_line.status), "degenerate");
  EXPECT_TRUE(on_line.T.isApprox(Eigen::Isometry3d::Identity()));
  // One point 0.16 mm off the line spreads them by 0.05 mm across it: still a line at the default
  // 0.1 mm tolerance; 4 mm off (1.3 mm of spread) is not.
  std::vector<Eigen::Vector3d> near_line = line;
  near_line[5] += Eigen::Vector3d(0.0, 0.0, 5e-5 * 3.2);
  EXPECT_EQ(fit_rigid(near_line, near_line).status, RigidFitStatus::degenerate);
  near_line[5] = line[5] + Eigen::Vector3d(0.003, -0.003, 0.0);
  EXPECT_TRUE(fit_rigid(near_line, near_line).ok());

  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(fit_rigid(same, same).status, RigidFitStatus::degenerate);
}

TEST(RigidFit, SubsetFitEqualsTheFitOfTheGatheredPairs) {
  std::mt19937_64 rng(9);
  const std::vector<Eigen::Vector3d> source = random_points(50, 0.1, rng);
  std::vector<Eigen::Vector3d> target = random_points(50, 0.1, rng);
  const std::vector<std::uint32_t> subset{3, 17, 4, 40, 22};
  std::vector<Eigen::Vector3d> s, t;
  for (const std::uint32_t k : subset) {
    s.push_back(source[k]);
    t.push_back(target[k]);
  }
  const RigidFit a = fit_rigid_subset(source, target, subset);
  const RigidFit b = fit_rigid(s, t);
  ASSERT_TRUE(a.ok());
  EXPECT_LT((a.T.matrix() - b.T.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(a.rms_m, b.rms_m, 1e-12);
  expect_error<InvalidArgument>([&] { fit_rigid_subset(source, target, {1, 2, 50}); },
                                {"fit_rigid_subset", "index 50", "out of range"});
}

TEST(RigidFit, BadInputIsAnErrorNamingIt) {
  const std::vector<Eigen::Vector3d> three{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {0.1, 0, 0}};
  expect_error<InvalidArgument>([&] { fit_rigid(three, two); }, {"fit_rigid", "3 points", "2"});
  std::vector<Eigen::Vector3d> bad = three;
  bad[2].y() = std::nan("");
  expect_error<InvalidArgument>([&] { fit_rigid(three, bad); }, {"point pair 2", "not finite"});
  expect_error<InvalidArgument>([&] { fit_rigid(three, three, {1.0, -1.0, 1.0}); }, {"weights[1]", ">= 0", "-1"});
  expect_error<InvalidArgument>([&] { fit_rigid(three, three, {1.0, 1.0}); }, {"weights has 2 values"});
  RigidFitParams p;
  p.min_spread_m = -1.0;
  expect_error<InvalidArgument>([&] { fit_rigid(three, three, {}, p); }, {"RigidFitParams.min_spread_m", ">= 0", "-1"});
}

}  // namespace
