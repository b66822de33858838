#pragma once
// The node's parameters: its own (NodeParams) and the estimator's, which are the CLI's names and
// defaults (estimate::methods(): `pose6d locate --eps 0.015` is the private parameter ~eps: 0.015).
// Both are re-read from the parameter server every frame (roscpp's cached parameters: a lookup
// without a round trip to the master, updated when someone sets them). A bad value is reported once,
// naming the parameter, and the last good value stays in force.
#include <xmlrpcpp/XmlRpcValue.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/estimate/estimator.hpp"

namespace pose6d::model {
class ModelDatabase;
}

namespace pose6d::ros1 {

struct NodeParams {
  std::string method = "locate";  // the estimator by name (estimate::methods(); `pose6d estimate --method`)
  // Frames in the moving average of the first object's pose (~filtered_pose), as
  // `pose6d locate --filter-window` ([Deep3DPose] smooths over 15); 0 or 1 = no smoothing. 0-10000.
  int filter_window = 15;
  // A tf frame: when set, T_world_cam is looked up from tf (at the frame's stamp, or the latest
  // transform when there is none at it), and T_world_obj is in this frame. Empty: the estimator's
  // own world frame (the plane locator's: z up the support plane's normal, origin under the camera).
  std::string world_frame;
  // The camera's frame id for everything published; empty = the depth image's header.frame_id.
  std::string camera_frame;
  // With ~use_color: the newest colour image is used when its stamp is within this of the depth's,
  // seconds (0-1); otherwise the frame is processed without colour.
  double color_slop_s = 0.02;

  // Throws InvalidArgument naming NodeParams, the field and its allowed range.
  void validate() const;
};

// A parameter server value as the text the estimator parses: a string as it is, an integer in
// decimal, a double with 17 significant digits (it reads back exactly), a boolean as true/false, a
// list of numbers as "a,b,...". Throws InvalidArgument naming the parameter for anything else.
std::string param_text(const std::string& name, XmlRpc::XmlRpcValue value);

// The estimator with the last good parameter values. update() is given, each frame, the method's
// name and the values the parameter server holds (names of that method's ParamSpecs that are set);
// a changed value is tried on its own (estimate::make_estimator validates it): accepted, it is in
// force from this frame on; rejected, the previous value (or the default) stays and the error is
// returned. The same wanted values are not tried again, so an error is reported once per change.
class EstimatorParameters {
 public:
  // Throws InvalidArgument when `method` with no parameters cannot be made (unknown name, or it
  // needs models and none are given).
  explicit EstimatorParameters(const std::string& method = "locate",
                               std::shared_ptr<const model::ModelDatabase> models = nullptr);

  // The errors of this update, each naming the parameter ("~eps = '-1': ..."); empty when all is well.
  std::vector<std::string> update(const std::string& method, const estimate::ParamValues& wanted);

  estimate::Estimator& estimator() { return *estimator_; }
  const std::string& method() const { return method_; }
  const estimate::ParamValues& applied() const { return applied_; }  // the values in force (set ones only)

 private:
  std::string method_;
  std::shared_ptr<const model::ModelDatabase> models_;
  estimate::ParamValues applied_;
  std::optional<std::string> last_method_;
  std::optional<estimate::ParamValues> last_wanted_;
  std::unique_ptr<estimate::Estimator> estimator_;
};

}  // namespace pose6d::ros1
