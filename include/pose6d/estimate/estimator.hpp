#pragma once
// One interface for every pose method, and the methods found by name (DESIGN.md "Estimators").
//
//   auto estimator = estimate::make_estimator("locate", {{"preset", "fast"}});
//   estimate::EstimateResult r = estimator->estimate(frame);
//
// Parameters are named values (strings, as a command line, a Python keyword argument or a ROS
// parameter gives them): each method lists its parameters with their defaults and help, parses
// them, and validates the struct they fill, so `pose6d estimate --method NAME`, the Python module
// and the ROS node share one set of names. Adding a method: docs/architecture.md "Adding an
// estimator".
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pose6d/estimate/detection.hpp"
#include "pose6d/estimate/frame.hpp"

namespace pose6d::model {
class ModelDatabase;
}

namespace pose6d::estimate {

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual const std::string& name() const = 0;
  // Not const: an estimator keeps buffers between frames. Throws InvalidArgument for a frame it
  // cannot use (Frame::validate); "nothing found" is a result (EstimateResult::reason), not an error.
  virtual EstimateResult estimate(const Frame& frame) = 0;
  // What the set-up wants the user to know without failing (e.g. a model cache file rebuilt because
  // it was stale); none by default. run_dataset passes them on (DatasetRun::warnings).
  virtual std::vector<std::string> warnings() const { return {}; }
  // Whether this estimator, as its parameters set it up, reads Frame::color; dataset runs read the
  // colour images only for a method that uses colour (MethodInfo::uses_color) and an estimator that
  // says so here (the register method with hypotheses ppf does not).
  virtual bool reads_color() const { return true; }
};

// Parameter name -> value, e.g. {"preset", "fast"}, {"eps", "0.015"}, {"size", "0.2,0.12"}.
using ParamValues = std::map<std::string, std::string>;

struct ParamSpec {
  std::string name;           // lower case with underscores; the CLI option is --name-with-dashes
  std::string help;           // one line, with the unit
  std::string default_value;  // as text; "" = unset (the preset's value)
  std::vector<std::string> choices;  // the allowed values, when they are a fixed set
};

struct MethodInfo {
  std::string name;     // "locate"
  std::string summary;  // one line for --help
  bool needs_models = false;
  // The method reads Frame::color: dataset runs read each frame's colour image only for these
  // (reading it costs as much as the depth, for nothing, when the method ignores it).
  bool uses_color = false;
  std::vector<ParamSpec> params;
  // Makes the estimator from named values (unknown names and bad values are InvalidArgument
  // naming the parameter) and the model database (may be null when !needs_models).
  std::function<std::unique_ptr<Estimator>(const ParamValues&, std::shared_ptr<const model::ModelDatabase>)> make;
};

// Every method, in a fixed order: the estimate stage's own, then those added by add_method.
const std::vector<MethodInfo>& methods();
// Adds a method from a later stage, which the estimate stage cannot depend on (the learn stage's
// "pointnet" links libtorch: learn::register_pointnet_method). Call it at start-up, before any
// methods() is read by another thread; a program that does not call it does not have the method.
// Throws InvalidArgument when a method of that name is there already or the method has no make.
void add_method(MethodInfo method);
// The method called `name`; throws InvalidArgument listing the methods when there is none.
const MethodInfo& find_method(const std::string& name);
// find_method(name).make(values, models), after checking that every given name is one of the
// method's parameters and that a method that needs models has them.
std::unique_ptr<Estimator> make_estimator(const std::string& name, const ParamValues& values = {},
                                          std::shared_ptr<const model::ModelDatabase> models = nullptr);

// Parsing helpers for methods: each throws InvalidArgument "<method>: <param> must be ..., got '<text>'".
double parse_double_param(const std::string& method, const std::string& param, const std::string& text);
long long parse_integer_param(const std::string& method, const std::string& param, const std::string& text);
bool parse_bool_param(const std::string& method, const std::string& param, const std::string& text);  // on/off, true/false, 1/0, yes/no
std::vector<double> parse_numbers_param(const std::string& method, const std::string& param, const std::string& text,
                                        std::size_t count);  // "a,b,..." exactly count numbers (0 = any >= 1)

}  // namespace pose6d::estimate
