#include "pose_node.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <std_msgs/String.h>

#include <time.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <utility>

#include "frame_from_messages.hpp"
#include "messages_from_result.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/model/model_database.hpp"

namespace pose6d::ros1 {

namespace {

double ms_between(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

// This thread's CPU time, ms: on a loaded machine the wall clock also counts the time the thread
// waited for a core, which the CPU time leaves out.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

std::shared_ptr<const model::ModelDatabase> load_models(const ::ros::NodeHandle& pnh) {
  std::string path;
  if (!pnh.getParam("models", path) || path.empty()) return nullptr;
  return std::make_shared<const model::ModelDatabase>(model::load_bop_models(path));
}

// One of the node's own parameters, read into `field` when it is set with the right type; a wrong
// type or a value NodeParams::validate rejects is reported and the field keeps its value.
template <class T>
void read_field(const ::ros::NodeHandle& pnh, const char* name, NodeParams& params, T NodeParams::*field,
                std::string& last_error) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParamCached(name, v)) return;
  NodeParams candidate = params;
  std::string error;
  try {
    if constexpr (std::is_same_v<T, std::string>) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeString) throw InvalidArgument(std::string("~") + name + " must be a string");
      candidate.*field = static_cast<std::string>(v);
    } else if constexpr (std::is_same_v<T, int>) {
      if (v.getType() != XmlRpc::XmlRpcValue::TypeInt) throw InvalidArgument(std::string("~") + name + " must be an integer");
      candidate.*field = static_cast<int>(v);
    } else {
      if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) {
        candidate.*field = static_cast<int>(v);
      } else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) {
        candidate.*field = static_cast<double>(v);
      } else {
        throw InvalidArgument(std::string("~") + name + " must be a number");
      }
    }
    candidate.validate();
    params = candidate;
  } catch (const Error& e) {
    error = std::string("~") + name + ": " + e.what();
  }
  // Reported once per bad value, not every frame.
  if (!error.empty() && error != last_error) ROS_ERROR("pose6d_node: %s; keeping the last good value", error.c_str());
  last_error = error;
}

}  // namespace

PoseNode::PoseNode(::ros::NodeHandle nh, ::ros::NodeHandle pnh)
    : nh_(std::move(nh)), pnh_(std::move(pnh)) {
  read_params();
  const auto models = load_models(pnh_);
  try {
    estimator_ = std::make_unique<EstimatorParameters>(params_.method, models);
  } catch (const Error& e) {  // a bad ~method at start: the default, as a bad value later keeps the last good one
    ROS_ERROR("pose6d_node: ~method = '%s': %s; using 'locate'", params_.method.c_str(), e.what());
    estimator_ = std::make_unique<EstimatorParameters>("locate", models);
  }
  read_params();  // the method's own parameters

  poses_pub_ = pnh_.advertise<geometry_msgs::PoseArray>("poses", 2);
  object_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("object_poses", 20);
  json_pub_ = pnh_.advertise<std_msgs::String>("detections", 2);
  markers_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 2);
  labels_pub_ = pnh_.advertise<sensor_msgs::Image>("labels", 2);
  filtered_pub_ = pnh_.advertise<geometry_msgs::PoseStamped>("filtered_pose", 2);
  stats_pub_ = pnh_.advertise<std_msgs::String>("stats", 10);

  // Queue 1 everywhere: the newest frame is the one that matters. ExactTime: the driver stamps a
  // depth image and its camera_info alike, and an exact match is emitted at once (ApproximateTime
  // waits for the next message to know a match is the best, a frame of latency).
  const auto hints = ::ros::TransportHints().tcpNoDelay();
  depth_sub_.subscribe(nh_, "depth/image_raw", 1, hints);
  info_sub_.subscribe(nh_, "depth/camera_info", 1, hints);
  sync_ = std::make_unique<message_filters::Synchronizer<SyncPolicy>>(SyncPolicy(2), depth_sub_, info_sub_);
  sync_->registerCallback(&PoseNode::on_frame, this);
  bool use_color = false;
  pnh_.param("use_color", use_color, false);
  if (use_color) color_sub_ = nh_.subscribe("color/image_raw", 1, &PoseNode::on_color, this, hints);
  worker_ = std::thread([this] { work(); });
  ROS_INFO("pose6d_node: method %s, listening on %s and %s%s", params_.method.c_str(), depth_sub_.getTopic().c_str(),
           info_sub_.getTopic().c_str(), use_color ? (" with " + color_sub_.getTopic()).c_str() : "");
}

PoseNode::~PoseNode() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void PoseNode::on_frame(const sensor_msgs::ImageConstPtr& depth, const sensor_msgs::CameraInfoConstPtr& info) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++received_;
    if (mailbox_) ++dropped_;  // the waiting frame is stale now
    mailbox_ = Pending{depth, info, Clock::now()};
  }
  wake_.notify_one();
}

void PoseNode::on_color(const sensor_msgs::ImageConstPtr& color) {
  std::lock_guard<std::mutex> lock(mutex_);
  newest_color_ = color;
}

void PoseNode::work() {
  for (;;) {
    Pending frame;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || mailbox_.has_value(); });
      if (stop_) return;
      frame = std::move(*mailbox_);
      mailbox_.reset();
    }
    try {
      process(frame);
    } catch (const std::exception& e) {  // never let one frame end the node
      ROS_ERROR("pose6d_node: frame at %.6f: %s", frame.depth->header.stamp.toSec(), e.what());
    }
  }
}

void PoseNode::read_params() {
  read_field(pnh_, "method", params_, &NodeParams::method, param_errors_[0]);
  read_field(pnh_, "filter_window", params_, &NodeParams::filter_window, param_errors_[1]);
  read_field(pnh_, "world_frame", params_, &NodeParams::world_frame, param_errors_[2]);
  read_field(pnh_, "camera_frame", params_, &NodeParams::camera_frame, param_errors_[3]);
  read_field(pnh_, "color_slop_s", params_, &NodeParams::color_slop_s, param_errors_[4]);
  if (!estimator_) return;
  // The method's parameters by their CLI names: pose6d locate --plane-threshold is ~plane_threshold.
  estimate::ParamValues wanted;
  // An unknown ~method is reported by update(); meanwhile the method in force reads its values.
  const estimate::MethodInfo* info = nullptr;
  for (const estimate::MethodInfo& m : estimate::methods())
    if (m.name == params_.method) info = &m;
  if (!info) info = &estimate::find_method(estimator_->method());
  for (const estimate::ParamSpec& spec : info->params) {
    XmlRpc::XmlRpcValue v;
    if (!pnh_.getParamCached(spec.name, v)) continue;
    try {
      wanted[spec.name] = param_text(spec.name, v);
    } catch (const Error& e) {
      wanted[spec.name] = "(" + std::string(e.what()) + ")";  // rejected by the method's parser, reported below
    }
  }
  for (const std::string& e : estimator_->update(params_.method, wanted)) ROS_ERROR("pose6d_node: %s", e.c_str());
}

std::optional<Eigen::Isometry3d> PoseNode::world_from_camera(const std::string& camera_frame, const ::ros::Time& stamp) {
  if (params_.world_frame.empty()) return std::nullopt;
  if (!tf_buffer_) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  }
  try {
    // At the frame's stamp when tf has it, else the latest (a static camera mount has no history).
    const ::ros::Time when = tf_buffer_->canTransform(params_.world_frame, camera_frame, stamp) ? stamp : ::ros::Time(0);
    const geometry_msgs::TransformStamped t = tf_buffer_->lookupTransform(params_.world_frame, camera_frame, when);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const auto& q = t.transform.rotation;
    T.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(t.transform.translation.x, t.transform.translation.y, t.transform.translation.z);
    return T;
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "pose6d_node: no transform %s <- %s yet (%s): T_world_obj is left out", params_.world_frame.c_str(),
                      camera_frame.c_str(), e.what());
    return std::nullopt;
  }
}

void PoseNode::process(const Pending& in) {
  const Clock::time_point start = Clock::now();
  const double cpu_start = thread_cpu_ms();
  read_params();
  std_msgs::Header header = in.depth->header;
  if (!params_.camera_frame.empty()) header.frame_id = params_.camera_frame;

  estimate::EstimateResult result;
  double estimate_ms = 0, estimate_cpu_ms = 0;
  estimate::Frame frame;
  bool usable = false;
  try {
    frame.camera = camera_from_info(*in.info);
    if (!last_camera_ || last_camera_->fx != frame.camera.fx || last_camera_->fy != frame.camera.fy ||
        last_camera_->cx != frame.camera.cx || last_camera_->cy != frame.camera.cy ||
        last_camera_->width != frame.camera.width || last_camera_->height != frame.camera.height) {
      ROS_INFO("pose6d_node: camera %dx%d, fx %.3f fy %.3f cx %.3f cy %.3f", frame.camera.width, frame.camera.height,
               frame.camera.fx, frame.camera.fy, frame.camera.cx, frame.camera.cy);
      last_camera_ = frame.camera;
    }
    if (!warned_distortion_ && !has_zero_distortion(*in.info)) {
      ROS_WARN("pose6d_node: camera_info has a non-zero distortion; the depth is taken as rectified (pinhole)");
      warned_distortion_ = true;
    }
    frame.depth = depth_from_image(*in.depth);
    if (frame.depth.width != frame.camera.width || frame.depth.height != frame.camera.height) {
      throw InvalidArgument("depth image: it is " + std::to_string(frame.depth.width) + "x" +
                            std::to_string(frame.depth.height) + " but camera_info says " +
                            std::to_string(frame.camera.width) + "x" + std::to_string(frame.camera.height));
    }
    {
      sensor_msgs::ImageConstPtr color;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        color = newest_color_;
      }
      if (color && std::abs((color->header.stamp - in.depth->header.stamp).toSec()) <= params_.color_slop_s &&
          color->width == in.depth->width && color->height == in.depth->height) {
        frame.color = color_from_image(*color);
      } else if (color_sub_) {
        ++without_color_;
      }
    }
    frame.T_world_cam = world_from_camera(header.frame_id, header.stamp);
    frame.name = "depth at " + std::to_string(header.stamp.toSec());
    usable = true;
  } catch (const Error& e) {
    ROS_ERROR_THROTTLE(5.0, "pose6d_node: %s", e.what());
    result.message = e.what();
  }
  if (usable) {
    const Clock::time_point t0 = Clock::now();
    const double cpu0 = thread_cpu_ms();
    result = estimator_->estimator().estimate(frame);
    estimate_ms = ms_between(t0, Clock::now());
    estimate_cpu_ms = thread_cpu_ms() - cpu0;
  }

  // The PoseArray first: its publication ends the latency the issue measures.
  poses_pub_.publish(pose_array(header, result));
  const Clock::time_point published = Clock::now();
  const double node_cpu_ms = thread_cpu_ms() - cpu_start - estimate_cpu_ms;

  for (std::size_t k = 0; k < result.detections.size(); ++k) {
    object_pub_.publish(pose_with_covariance(header, result.detections[k]));
    tf_broadcaster_.sendTransform(object_transform(header, result.detections[k], k));
  }
  markers_pub_.publish(box_markers(header, result));
  if (usable && labels_pub_.getNumSubscribers() > 0) {
    labels_pub_.publish(label_image_msg(header, result, frame.width(), frame.height()));
  }

  // The first object's pose through the moving average, as `pose6d locate` on a folder does:
  // frames without an object leave the filter as it was.
  if (!filter_ || filter_window_ != params_.filter_window || filter_method_ != estimator_->method()) {
    refine::PoseFilterParams fp;
    fp.window = static_cast<std::size_t>(std::max(params_.filter_window, 1));
    if (estimator_->method() == "locate") fp.symmetries = refine::box_symmetries();  // yaw in [0, pi)
    filter_ = std::make_unique<refine::MovingAveragePoseFilter>(fp);
    filter_window_ = params_.filter_window;
    filter_method_ = estimator_->method();
  }
  nlohmann::json j = result_json(header, result);
  if (result.ok() && !result.detections.empty()) {
    geometry_msgs::PoseStamped filtered;
    filtered.header = header;
    filtered.pose = pose_msg(filter_->add(result.detections.front().T_cam_obj));
    filtered_pub_.publish(filtered);
  }
  if (!usable) j["status"] = "bad_input";  // the message says what was wrong
  j["method"] = estimator_->method();
  j["params"] = estimator_->applied();
  if (frame.T_world_cam) j["T_world_cam_from_tf"] = params_.world_frame;
  std_msgs::String text;
  text.data = j.dump();
  json_pub_.publish(text);

  ++processed_;
  std::uint64_t received, dropped;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    received = received_;
    dropped = dropped_;
  }
  const nlohmann::json stats = {{"stamp_ns", header.stamp.toNSec()},
                                {"queued_ms", ms_between(in.arrival, start)},
                                {"estimate_ms", estimate_ms},
                                {"library_total_ms", result.timings.total_ms},
                                {"latency_ms", ms_between(in.arrival, published)},
                                {"overhead_ms", ms_between(in.arrival, published) - estimate_ms},
                                {"node_cpu_ms", node_cpu_ms},
                                {"received", received},
                                {"processed", processed_},
                                {"dropped", dropped},
                                {"without_color", without_color_}};
  std_msgs::String s;
  s.data = stats.dump();
  stats_pub_.publish(s);
}

}  // namespace pose6d::ros1
