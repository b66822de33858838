// core's median and quantile against values worked out by hand (and NumPy's numpy.quantile, whose
// default is the same definition) and against a full sort.
#include "pose6d/core/statistics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_error;

TEST(Statistics, MedianOfOddEvenAndOneValue) {
  EXPECT_EQ(median({3, 1, 4, 1, 5}), 3.0);           // sorted 1 1 3 4 5
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);              // sorted 1 2 3 4: mean of 2 and 3
  EXPECT_EQ(median({-2, 10}), 4.0);
  EXPECT_EQ(median({7}), 7.0);
  EXPECT_EQ(median({5, 5, 5, 1, 9, 5}), 5.0);        // ties
}

TEST(Statistics, QuantileEndpointsAreMinimumAndMaximum) {
  const std::vector<double> v = {0.3, -4.0, 12.5, 7.0, 7.0, 2.0};
  EXPECT_EQ(quantile(v, 0.0), -4.0);
  EXPECT_EQ(quantile(v, 1.0), 12.5);
  EXPECT_EQ(quantile({42.0}, 0.0), 42.0);
  EXPECT_EQ(quantile({42.0}, 1.0), 42.0);
  EXPECT_EQ(quantile({42.0}, 0.37), 42.0);
}

TEST(Statistics, QuantileInterpolatesBetweenOrderStatistics) {
  // numpy.quantile([1, 2, 3, 4], 0.9) = 3.7: h = 3 * 0.9 = 2.7, 3 + 0.7 * (4 - 3).
  EXPECT_NEAR(quantile({4, 2, 1, 3}, 0.9), 3.7, 1e-12);
  EXPECT_NEAR(quantile({4, 2, 1, 3}, 0.25), 1.75, 1e-12);  // h = 0.75
  EXPECT_EQ(quantile({5, 1, 4, 2, 3}, 0.25), 2.0);          // h = 1 exactly: no interpolation
  EXPECT_EQ(quantile({4, 2, 1, 3}, 0.5), median({4, 2, 1, 3}));
}

TEST(Statistics, AgreesWithAFullSort) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 3.0);
  for (std::size_t n : {2u, 3u, 10u, 1001u, 4096u}) {
    std::vector<double> v(n);
    for (double& x : v) x = noise(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const double mid = n % 2 == 1 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    EXPECT_DOUBLE_EQ(median(v), mid) << n;
    for (double q : {0.02, 0.1, 0.5, 0.9, 0.98}) {
      const double h = static_cast<double>(n - 1) * q;
      const auto lo = static_cast<std::size_t>(h);
      const double expected = lo + 1 < n ? sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]) : sorted[lo];
      EXPECT_NEAR(quantile(v, q), expected, 1e-12) << n << " " << q;
    }
  }
}

TEST(Statistics, BadInputIsAClearError) {
  expect_error<InvalidArgument>([] { median({}); }, {"median", "no values"});
  expect_error<InvalidArgument>([] { quantile({}, 0.5); }, {"quantile", "no values"});
  expect_error<InvalidArgument>([] { median({1.0, std::nan(""), 2.0}); }, {"median", "NaN"});
  expect_error<InvalidArgument>([] { quantile({1.0, 2.0}, 1.5); }, {"q must be in [0, 1]", "1.5"});
  expect_error<InvalidArgument>([] { quantile({1.0, 2.0}, -0.1); }, {"q must be in [0, 1]"});
  expect_error<InvalidArgument>([] { quantile({1.0, 2.0}, std::nan("")); }, {"q must be in [0, 1]"});
}
