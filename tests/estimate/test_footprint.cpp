#include "pose6d/estimate/footprint.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <limits>
#include <random>

#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;

namespace {

// Points filling a length x width rectangle at a yaw and centre, with Gaussian noise (metres).
std::vector<Eigen::Vector2f> rectangle(float length, float width, float yaw, Eigen::Vector2f centre, int n,
                                       float noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::normal_distribution<float> g(0.0f, noise);
  const float c = std::cos(yaw), s = std::sin(yaw);
  std::vector<Eigen::Vector2f> pts;
  for (int i = 0; i < n; ++i) {
    const float a = u(rng) * length + g(rng), b = u(rng) * width + g(rng);
    pts.emplace_back(centre.x() + c * a - s * b, centre.y() + s * a + c * b);
  }
  return pts;
}

float yaw_error_deg(float a, float b, float period) {
  float d = std::fmod(std::abs(a - b), period);
  return std::min(d, period - d) * 180.0f / static_cast<float>(M_PI);
}

}  // namespace

TEST(FindSegment, MatchesBruteForce) {
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<float> v(200);
    for (auto& x : v) x = g(rng);
    const float L = 0.5f + 0.05f * static_cast<float>(trial);
    std::size_t brute = 0;
    for (float a : v) {
      std::size_t n = 0;
      for (float b : v) n += (b >= a && b <= a + L);
      brute = std::max(brute, n);
    }
    std::vector<float> copy = v;
    const Segment s = find_segment(copy, L);
    EXPECT_EQ(s.count, brute);
    EXPECT_LE(s.end - s.begin, L);
  }
  std::vector<float> empty;
  EXPECT_EQ(find_segment(empty, 1.0f).count, 0u);
}

TEST(FindSegment, SymmetricSpreadGivesTheCentralWindow) {
  std::vector<float> v;
  for (int i = -50; i <= 50; ++i) v.push_back(static_cast<float>(i) * 0.01f);  // [-0.5, 0.5]
  const Segment s = find_segment(v, 0.2f);
  EXPECT_NEAR((s.begin + s.end) / 2, 0.0f, 0.006f);
}

TEST(FootprintWithSize, RecoversYawAndCentreOfANoisyBox) {
  // A 200 x 120 mm footprint at 60 yaws over a half turn (modulo the half turn of a rectangle).
  // A count-based sweep resolves the yaw to about noise / width radians (0.95 degree for 2 mm noise
  // on the 120 mm side, 0.24 degree for 0.5 mm): measured on these 60 yaws, the median error is
  // 0.44 and 0.33 of that and the worst 2.3 and 0.85 times it, which these bounds pin (a
  // regression in the sweep shows as either growing). Each segment end is found within about the
  // noise, so the centre within twice the noise.
  for (float noise : {0.0005f, 0.002f}) {
    const float bound_deg = noise / 0.12f * 180.0f / static_cast<float>(M_PI);
    std::vector<float> errors;
    for (int k = 0; k < 60; ++k) {
      const float yaw = 0.05f + 0.052f * static_cast<float>(k);
      const Eigen::Vector2f centre(0.3f, -0.1f);
      const auto pts = rectangle(0.20f, 0.12f, yaw, centre, 3000, noise, 10 + k);
      const Footprint f = fit_footprint_with_size(pts, 0.20f, 0.12f);
      errors.push_back(yaw_error_deg(f.yaw, yaw, static_cast<float>(M_PI)));
      EXPECT_LT((f.centre - centre).norm(), 2 * noise) << "yaw " << yaw << " noise " << noise;
      EXPECT_GE(f.yaw, 0.0f);
      EXPECT_LT(f.yaw, static_cast<float>(M_PI));
      EXPECT_GT(f.support, 2700u);
    }
    std::sort(errors.begin(), errors.end());
    EXPECT_LT(errors[30], 0.5f * bound_deg) << "median yaw error, noise " << noise;
    EXPECT_LT(errors.back(), 2.5f * bound_deg) << "worst yaw error, noise " << noise;
  }
}

TEST(FootprintWithSize, BadSizesAreErrors) {
  EXPECT_THROW(fit_footprint_with_size({}, 0.0f, 0.1f), InvalidArgument);
  EXPECT_THROW(fit_footprint_with_size({}, 0.1f, -1.0f), InvalidArgument);
  YawSweepParams p;
  p.fine_step_rad = 0;
  EXPECT_THROW(fit_footprint_with_size({}, 0.1f, 0.1f, p), InvalidArgument);
  EXPECT_EQ(fit_footprint_with_size({}, 0.1f, 0.1f).support, 0u);
}

// The yaw alone is the full sweep's yaw to the bit: over the whole half turn and in a window around
// a prior (as the locator refines the minimum-area rectangle), at several yaws and both noises,
// each within the sweep's worst error of RecoversYawAndCentreOfANoisyBox (2.5 noise / width).
TEST(FootprintWithSize, YawAloneIsTheSweepsYaw) {
  for (float noise : {0.0005f, 0.002f}) {
    const float worst_deg = 2.5f * noise / 0.12f * 180.0f / static_cast<float>(M_PI);
    for (int k = 0; k < 12; ++k) {
      const float yaw = 0.07f + 0.26f * static_cast<float>(k);
      const auto pts = rectangle(0.20f, 0.12f, yaw, Eigen::Vector2f(0.1f, 0.2f), 5000, noise, 100 + k);
      YawSweepParams window;
      window.search_centre_rad = yaw + 0.03f;
      window.search_half_range_rad = 0.0873f;
      for (const YawSweepParams& p : {YawSweepParams{}, window}) {
        const float full = fit_footprint_with_size(pts, 0.20f, 0.12f, p).yaw;
        EXPECT_EQ(fit_yaw_with_size(pts, 0.20f, 0.12f, p), full) << "yaw " << yaw << " noise " << noise;
        EXPECT_LT(yaw_error_deg(full, yaw, static_cast<float>(M_PI)), worst_deg);
      }
    }
  }
  EXPECT_EQ(fit_yaw_with_size({}, 0.1f, 0.1f), 0.0f);
  test::expect_error<InvalidArgument>([] { fit_yaw_with_size({}, 0.0f, 0.1f); },
                                      {"fit_yaw_with_size", "length and width must be > 0"});
  YawSweepParams bad;
  bad.fine_step_rad = 0;
  EXPECT_THROW(fit_yaw_with_size({}, 0.1f, 0.1f, bad), InvalidArgument);
}

TEST(FootprintMinArea, ExactOnARectangleAndMeasuresItsExtents) {
  for (float yaw : {0.0f, 0.3f, 1.2f, 2.9f}) {
    const auto pts = rectangle(0.30f, 0.10f, yaw, {1.0f, 2.0f}, 4000, 0.0f, 5);
    const Footprint f = fit_footprint_min_area(pts);
    EXPECT_LT(yaw_error_deg(f.yaw, yaw, static_cast<float>(M_PI)), 0.5f) << yaw;
    EXPECT_NEAR(f.length, 0.30f, 0.005f);
    EXPECT_NEAR(f.width, 0.10f, 0.005f);
    EXPECT_LT((f.centre - Eigen::Vector2f(1.0f, 2.0f)).norm(), 0.003f);
  }
}

TEST(FootprintMinArea, DegenerateInputs) {
  EXPECT_EQ(fit_footprint_min_area({}).length, 0.0f);
  const Footprint one = fit_footprint_min_area({{1.0f, 1.0f}});
  EXPECT_EQ(one.length, 0.0f);
  const Footprint line = fit_footprint_min_area({{0, 0}, {1, 1}, {2, 2}});
  EXPECT_NEAR(line.length, std::sqrt(8.0f), 1e-5);
  EXPECT_EQ(line.width, 0.0f);
  EXPECT_NEAR(line.yaw, static_cast<float>(M_PI) / 4, 1e-5);
}

TEST(FootprintWithSize, SweepParametersAreNamed) {
  YawSweepParams p;
  EXPECT_NO_THROW(p.validate());
  p.fine_step_rad = 0;
  try {
    fit_footprint_with_size({{0, 0}, {1, 0}, {0, 1}}, 0.2f, 0.1f, p);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("YawSweepParams.fine_step_rad must be > 0, got 0"), std::string::npos) << e.what();
  }
  p = YawSweepParams{};
  p.max_sweep_points = 0;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p = YawSweepParams{};
  p.search_centre_rad = std::nanf("");
  EXPECT_THROW(p.validate(), InvalidArgument);
}

// The rotating calipers against the definition, computed here without a hull: the minimum-area
// rectangle has a side along a hull edge, so it is the smallest of the rectangles aligned with the
// direction of some pair of the points ([FreemanShapira]); each is measured over every point.
TEST(FootprintMinArea, CalipersMatchEveryPairOfPointsDirections) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> yaw(0.0f, 3.14159f);
  for (int trial = 0; trial < 12; ++trial) {
    // Noisy boxes, slivers and near-discs (a many-sided hull).
    const float length = 0.05f + 0.05f * static_cast<float>(trial % 4), width = trial % 3 == 0 ? 0.01f : 0.04f;
    std::vector<Eigen::Vector2f> pts = rectangle(length, width, yaw(rng), {0.3f, -0.2f}, 150, 0.002f, 40u + trial);
    if (trial % 4 == 3) {
      for (int k = 0; k < 150; ++k) {
        const float a = 0.0419f * static_cast<float>(k);
        pts.emplace_back(0.1f * std::cos(a), 0.1f * std::sin(a) + 0.01f * std::sin(7.0f * a));
      }
    }
    float best = std::numeric_limits<float>::infinity(), best_length = 0, best_width = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      for (std::size_t j = i + 1; j < pts.size(); ++j) {
        const Eigen::Vector2f d = pts[j] - pts[i];
        if (d.norm() < 1e-6f) continue;
        const Eigen::Vector2f a = d.normalized(), b(-a.y(), a.x());
        float lo_a = 1e9f, hi_a = -1e9f, lo_b = 1e9f, hi_b = -1e9f;
        for (const auto& p : pts) {
          lo_a = std::min(lo_a, p.dot(a)), hi_a = std::max(hi_a, p.dot(a));
          lo_b = std::min(lo_b, p.dot(b)), hi_b = std::max(hi_b, p.dot(b));
        }
        if ((hi_a - lo_a) * (hi_b - lo_b) < best) {
          best = (hi_a - lo_a) * (hi_b - lo_b);
          best_length = std::max(hi_a - lo_a, hi_b - lo_b);
          best_width = std::min(hi_a - lo_a, hi_b - lo_b);
        }
      }
    }
    const Footprint f = fit_footprint_min_area(pts);
    EXPECT_NEAR(f.length * f.width, best, 1e-4f * best) << "trial " << trial;
    EXPECT_NEAR(f.length, best_length, 1e-5f) << "trial " << trial;
    EXPECT_NEAR(f.width, best_width, 1e-5f) << "trial " << trial;
    // Every point inside the rectangle (up to float rounding).
    const float c = std::cos(f.yaw), s = std::sin(f.yaw);
    for (const auto& p : pts) {
      const Eigen::Vector2f q = p - f.centre;
      EXPECT_LE(std::abs(c * q.x() + s * q.y()), f.length / 2 + 1e-5f);
      EXPECT_LE(std::abs(-s * q.x() + c * q.y()), f.width / 2 + 1e-5f);
    }
  }
}
