#include "ros_harness.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sensor_msgs/image_encodings.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace pose6d::ros1::test {

namespace fs = std::filesystem;

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log_path) : log_path_(log_path) {
  pid_ = fork();
  if (pid_ == 0) {
    signal(SIGINT, SIG_DFL);  // a shell's background job inherits SIGINT ignored; the stop below sends it
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (pid_ <= 0) return;
  kill(pid_, SIGINT);
  for (int i = 0; i < 100; ++i) {
    if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
}

bool ChildProcess::running() { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }

std::string ChildProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {

int free_port() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
  const int port = ntohs(a.sin_port);
  close(s);
  return port;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

struct RosSession {
  std::string dir;
  std::unique_ptr<ChildProcess> master;
  std::unique_ptr<::ros::AsyncSpinner> spinner;
  std::string error;
  bool started = false;
  ~RosSession() {
    spinner.reset();
    if (started) ::ros::shutdown();
    master.reset();
    if (!dir.empty()) fs::remove_all(dir);
  }
};

RosSession& session() {
  static RosSession s;
  return s;
}

template <class Pred>
bool wait_until(Pred pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

}  // namespace

const std::string& log_dir() { return session().dir; }

bool start_ros(std::string& why) {
  RosSession& s = session();
  if (s.started) return true;
  if (!s.error.empty()) {
    why = s.error;
    return false;
  }
  if (!on_path("rosmaster")) {
    s.error = why = "rosmaster is not on PATH (Debian: python3-rosmaster, installed by scripts/setup.sh)";
    return false;
  }
  char tmpl[] = "/tmp/pose6d_ros_XXXXXX";
  s.dir = mkdtemp(tmpl);
  const int port = free_port();
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  // Everything on the loopback interface; logs in the temporary folder, not ~/.ros.
  setenv("ROS_MASTER_URI", uri.c_str(), 1);
  setenv("ROS_IP", "127.0.0.1", 1);
  unsetenv("ROS_HOSTNAME");
  setenv("ROS_HOME", s.dir.c_str(), 1);
  setenv("ROS_LOG_DIR", s.dir.c_str(), 1);
  s.master = std::make_unique<ChildProcess>(std::vector<std::string>{"rosmaster", "--core", "-p", std::to_string(port)},
                                            s.dir + "/rosmaster.log");
  int argc = 0;
  ::ros::init(argc, nullptr, "pose6d_node_test", ::ros::init_options::NoSigintHandler | ::ros::init_options::NoRosout);
  s.started = true;
  if (!wait_until([] { return ::ros::master::check(); }, 20.0)) {
    s.error = why = "rosmaster did not answer at " + uri + ": " + s.master->log();
    return false;
  }
  s.spinner = std::make_unique<::ros::AsyncSpinner>(2);
  s.spinner->start();
  return true;
}

sensor_msgs::Image depth_message(const DepthImage& mm, bool metres_float) {
  sensor_msgs::Image m;
  m.width = static_cast<std::uint32_t>(mm.width);
  m.height = static_cast<std::uint32_t>(mm.height);
  m.is_bigendian = 0;
  if (!metres_float) {
    m.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
    m.step = m.width * 2;
    m.data.resize(mm.data.size() * 2);
    std::memcpy(m.data.data(), mm.data.data(), m.data.size());
    return m;
  }
  m.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  m.step = m.width * 4;
  m.data.resize(mm.data.size() * 4);
  for (std::size_t i = 0; i < mm.data.size(); ++i) {
    const float metres = static_cast<float>(mm.data[i]) / 1000.0f;  // 0 stays 0: no measurement
    std::memcpy(m.data.data() + 4 * i, &metres, 4);
  }
  return m;
}

sensor_msgs::CameraInfo info_message(const CameraIntrinsics& c, int width, int height) {
  sensor_msgs::CameraInfo info;
  info.width = static_cast<std::uint32_t>(width);
  info.height = static_cast<std::uint32_t>(height);
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  return info;
}

NodeUnderTest::NodeUnderTest(const std::string& ns, const std::vector<std::string>& params, bool as_nodelet) : ns_(ns) {
  std::vector<std::string> argv = {POSE6D_NODE, "__ns:=/" + ns};
  if (as_nodelet) {
#ifdef POSE6D_NODELET_LOADER
    // pluginlib finds the plugin through rospack: the build's ros1 folder is the package pose6d, and
    // Debian's ROS packages (nodelet's own package.xml among them) are under /usr/share.
    const std::string packages = std::string(POSE6D_ROS_PACKAGE_DIR) + ":/usr/share";
    setenv("ROS_PACKAGE_PATH", packages.c_str(), 1);
    argv = {POSE6D_NODELET_LOADER, "standalone", "pose6d/PoseNodelet", "__name:=pose6d_node", "__ns:=/" + ns};
#else
    throw std::runtime_error("NodeUnderTest: this build has no nodelet (pose6d_nodelet)");
#endif
  }
  argv.insert(argv.end(), params.begin(), params.end());
  process_ = std::make_unique<ChildProcess>(argv, log_dir() + "/" + ns + ".log");
  depth_pub_ = nh_.advertise<sensor_msgs::Image>("/" + ns + "/depth/image_raw", 50);
  info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("/" + ns + "/depth/camera_info", 50);
  color_pub_ = nh_.advertise<sensor_msgs::Image>("/" + ns + "/color/image_raw", 50);
  const std::string out = "/" + ns + "/pose6d_node/";
  const auto at = [this](const ::ros::Time& t) -> Received& { return by_stamp_[t.toNSec()]; };
  subs_.push_back(nh_.subscribe<geometry_msgs::PoseArray>(out + "poses", 100, [this, at](const geometry_msgs::PoseArrayConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    at(m->header.stamp).poses = *m;
    ++pose_arrays_;
  }));
  const auto json_of = [](const std_msgs::StringConstPtr& m) { return nlohmann::json::parse(m->data); };
  subs_.push_back(nh_.subscribe<std_msgs::String>(out + "detections", 100, [this, json_of](const std_msgs::StringConstPtr& m) {
    const nlohmann::json j = json_of(m);
    std::lock_guard<std::mutex> lock(mutex_);
    by_stamp_[j["stamp_ns"].get<std::uint64_t>()].detections = j;
  }));
  subs_.push_back(nh_.subscribe<std_msgs::String>(out + "stats", 100, [this, json_of](const std_msgs::StringConstPtr& m) {
    const nlohmann::json j = json_of(m);
    std::lock_guard<std::mutex> lock(mutex_);
    by_stamp_[j["stamp_ns"].get<std::uint64_t>()].stats = j;
  }));
  subs_.push_back(nh_.subscribe<geometry_msgs::PoseWithCovarianceStamped>(
      out + "object_poses", 100, [this, at](const geometry_msgs::PoseWithCovarianceStampedConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        at(m->header.stamp).object_poses.push_back(*m);
      }));
  subs_.push_back(nh_.subscribe<visualization_msgs::MarkerArray>(
      out + "markers", 100, [this, at](const visualization_msgs::MarkerArrayConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex_);
        at(m->markers.front().header.stamp).markers = *m;
      }));
  subs_.push_back(nh_.subscribe<sensor_msgs::Image>(out + "labels", 100, [this, at](const sensor_msgs::ImageConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    at(m->header.stamp).labels = *m;
  }));
  subs_.push_back(nh_.subscribe<geometry_msgs::PoseStamped>(out + "filtered_pose", 100, [this, at](const geometry_msgs::PoseStampedConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    at(m->header.stamp).filtered = *m;
  }));
  // Connected both ways: the node subscribes to our inputs, we to each of its outputs.
  const bool connected = wait_until(
      [this] {
        if (depth_pub_.getNumSubscribers() == 0 || info_pub_.getNumSubscribers() == 0) return false;
        for (const ::ros::Subscriber& s : subs_)
          if (s.getNumPublishers() == 0) return false;
        return true;
      },
      20.0);
  if (!connected) ADD_FAILURE() << "pose6d_node in /" << ns << " did not connect; its log:\n" << process_->log();
}

void NodeUnderTest::publish(const SentFrame& frame, const ::ros::Time& stamp) {
  sensor_msgs::CameraInfo info = frame.info;
  sensor_msgs::Image depth = frame.depth;
  info.header.stamp = depth.header.stamp = stamp;
  info.header.frame_id = depth.header.frame_id = "camera_test";
  info_pub_.publish(info);
  depth_pub_.publish(depth);
}

void NodeUnderTest::publish_color(const sensor_msgs::Image& color, const ::ros::Time& stamp) {
  sensor_msgs::Image c = color;
  c.header.stamp = stamp;
  c.header.frame_id = "camera_test";
  color_pub_.publish(c);
}

Received NodeUnderTest::received(const ::ros::Time& stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = by_stamp_.find(stamp.toNSec());
  return it == by_stamp_.end() ? Received{} : it->second;
}

std::size_t NodeUnderTest::frames_received() {
  std::lock_guard<std::mutex> lock(mutex_);
  return pose_arrays_;
}

Received NodeUnderTest::process(const SentFrame& frame, const ::ros::Time& stamp) {
  publish(frame, stamp);
  return wait_for(stamp);
}

bool NodeUnderTest::color_connected() {
  return wait_until([this] { return color_pub_.getNumSubscribers() > 0; }, 20.0);
}

Received NodeUnderTest::wait_for(const ::ros::Time& stamp) {
  const bool done = wait_until(
      [&] {
        const Received r = received(stamp);
        return r.poses && r.detections && r.stats;
      },
      20.0);
  if (!done) ADD_FAILURE() << "no answer for the frame at " << stamp << "; the node's log:\n" << process_->log();
  std::this_thread::sleep_for(std::chrono::milliseconds(30));  // the messages published after the stats
  return received(stamp);
}

bool NodeUnderTest::wait_for_log(const std::string& text, const SentFrame& frame, ::ros::Time& stamp) {
  for (int i = 0; i < 200; ++i) {
    if (process_->log().find(text) != std::string::npos) return true;
    stamp += ::ros::Duration(0.001);
    process(frame, stamp);
  }
  return false;
}

}  // namespace pose6d::ros1::test
