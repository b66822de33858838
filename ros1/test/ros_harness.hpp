#pragma once
// What the node's tests need around it: a real rosmaster on 127.0.0.1 at a free port (one per test
// program), pose6d_node processes (one per test, in its own namespace), and a client that publishes
// frames and collects what the node publishes, by stamp.
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/String.h>
#include <sys/types.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"

namespace pose6d::ros1::test {

// A child process with its stdout and stderr in a file; stopped (SIGINT, then SIGKILL) when destroyed.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  bool running();
  pid_t pid() const { return pid_; }
  std::string log() const;  // what it printed so far

 private:
  pid_t pid_ = -1;
  std::string log_path_;
};

// The rosmaster and this process's ROS client: started once, by the first test that asks.
// Returns false (with the reason) when rosmaster cannot be started.
bool start_ros(std::string& why);
const std::string& log_dir();

// One frame as the camera driver sends it.
struct SentFrame {
  sensor_msgs::Image depth;
  sensor_msgs::CameraInfo info;
};
// 16UC1 millimetres, or 32FC1 metres (each value mm / 1000.0f).
sensor_msgs::Image depth_message(const DepthImage& mm, bool metres_float);
sensor_msgs::CameraInfo info_message(const CameraIntrinsics& camera, int width, int height);

// Everything the node published for one frame.
struct Received {
  std::optional<geometry_msgs::PoseArray> poses;
  std::optional<nlohmann::json> detections;
  std::optional<nlohmann::json> stats;
  std::vector<geometry_msgs::PoseWithCovarianceStamped> object_poses;
  std::optional<visualization_msgs::MarkerArray> markers;
  std::optional<sensor_msgs::Image> labels;
  std::optional<geometry_msgs::PoseStamped> filtered;
};

// A pose6d_node in namespace /<ns> (topics /<ns>/depth/image_raw, /<ns>/depth/camera_info,
// /<ns>/color/image_raw; outputs /<ns>/pose6d_node/...), private parameters given as _name:=value
// arguments, and the client's publishers and subscribers connected to it.
// As a nodelet (`as_nodelet`), the node runs in Debian's standalone nodelet loader
// (`nodelet standalone pose6d/PoseNodelet`, named pose6d_node), found through the build's package.
class NodeUnderTest {
 public:
  NodeUnderTest(const std::string& ns, const std::vector<std::string>& params = {}, bool as_nodelet = false);
  // Publishes camera_info and depth with `stamp` (and frame id camera_test).
  void publish(const SentFrame& frame, const ::ros::Time& stamp);
  void publish_color(const sensor_msgs::Image& color, const ::ros::Time& stamp);
  // Publishes and waits (up to 20 s) until the PoseArray, JSON and stats of that stamp arrived.
  Received process(const SentFrame& frame, const ::ros::Time& stamp);
  // Waits (up to 20 s) for the PoseArray, JSON and stats of a stamp already published.
  Received wait_for(const ::ros::Time& stamp);
  Received received(const ::ros::Time& stamp);  // what arrived for that stamp so far
  bool color_connected();                        // waits up to 20 s for the node's colour subscription
  std::size_t frames_received();                 // PoseArrays received so far
  std::string param(const std::string& name) const { return "/" + ns_ + "/pose6d_node/" + name; }
  // Publishes `frame` with new stamps until the node's log holds `text` (true) or 20 s pass.
  bool wait_for_log(const std::string& text, const SentFrame& frame, ::ros::Time& stamp);
  std::string log() const { return process_->log(); }
  bool running() { return process_->running(); }

 private:
  std::string ns_;
  std::unique_ptr<ChildProcess> process_;
  ::ros::NodeHandle nh_;
  ::ros::Publisher depth_pub_, info_pub_, color_pub_;
  std::vector<::ros::Subscriber> subs_;
  mutable std::mutex mutex_;
  std::map<std::uint64_t, Received> by_stamp_;
  std::size_t pose_arrays_ = 0;
};

}  // namespace pose6d::ros1::test
