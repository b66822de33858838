#include "pose6d/core/param_check.hpp"

#include <cmath>
#include <cstdio>

#include "pose6d/core/error.hpp"

namespace pose6d {

std::string param_value_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

std::string param_value_text(long long value) { return std::to_string(value); }

void throw_bad_param(const std::string& field, const std::string& allowed, const std::string& value) {
  throw InvalidArgument(field + " must be " + allowed + ", got " + value);
}

void require_positive_list(const std::vector<double>& values, const std::string& field) {
  if (values.empty()) throw_bad_param(field, "a non-empty list", "no values");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(std::isfinite(values[i]) && values[i] > 0.0)) {
      throw_bad_param(field + "[" + std::to_string(i) + "]", "finite and > 0", param_value_text(values[i]));
    }
  }
}

}  // namespace pose6d
