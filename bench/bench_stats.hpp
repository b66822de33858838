#pragma once
// Order statistics the benchmark and evaluation programs report: core's median and quantile
// (pose6d/core/statistics.hpp, one definition for library, CLI and benchmarks), with NaN for no
// values, so that a table row of a preset that found nothing prints "nan" instead of stopping.
#include <cmath>
#include <time.h>  // clock_gettime (POSIX)
#include <vector>

#include "pose6d/core/statistics.hpp"

namespace pose6d::bench {

// CPU time of the calling thread, milliseconds: unlike the wall clock it does not count the time
// other processes take the core from us (the development machine is shared).
inline double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

inline double median_or_nan(const std::vector<double>& v) { return v.empty() ? std::nan("") : pose6d::median(v); }

inline double quantile_or_nan(const std::vector<double>& v, double q) {
  return v.empty() ? std::nan("") : pose6d::quantile(v, q);
}

}  // namespace pose6d::bench
