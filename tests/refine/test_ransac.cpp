#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/refine/ransac.hpp"
#include "refine_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::refine;
using test::angle_deg;
using test::expect_error;

// Correspondences as a descriptor matcher makes them: each model surface point paired with its
// measured position (the pose plus 1.5 mm of Gaussian noise, the Kinect's at 1 m), except an
// `outlier_fraction` of them, paired with the measured position of another, random point of the
// object (a wrong match on the object itself) or, for every third one, with a random point of the
// 0.5 m cube around it (clutter).
struct Matches {
  std::vector<Eigen::Vector3d> source, target;
  std::set<std::uint32_t> true_inliers;
};
Matches make_matches(const model::ObjectModel& m, const Eigen::Isometry3d& T, double outlier_fraction, std::size_t n,
                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, m.surface.size() - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> cube(-0.25, 0.25);
  std::normal_distribution<double> noise(0.0, 0.0015);
  auto at = [&](std::size_t i) { return Eigen::Vector3d(m.surface.x[i], m.surface.y[i], m.surface.z[i]); };
  Matches out;
  const std::size_t outliers = static_cast<std::size_t>(std::round(outlier_fraction * static_cast<double>(n)));
  std::vector<bool> is_outlier(n, false);
  std::fill(is_outlier.begin(), is_outlier.begin() + static_cast<std::ptrdiff_t>(outliers), true);
  std::shuffle(is_outlier.begin(), is_outlier.end(), rng);
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d s = at(pick(rng));
    Eigen::Vector3d d;
    if (!is_outlier[k]) {
      d = T * s;
      out.true_inliers.insert(static_cast<std::uint32_t>(k));
    } else if (k % 3 == 0) {
      d = T.translation() + Eigen::Vector3d(cube(rng), cube(rng), cube(rng));
    } else {
      d = T * at(pick(rng));
    }
    out.source.push_back(s);
    out.target.push_back(d + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

Eigen::Isometry3d pose_of(std::mt19937_64& rng) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = test::random_rotation(rng);
  T.translation() = Eigen::Vector3d(-0.1, 0.05, 0.85);
  return T;
}

// The ADD of the estimate ([Hinterstoisser12]) over the model's eval points, computed here.
double add_m(const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt, const model::ObjectModel& m) {
  double sum = 0.0;
  for (const Eigen::Vector3d& p : m.eval_points) sum += (est * p - gt * p).norm();
  return sum / static_cast<double>(m.eval_points.size());
}

void expect_recovers(RansacMethod method) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(21);
  RansacParams p;
  p.method = method;
  int trials = 0;
  for (const int obj_id : {1, 6, 8, 9, 12}) {
    const model::ObjectModel& m = test::lmo_models().at(obj_id);
    for (const double outliers : {0.5, 0.7, 0.9}) {
      const Eigen::Isometry3d T = pose_of(rng);
      const Matches c = make_matches(m, T, outliers, 1000, 100 * obj_id + static_cast<int>(outliers * 10));
      p.seed = static_cast<std::uint64_t>(trials++);
      const RansacResult r = ransac_rigid(c.source, c.target, p);
      ASSERT_TRUE(r.found) << r.reason;
      // With 1.5 mm noise on 100-500 inliers the refit pose is within a degree and 3 mm.
      EXPECT_LT(angle_deg(r.T.linear(), T.linear()), 1.0) << obj_id << " at " << outliers;
      EXPECT_LT((r.T.translation() - T.translation()).norm(), 0.003) << obj_id << " at " << outliers;
      EXPECT_LT(add_m(r.T, T, m), 0.02 * m.diameter_m) << obj_id << " at " << outliers;
      // The reported inliers are the pairs within the threshold of the true pose, up to 3 % of them
      // (pairs near the threshold fall either side), counted here.
      std::set<std::uint32_t> within;
      double gt_squared = 0.0;
      for (std::uint32_t k = 0; k < c.source.size(); ++k) {
        if ((T * c.source[k] - c.target[k]).norm() <= p.inlier_threshold_m) within.insert(k);
      }
      std::size_t common = 0;
      for (const std::uint32_t k : r.inliers) {
        common += within.count(k);
        gt_squared += (T * c.source[k] - c.target[k]).squaredNorm();
      }
      const std::size_t differ = within.size() + r.inliers.size() - 2 * common;
      EXPECT_LE(static_cast<double>(differ), 0.03 * static_cast<double>(within.size())) << obj_id << " at " << outliers;
      EXPECT_GE(within.size(), c.true_inliers.size());
      EXPECT_NEAR(r.inlier_fraction, static_cast<double>(r.inliers.size()) / 1000.0, 1e-12);
      EXPECT_TRUE(std::is_sorted(r.inliers.begin(), r.inliers.end()));
      // Least squares on its inliers: no worse than the true pose on the same pairs.
      EXPECT_LE(r.inlier_rms_m, std::sqrt(gt_squared / static_cast<double>(r.inliers.size())) + 1e-12);
      EXPECT_GT(r.refits, 0);
    }
  }
}

TEST(Ransac, StandardRecoversThePoseWith50To90PercentOutliers) { expect_recovers(RansacMethod::standard); }
TEST(Ransac, PreemptiveRecoversThePoseWith50To90PercentOutliers) { expect_recovers(RansacMethod::preemptive); }

TEST(Ransac, SameSeedSamePoseForOneAndTwoThreads) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(4);
  const model::ObjectModel& m = test::lmo_models().at(8);
  const Eigen::Isometry3d T = pose_of(rng);
  const Matches c = make_matches(m, T, 0.8, 800, 77);
  for (const RansacMethod method : {RansacMethod::standard, RansacMethod::preemptive}) {
    RansacParams p;
    p.method = method;
    p.seed = 12345;
    const RansacResult one = ransac_rigid(c.source, c.target, p);
    p.threads = 2;
    const RansacResult two = ransac_rigid(c.source, c.target, p);
    p.threads = 3;
    const RansacResult three = ransac_rigid(c.source, c.target, p);
    ASSERT_TRUE(one.found);
    EXPECT_EQ(one.T.matrix(), two.T.matrix()) << ransac_method_name(method);  // bit for bit
    EXPECT_EQ(one.T.matrix(), three.T.matrix()) << ransac_method_name(method);
    EXPECT_EQ(one.inliers, two.inliers);
    EXPECT_EQ(one.samples_drawn, two.samples_drawn);
    EXPECT_EQ(one.hypotheses_scored, three.hypotheses_scored);
    // Another seed draws other samples: their poses differ (the refits then converge to the same
    // inlier set and pose, so they are compared without refits).
    p.refit_rounds = 0;
    const RansacResult sample = ransac_rigid(c.source, c.target, p);
    p.seed = 54321;
    const RansacResult other = ransac_rigid(c.source, c.target, p);
    ASSERT_TRUE(other.found);
    EXPECT_NE(sample.T.matrix(), other.T.matrix());
    EXPECT_LT(angle_deg(other.T.linear(), T.linear()), 5.0);
  }
}

TEST(Ransac, RequiredDrawsFollowTheFormula) {
  // log(1 - 0.999) / log(1 - w^3), computed here: 51.7 -> 52 at w = 0.5, 6904.3 -> 6905 at w = 0.1.
  EXPECT_EQ(ransac_required_draws(0.5, 3, 0.999, 100000), 52);
  EXPECT_EQ(ransac_required_draws(0.1, 3, 0.999, 100000), 6905);
  EXPECT_EQ(ransac_required_draws(0.1, 3, 0.999, 1000), 1000);
  EXPECT_EQ(ransac_required_draws(1.0, 3, 0.999, 1000), 1);
  EXPECT_EQ(ransac_required_draws(0.0, 3, 0.999, 1000), 1000);
  EXPECT_EQ(ransac_required_draws(0.9, 3, 0.99, 1000),
            static_cast<long long>(std::ceil(std::log(0.01) / std::log(1.0 - 0.729))));
}

TEST(Ransac, StandardStopsAdaptively) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(5);
  const model::ObjectModel& m = test::lmo_models().at(6);
  const Eigen::Isometry3d T = pose_of(rng);
  RansacParams p;
  // Draws are made in blocks of 128: the search ends at the first block end past the formula's N
  // for the best inlier fraction found.
  const Matches clean = make_matches(m, T, 0.0, 500, 1);
  const RansacResult r0 = ransac_rigid(clean.source, clean.target, p);
  ASSERT_TRUE(r0.found);
  EXPECT_EQ(r0.samples_drawn, 128);
  const Matches half = make_matches(m, T, 0.5, 500, 2);
  const RansacResult r50 = ransac_rigid(half.source, half.target, p);
  ASSERT_TRUE(r50.found);
  EXPECT_EQ(r50.samples_drawn, 128);  // N = 52 at w = 0.5
  const Matches most = make_matches(m, T, 0.9, 500, 3);
  const RansacResult r90 = ransac_rigid(most.source, most.target, p);
  ASSERT_TRUE(r90.found);
  const long long n90 = ransac_required_draws(0.1, 3, 0.999, p.max_iterations);  // about w of the truth
  EXPECT_GT(r90.samples_drawn, 3000);
  EXPECT_LE(r90.samples_drawn, ((n90 + 127) / 128 + 8) * 128);
  // max_iterations caps the draws.
  p.max_iterations = 200;
  const RansacResult capped = ransac_rigid(most.source, most.target, p);
  EXPECT_EQ(capped.samples_drawn, 200);
}

TEST(Ransac, PreemptiveScoresAFixedNumberOfHypotheses) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(6);
  const model::ObjectModel& m = test::lmo_models().at(9);
  const Matches c = make_matches(m, pose_of(rng), 0.7, 1000, 4);
  RansacParams p;
  p.method = RansacMethod::preemptive;
  p.preemptive_hypotheses = 64;
  const RansacResult r = ransac_rigid(c.source, c.target, p);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.hypotheses_scored, 64);
  EXPECT_GE(r.samples_drawn, 64);
  // Too few draws allowed: fewer hypotheses, and none at all is "not found".
  p.preemptive_max_draws_factor = 1;
  p.min_sample_distance_m = 10.0;  // no sample is 10 m wide
  const RansacResult none = ransac_rigid(c.source, c.target, p);
  EXPECT_FALSE(none.found);
  EXPECT_EQ(none.samples_drawn, 64);
  test::expect_contains(none.reason, "screening");
}

TEST(Ransac, ReportsTooFewAndDegenerateCorrespondences) {
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {0.1, 0, 0}};
  const RansacResult r = ransac_rigid(two, two);
  EXPECT_FALSE(r.found);
  test::expect_contains(r.reason, "fewer than 3");
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.01 * i, 0.0, 0.5);
  for (const RansacMethod method : {RansacMethod::standard, RansacMethod::preemptive}) {
    RansacParams p;
    p.method = method;
    p.max_iterations = 300;
    const RansacResult collinear = ransac_rigid(line, line, p);
    EXPECT_FALSE(collinear.found) << ransac_method_name(method);
    test::expect_contains(collinear.reason, "not collinear");
    EXPECT_TRUE(collinear.T.isApprox(Eigen::Isometry3d::Identity()));
  }
}

TEST(Ransac, BadInputIsAnErrorNamingIt) {
  const std::vector<Eigen::Vector3d> three{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}};
  std::vector<Eigen::Vector3d> bad = three;
  bad[1].x() = INFINITY;
  expect_error<InvalidArgument>([&] { ransac_rigid(three, bad); }, {"correspondence 1", "not finite"});
  expect_error<InvalidArgument>([&] { ransac_rigid(three, {three[0]}); }, {"3 points", "1"});
  auto bad_param = [&](auto change, const char* field) {
    RansacParams p;
    change(p);
    expect_error<InvalidArgument>([&] { ransac_rigid(three, three, p); }, {field});
  };
  bad_param([](RansacParams& p) { p.inlier_threshold_m = 0.0; }, "RansacParams.inlier_threshold_m must be finite and > 0");
  bad_param([](RansacParams& p) { p.confidence = 1.0; }, "RansacParams.confidence must be in (0, 1)");
  bad_param([](RansacParams& p) { p.threads = 0; }, "RansacParams.threads must be in [1, 256], got 0");
  bad_param([](RansacParams& p) { p.max_iterations = 0; }, "RansacParams.max_iterations");
  bad_param([](RansacParams& p) { p.preemptive_hypotheses = 0; }, "RansacParams.preemptive_hypotheses");
  bad_param([](RansacParams& p) { p.preemptive_batch = -3; }, "RansacParams.preemptive_batch must be >= 1, got -3");
  bad_param([](RansacParams& p) { p.refit_rounds = 101; }, "RansacParams.refit_rounds");
  bad_param([](RansacParams& p) { p.min_sample_distance_m = NAN; }, "RansacParams.min_sample_distance_m");
  bad_param([](RansacParams& p) { p.method = static_cast<RansacMethod>(9); }, "RansacParams.method");
  bad_param([](RansacParams& p) { p.fit.min_spread_m = -1; }, "RigidFitParams.min_spread_m");
}

}  // namespace
