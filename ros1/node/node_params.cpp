#include "node_params.hpp"

#include <cmath>
#include <cstdio>
#include <set>

#include "pose6d/core/error.hpp"

namespace pose6d::ros1 {

void NodeParams::validate() const {
  if (method.empty()) throw InvalidArgument("NodeParams: method must name an estimator (e.g. locate), got ''");
  if (filter_window < 0 || filter_window > 10000) {
    throw InvalidArgument("NodeParams: filter_window must be in [0, 10000] frames, got " + std::to_string(filter_window));
  }
  if (!(std::isfinite(color_slop_s) && color_slop_s >= 0 && color_slop_s <= 1)) {
    throw InvalidArgument("NodeParams: color_slop_s must be in [0, 1] seconds, got " + std::to_string(color_slop_s));
  }
}

namespace {

std::string number_text(XmlRpc::XmlRpcValue& v) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return std::to_string(static_cast<int>(v));
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", static_cast<double>(v));
  return text;
}

}  // namespace

std::string param_text(const std::string& name, XmlRpc::XmlRpcValue value) {
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(value);
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(value) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
    case XmlRpc::XmlRpcValue::TypeDouble:
      return number_text(value);
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string text;
      for (int i = 0; i < value.size(); ++i) {
        const auto type = value[i].getType();
        if (type != XmlRpc::XmlRpcValue::TypeInt && type != XmlRpc::XmlRpcValue::TypeDouble) {
          throw InvalidArgument("~" + name + ": a list must hold numbers only (item " + std::to_string(i) + " is not)");
        }
        text += (i ? "," : "") + number_text(value[i]);
      }
      if (text.empty()) throw InvalidArgument("~" + name + ": an empty list");
      return text;
    }
    default:
      throw InvalidArgument("~" + name + ": must be a string, number, boolean or list of numbers");
  }
}

EstimatorParameters::EstimatorParameters(const std::string& method, std::shared_ptr<const model::ModelDatabase> models)
    : method_(method), models_(std::move(models)), estimator_(estimate::make_estimator(method, {}, models_)) {}

std::vector<std::string> EstimatorParameters::update(const std::string& method, const estimate::ParamValues& wanted) {
  std::vector<std::string> errors;
  if (last_method_ && *last_method_ == method && last_wanted_ && *last_wanted_ == wanted) return errors;
  const bool method_news = !last_method_ || *last_method_ != method;
  last_method_ = method;
  last_wanted_ = wanted;
  if (method != method_) {
    if (method_news) {
      try {
        auto made = estimate::make_estimator(method, {}, models_);
        method_ = method;
        applied_.clear();
        estimator_ = std::move(made);
      } catch (const Error& e) {
        errors.push_back("~method = '" + method + "': " + e.what() + "; keeping '" + method_ + "'");
      }
    }
  }
  // A rejected method leaves the one in force, whose values still follow the server.
  // Every name set now or in force, each change tried on its own.
  std::set<std::string> names;
  for (const auto& [name, value] : wanted) names.insert(name);
  for (const auto& [name, value] : applied_) names.insert(name);
  bool changed = false;
  for (const std::string& name : names) {
    const auto w = wanted.find(name);
    const auto a = applied_.find(name);
    if (w != wanted.end() && a != applied_.end() && w->second == a->second) continue;
    estimate::ParamValues candidate = applied_;
    if (w == wanted.end()) {
      candidate.erase(name);  // unset on the server: back to the default
    } else {
      candidate[name] = w->second;
    }
    try {
      estimator_ = estimate::make_estimator(method_, candidate, models_);
      applied_ = std::move(candidate);
      changed = true;
    } catch (const Error& e) {
      const std::string kept = a == applied_.end() ? "the default" : "'" + a->second + "'";
      errors.push_back("~" + name + " = '" + (w == wanted.end() ? std::string("(unset)") : w->second) + "': " + e.what() +
                       "; keeping " + kept);
    }
  }
  if (changed) estimator_ = estimate::make_estimator(method_, applied_, models_);
  return errors;
}

}  // namespace pose6d::ros1
