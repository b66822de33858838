#pragma once
// What every parameter struct's validate() throws: InvalidArgument with a message that names the
// struct and field, the allowed range and the value found, e.g.
// "SensorParams.kind must be none, d435 or kinect, got 7" or "D435Params.baseline_m must be finite and
// > 0, got -0.05". One format, so that a user reads any stage's error the same way.
#include <string>
#include <type_traits>
#include <vector>

namespace pose6d {

// The value as the message shows it: integers exactly, floating point with 6 significant digits
// ("nan" and "inf" as such).
std::string param_value_text(double value);
std::string param_value_text(long long value);

// Throws InvalidArgument("<field> must be <allowed>, got <value>").
[[noreturn]] void throw_bad_param(const std::string& field, const std::string& allowed, const std::string& value);

// Throws unless `ok`. field: "Struct.field"; allowed: the range in words ("finite and > 0",
// "in [0, 1]", ">= 1").
template <class T>
void require_param(bool ok, const char* field, const char* allowed, T value) {
  static_assert(std::is_arithmetic_v<T>, "require_param: a number (bool, integer or floating point)");
  if (ok) return;
  if constexpr (std::is_floating_point_v<T>) {
    throw_bad_param(field, allowed, param_value_text(static_cast<double>(value)));
  } else {
    throw_bad_param(field, allowed, param_value_text(static_cast<long long>(value)));
  }
}

// A list of thresholds or tolerances: throws unless it is non-empty ("<field> must be a non-empty
// list, got no values") and every value is finite and > 0 ("<field>[3] must be finite and > 0, got
// -1").
void require_positive_list(const std::vector<double>& values, const std::string& field);

}  // namespace pose6d
