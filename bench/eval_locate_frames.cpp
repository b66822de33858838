// eval_locate_frames: pose6d's locate on given frames, timed the way bench/pcl_locate times PCL, for
// bench/compare_locate.py. One PlaneLocator and one LocateResult for all frames (a robot's frame
// loop: buffers warm after the first call); each frame runs W warm-up + N timed calls of
// PlaneLocator::locate, from the decoded 16-bit image to the objects' poses.
//
// Usage: eval_locate_frames [--reps N] [--warmup W] [--preset fast|standard|accurate]
//                           DEPTH.png CAMERA.json [DEPTH.png CAMERA.json ...]
// CAMERA is a BOP camera.json or one scene_camera.json entry. Prints one JSON object: per frame the
// median and every time (ms), the per-stage times of the last call, the number of objects and the
// first (largest) object's centre (camera frame, metres; null when nothing was found).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"

namespace {

using pose6d::bench::median_or_nan;

int usage() {
  std::fprintf(stderr,
               "usage: eval_locate_frames [--reps N] [--warmup W] [--preset fast|standard|accurate]\n"
               "                          DEPTH.png CAMERA.json [DEPTH.png CAMERA.json ...]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 10, warmup = 1;
  std::string preset = "standard";
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--reps" || arg == "--warmup" || arg == "--preset") && i + 1 < argc) {
      const std::string value = argv[++i];
      if (arg == "--preset") {
        preset = value;
        continue;
      }
      char* end = nullptr;
      const long n = std::strtol(value.c_str(), &end, 10);
      if (end == value.c_str() || *end != '\0' || n < (arg == "--reps" ? 1 : 0) || n > 1000000) {
        std::fprintf(stderr, "eval_locate_frames: error: %s: '%s' is not a valid count\n", arg.c_str(), value.c_str());
        return 2;
      }
      (arg == "--reps" ? reps : warmup) = static_cast<int>(n);
    } else if (!arg.empty() && arg[0] == '-') {
      return usage();
    } else {
      paths.push_back(arg);
    }
  }
  if (paths.empty() || paths.size() % 2 != 0 || (preset != "fast" && preset != "standard" && preset != "accurate")) {
    return usage();
  }
  try {
    const pose6d::estimate::LocateParams params = preset == "fast"       ? pose6d::estimate::LocateParams::fast()
                                        : preset == "accurate" ? pose6d::estimate::LocateParams::accurate()
                                                               : pose6d::estimate::LocateParams::standard();
    pose6d::estimate::PlaneLocator locator(params);
    pose6d::estimate::LocateResult result;
    nlohmann::json frames = nlohmann::json::array();
    for (std::size_t f = 0; f < paths.size(); f += 2) {
      const pose6d::DepthImage depth = pose6d::io::read_depth(paths[f]);
      const pose6d::CameraIntrinsics camera = pose6d::io::read_camera(paths[f + 1]);
      std::vector<double> times;
      for (int r = 0; r < warmup + reps; ++r) {
        const pose6d::Stopwatch watch;
        locator.locate(depth, camera, std::nullopt, {}, result);
        const double ms = watch.ms();
        if (r >= warmup) times.push_back(ms);
      }
      const pose6d::estimate::LocateTimings& t = result.timings;
      nlohmann::json frame = {{"depth", paths[f]},
                              {"camera", paths[f + 1]},
                              {"median_ms", median_or_nan(times)},
                              {"times_ms", times},
                              {"stages_ms", {{"deproject", t.deproject_ms}, {"plane", t.plane_ms}, {"removal", t.removal_ms},
                                             {"cluster", t.cluster_ms}, {"pose", t.pose_ms}}},
                              {"objects", result.objects.size()},
                              {"reason", result.ok() ? "" : result.message},
                              {"centre", nullptr}};
      if (!result.objects.empty()) {
        const Eigen::Vector3d c = result.objects[0].T_cam_obj.translation();
        frame["centre"] = {c.x(), c.y(), c.z()};
      }
      frames.push_back(frame);
    }
    const nlohmann::json out = {{"preset", preset}, {"reps", reps}, {"warmup", warmup}, {"frames", frames}};
    std::printf("%s\n", out.dump().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_locate_frames: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
