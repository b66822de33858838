#pragma once
// The checks behind the segment stage's Params::validate() members. Every message has one shape,
// "<path>.<field> must be <allowed range>, got <value>", e.g.
// "DbscanParams.neighbourhood.max_window_px must be in [1, 15], got 0": the struct (and, for a
// nested struct, the field path from its parent), the field, what is allowed and what was given.
// Not installed.
#include <cmath>
#include <cstdio>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::segment::detail {

// A number as the messages quote it ("%g": -0.01, 1e+06, nan, inf).
inline std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Throws InvalidArgument("<path>.<field> must be <allowed>, got <got>") unless ok.
inline void check_field(bool ok, const std::string& path, const char* field, const std::string& allowed,
                        const std::string& got) {
  if (!ok) throw InvalidArgument(path + "." + field + " must be " + allowed + ", got " + got);
}

inline void check_finite_positive(double v, const std::string& path, const char* field) {
  check_field(std::isfinite(v) && v > 0.0, path, field, "finite and > 0", num(v));
}

inline void check_finite_non_negative(double v, const std::string& path, const char* field) {
  check_field(std::isfinite(v) && v >= 0.0, path, field, "finite and >= 0", num(v));
}

inline void check_not_nan(double v, const std::string& path, const char* field) {
  check_field(!std::isnan(v), path, field, "a number (not NaN)", num(v));
}

inline void check_at_least(long long v, long long min, const std::string& path, const char* field) {
  check_field(v >= min, path, field, ">= " + std::to_string(min), std::to_string(v));
}

// The `threads` field every parallel stage has: the caller's thread counts as one.
inline void check_threads(int threads, const std::string& path) { check_at_least(threads, 1, path, "threads"); }

}  // namespace pose6d::segment::detail
