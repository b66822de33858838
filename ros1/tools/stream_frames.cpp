// pose6d_ros_stream: a camera driver's stand-in for measuring pose6d_node (bench/ros_latency.sh).
// Publishes one depth frame (a file, or the rendered box scene) with its camera_info at a fixed rate,
// stamped with the time of sending, and reads the node's ~stats: per frame the time from the
// depth's arrival to the PoseArray's publication, the library's own time, and the time it waited.
// With --node-pid, the node's resident memory after --warmup frames and at the end.
#include <geometry_msgs/PoseArray.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/String.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/synth/box_scene.hpp"

namespace {

long rss_kb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("pose6d_ros_stream: streams a depth frame to pose6d_node and reports its latency");
  std::string depth_path, camera_path = "d435", ns = "camera";
  double rate_hz = 30;
  int frames = 300, warmup = 100, node_pid = -1;
  app.add_option("--depth", depth_path, "16-bit depth PNG (mm); default: the rendered 200 x 120 x 80 mm box scene");
  app.add_option("--camera", camera_path, "camera.json for --depth, or d435")->capture_default_str();
  app.add_option("--ns", ns, "the node's input namespace: <ns>/depth/image_raw, <ns>/depth/camera_info")->capture_default_str();
  app.add_option("--node", node_pid, "the node's process id, for its memory (VmRSS)");
  app.add_option("--rate", rate_hz, "frames per second")->capture_default_str()->check(CLI::Range(0.1, 1000.0));
  app.add_option("--frames", frames, "frames to send")->capture_default_str()->check(CLI::Range(1, 10000000));
  app.add_option("--warmup", warmup, "frames left out of the figures and before the first memory reading")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  std::vector<std::string> ros_args;
  ::ros::removeROSArgs(argc, argv, ros_args);
  std::vector<char*> plain;
  for (std::string& a : ros_args) plain.push_back(a.data());
  CLI11_PARSE(app, static_cast<int>(plain.size()), plain.data());

  ::ros::init(argc, argv, "pose6d_ros_stream", ::ros::init_options::AnonymousName);
  pose6d::DepthImage depth;
  pose6d::CameraIntrinsics camera = pose6d::CameraIntrinsics::realsense_d435();
  if (depth_path.empty()) {
    depth = pose6d::synth::make_box_scene().depth;
  } else {
    depth = pose6d::io::read_depth(depth_path);
    if (camera_path != "d435") camera = pose6d::io::read_camera(camera_path);
  }
  ::ros::NodeHandle nh;
  ::ros::Publisher depth_pub = nh.advertise<sensor_msgs::Image>(ns + "/depth/image_raw", 1);
  ::ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>(ns + "/depth/camera_info", 1);
  std::mutex mutex;
  std::vector<nlohmann::json> stats;
  std::vector<double> transport_ms;  // the depth's stamp (its sending) to the PoseArray's receipt
  ::ros::Subscriber stats_sub = nh.subscribe<std_msgs::String>(ns + "/pose6d_node/stats", 100, [&](const std_msgs::StringConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    stats.push_back(nlohmann::json::parse(m->data));
  });
  ::ros::Subscriber poses_sub = nh.subscribe<geometry_msgs::PoseArray>(
      ns + "/pose6d_node/poses", 100,
      [&](const geometry_msgs::PoseArrayConstPtr& m) {
        const double ms = (::ros::WallTime::now().toSec() - m->header.stamp.toSec()) * 1e3;
        std::lock_guard<std::mutex> lock(mutex);
        transport_ms.push_back(ms);
      },
      ::ros::VoidConstPtr(), ::ros::TransportHints().tcpNoDelay());
  ::ros::AsyncSpinner spinner(1);
  spinner.start();
  while (::ros::ok() && (depth_pub.getNumSubscribers() == 0 || info_pub.getNumSubscribers() == 0 ||
                         stats_sub.getNumPublishers() == 0 || poses_sub.getNumPublishers() == 0)) {
    ::ros::WallDuration(0.05).sleep();
  }
  sensor_msgs::Image image;
  image.width = static_cast<std::uint32_t>(depth.width);
  image.height = static_cast<std::uint32_t>(depth.height);
  image.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
  image.step = image.width * 2;
  image.data.resize(depth.data.size() * 2);
  std::memcpy(image.data.data(), depth.data.data(), image.data.size());
  image.header.frame_id = "camera_color_optical_frame";
  sensor_msgs::CameraInfo info;
  info.header.frame_id = image.header.frame_id;
  info.width = image.width;
  info.height = image.height;
  info.K = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};

  long rss_before = -1;
  ::ros::WallRate rate(rate_hz);
  for (int n = 0; n < frames && ::ros::ok(); ++n) {
    if (n == warmup && node_pid > 0) rss_before = rss_kb(node_pid);
    const ::ros::WallTime now = ::ros::WallTime::now();
    image.header.stamp = info.header.stamp = ::ros::Time(now.sec, now.nsec);
    info_pub.publish(info);
    depth_pub.publish(image);
    rate.sleep();
  }
  ::ros::WallDuration(1.0).sleep();  // the last answers
  const long rss_after = node_pid > 0 ? rss_kb(node_pid) : -1;

  std::lock_guard<std::mutex> lock(mutex);
  std::vector<double> overhead, estimate, queued, latency, node_cpu;
  int dropped = 0;
  for (std::size_t i = 0; i < stats.size(); ++i) {
    dropped = stats[i]["dropped"].get<int>();
    if (static_cast<int>(i) < warmup) continue;
    overhead.push_back(stats[i]["overhead_ms"].get<double>());
    estimate.push_back(stats[i]["estimate_ms"].get<double>());
    queued.push_back(stats[i]["queued_ms"].get<double>());
    latency.push_back(stats[i]["latency_ms"].get<double>());
    node_cpu.push_back(stats[i]["node_cpu_ms"].get<double>());
  }
  std::vector<double> transport(transport_ms.begin() + std::min<std::size_t>(transport_ms.size(), static_cast<std::size_t>(warmup)),
                                transport_ms.end());
  std::printf("pose6d_ros_stream: %d frames sent at %.1f Hz, %zu answered, %d dropped by the node (its mailbox)\n", frames,
              rate_hz, stats.size(), dropped);
  std::printf("  library (estimate) ms: median %.3f, p95 %.3f, max %.3f\n", percentile(estimate, 0.5),
              percentile(estimate, 0.95), percentile(estimate, 1.0));
  std::printf("  arrival -> PoseArray published ms: median %.3f, p95 %.3f, max %.3f\n", percentile(latency, 0.5),
              percentile(latency, 0.95), percentile(latency, 1.0));
  std::printf("  above the library ms: median %.3f, p95 %.3f, max %.3f\n", percentile(overhead, 0.5),
              percentile(overhead, 0.95), percentile(overhead, 1.0));
  std::printf("  the node's own CPU per frame (worker thread, outside the library) ms: median %.3f, p95 %.3f\n",
              percentile(node_cpu, 0.5), percentile(node_cpu, 0.95));
  std::printf("  waited in the mailbox ms: median %.3f, max %.3f (frame period %.1f ms)\n", percentile(queued, 0.5),
              percentile(queued, 1.0), 1e3 / rate_hz);
  std::printf("  sent -> PoseArray received (both transports) ms: median %.3f, p95 %.3f\n", percentile(transport, 0.5),
              percentile(transport, 0.95));
  if (node_pid > 0) {
    std::printf("  node VmRSS after %d frames %ld kB, after %d frames %ld kB (%+ld kB)\n", warmup, rss_before, frames,
                rss_after, rss_after - rss_before);
  }
  return 0;
}
