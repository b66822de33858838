#include "pose6d/core/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d {

namespace {

void check_values(const std::vector<double>& values, const char* what) {
  if (values.empty()) throw InvalidArgument(std::string(what) + " of no values");
  for (double v : values) {
    if (std::isnan(v)) throw InvalidArgument(std::string(what) + ": a value is NaN (" + std::to_string(values.size()) + " values)");
  }
}

}  // namespace

double median(std::vector<double> values) {
  check_values(values, "median");
  return quantile(std::move(values), 0.5);
}

double quantile(std::vector<double> values, double q) {
  check_values(values, "quantile");
  if (!(q >= 0.0 && q <= 1.0)) throw InvalidArgument("quantile: q must be in [0, 1], got " + std::to_string(q));
  const double h = static_cast<double>(values.size() - 1) * q;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const auto at = values.begin() + static_cast<std::ptrdiff_t>(lo);
  std::nth_element(values.begin(), at, values.end());
  const double below = *at;
  if (lo + 1 >= values.size() || h == static_cast<double>(lo)) return below;
  // After nth_element everything beyond `at` is >= it: the next order statistic is their minimum.
  const double above = *std::min_element(at + 1, values.end());
  return below + (h - static_cast<double>(lo)) * (above - below);
}

}  // namespace pose6d
