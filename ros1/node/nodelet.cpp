// pose6d/PoseNodelet: pose6d_node as a nodelet (docs/ros.md), for a nodelet manager that already
// holds the camera driver's nodelets: the depth and camera_info messages then reach it as shared
// pointers, without serialisation or a copy. The same PoseNode as the process, on the manager's
// node handles: the same topics, parameters and outputs.
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

#include "pose_node.hpp"

namespace pose6d::ros1 {

class PoseNodelet : public nodelet::Nodelet {
 private:
  // A bad start-up parameter throws InvalidArgument out of PoseNode's constructor: the manager logs
  // it and reports the load as failed, as the process exits with it.
  void onInit() override { node_ = std::make_unique<PoseNode>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<PoseNode> node_;
};

}  // namespace pose6d::ros1

PLUGINLIB_EXPORT_CLASS(pose6d::ros1::PoseNodelet, nodelet::Nodelet)
