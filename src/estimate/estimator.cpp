#include "pose6d/estimate/estimator.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/estimate/register_method.hpp"

namespace pose6d::estimate {

double Timings::stage_ms(const std::string& stage) const {
  for (const auto& [name, ms] : stages)
    if (name == stage) return ms;
  return 0.0;
}

namespace {
std::vector<MethodInfo>& registry() {
  // Adding a method of this stage: one line here (docs/architecture.md, "Adding an estimator").
  static std::vector<MethodInfo> all = {locate_method(), register_method()};
  return all;
}
}  // namespace

const std::vector<MethodInfo>& methods() { return registry(); }

void add_method(MethodInfo method) {
  if (!method.make) throw InvalidArgument("add_method: method '" + method.name + "' has no make function");
  for (const MethodInfo& m : registry()) {
    if (m.name == method.name) throw InvalidArgument("add_method: a method '" + method.name + "' is registered already");
  }
  registry().push_back(std::move(method));
}

const MethodInfo& find_method(const std::string& name) {
  for (const MethodInfo& m : methods())
    if (m.name == name) return m;
  std::string known;
  for (const MethodInfo& m : methods()) known += (known.empty() ? "" : ", ") + m.name + " (" + m.summary + ")";
  throw InvalidArgument("unknown method '" + name + "'; the methods are: " + known);
}

std::unique_ptr<Estimator> make_estimator(const std::string& name, const ParamValues& values,
                                          std::shared_ptr<const model::ModelDatabase> models) {
  const MethodInfo& method = find_method(name);
  for (const auto& [param, value] : values) {
    const bool known = std::any_of(method.params.begin(), method.params.end(), [&](const ParamSpec& p) { return p.name == param; });
    if (!known) {
      std::string names;
      for (const ParamSpec& p : method.params) names += (names.empty() ? "" : ", ") + p.name;
      throw InvalidArgument(name + ": unknown parameter '" + param + "'; its parameters are: " + names);
    }
  }
  if (method.needs_models && !models) throw InvalidArgument(name + ": needs a model database (give the object models)");
  return method.make(values, std::move(models));
}

namespace {
[[noreturn]] void bad(const std::string& method, const std::string& param, const std::string& what, const std::string& text) {
  throw InvalidArgument(method + ": " + param + " must be " + what + ", got '" + text + "'");
}
}  // namespace

double parse_double_param(const std::string& method, const std::string& param, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) bad(method, param, "a finite number", text);
    return v;
  } catch (const std::logic_error&) {
    bad(method, param, "a number", text);
  }
}

long long parse_integer_param(const std::string& method, const std::string& param, const std::string& text) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used != text.size()) bad(method, param, "an integer", text);
    return v;
  } catch (const std::logic_error&) {
    bad(method, param, "an integer", text);
  }
}

bool parse_bool_param(const std::string& method, const std::string& param, const std::string& text) {
  std::string t = text;
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (t == "on" || t == "true" || t == "1" || t == "yes") return true;
  if (t == "off" || t == "false" || t == "0" || t == "no") return false;
  bad(method, param, "on or off (true/false, 1/0, yes/no)", text);
}

std::vector<double> parse_numbers_param(const std::string& method, const std::string& param, const std::string& text,
                                        std::size_t count) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) values.push_back(parse_double_param(method, param, item));
  if (values.empty() || (count > 0 && values.size() != count)) {
    bad(method, param, (count > 0 ? std::to_string(count) : std::string("one or more")) + " comma-separated numbers", text);
  }
  return values;
}

}  // namespace pose6d::estimate
