#pragma once
// Order statistics the benchmark and evaluation programs report: core's median and quantile
// (pose6d/core/statistics.hpp, one definition for library, CLI and benchmarks), with NaN for no
// values, so that a table row of a preset that found nothing prints "nan" instead of stopping.
#include <cmath>
#include <vector>

#include "pose6d/core/statistics.hpp"

namespace pose6d::bench {

inline double median_or_nan(const std::vector<double>& v) { return v.empty() ? std::nan("") : pose6d::median(v); }

inline double quantile_or_nan(const std::vector<double>& v, double q) {
  return v.empty() ? std::nan("") : pose6d::quantile(v, q);
}

}  // namespace pose6d::bench
