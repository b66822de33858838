#pragma once
// Order statistics the benchmark and evaluation programs report (one definition for all of them).
#include <algorithm>
#include <cmath>
#include <vector>

namespace pose6d::bench {

// The median (the mean of the two middle values for an even count); NaN for no values.
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The value at rank floor(q n) of the sorted values (q in [0, 1]); NaN for no values.
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace pose6d::bench
