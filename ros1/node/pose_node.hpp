#pragma once
// pose6d_node: depth + camera_info (+ optional registered colour) in, object poses out
// (docs/ros.md lists the topics and parameters). A thin adapter: it converts the messages
// (frame_from_messages.hpp), calls the estimator by name with the parameter server's values
// (node_params.hpp), and publishes (messages_from_result.hpp).
//
// Real streams: the subscriptions' callbacks only put the newest synchronised pair into a one-frame
// mailbox; a worker thread takes it from there. A frame that arrives while the previous one waits
// replaces it (counted in ~stats as dropped), so no queue grows and the frame processed is always
// the newest: a frame waits at most for the one being processed.
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "node_params.hpp"
#include "pose6d/core/camera.hpp"
#include "pose6d/refine/pose_filter.hpp"

namespace pose6d::ros1 {

class PoseNode {
 public:
  // nh: the topics' namespace (depth/image_raw, depth/camera_info, color/image_raw); pnh: the private
  // one (~parameters and ~outputs). Throws InvalidArgument when the start-up parameters (~method,
  // ~models) cannot make an estimator.
  PoseNode(::ros::NodeHandle nh, ::ros::NodeHandle pnh);
  ~PoseNode();
  PoseNode(const PoseNode&) = delete;
  PoseNode& operator=(const PoseNode&) = delete;

 private:
  using Clock = std::chrono::steady_clock;
  struct Pending {
    sensor_msgs::ImageConstPtr depth;
    sensor_msgs::CameraInfoConstPtr info;
    Clock::time_point arrival;
  };

  void on_frame(const sensor_msgs::ImageConstPtr& depth, const sensor_msgs::CameraInfoConstPtr& info);
  void on_color(const sensor_msgs::ImageConstPtr& color);
  void work();
  void process(const Pending& frame);
  void read_params();
  std::optional<Eigen::Isometry3d> world_from_camera(const std::string& camera_frame, const ::ros::Time& stamp);

  ::ros::NodeHandle nh_, pnh_;
  using SyncPolicy = message_filters::sync_policies::ExactTime<sensor_msgs::Image, sensor_msgs::CameraInfo>;
  message_filters::Subscriber<sensor_msgs::Image> depth_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::Synchronizer<SyncPolicy>> sync_;
  ::ros::Subscriber color_sub_;
  ::ros::Publisher poses_pub_, object_pub_, json_pub_, markers_pub_, labels_pub_, filtered_pub_, stats_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;  // made when ~world_frame is first set
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;

  // Worker-thread state.
  NodeParams params_;
  std::array<std::string, 5> param_errors_;  // the last error of each of NodeParams' fields, reported once
  std::unique_ptr<EstimatorParameters> estimator_;
  std::unique_ptr<refine::MovingAveragePoseFilter> filter_;
  int filter_window_ = -1;
  std::string filter_method_;
  std::optional<CameraIntrinsics> last_camera_;
  bool warned_distortion_ = false;
  std::uint64_t processed_ = 0, without_color_ = 0;

  // Shared between the callbacks and the worker.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<Pending> mailbox_;
  sensor_msgs::ImageConstPtr newest_color_;
  std::uint64_t received_ = 0, dropped_ = 0;
  bool stop_ = false;
  std::thread worker_;
};

}  // namespace pose6d::ros1
