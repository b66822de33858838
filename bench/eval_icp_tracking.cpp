// Tracking by ICP alone on synthetic sequences of a moving object: each frame starts
// icp_projective from the previous frame's estimate (the first from the true pose), with no
// re-detection. The target: ADD(-S) < 0.1 d in >= 99 % of frames at >= 200 frames/s per
// object on one core.
//
// Sequences: each of the six asymmetric LM-O objects (1, 5, 6, 8, 9, 12; ADD applies), --frames
// frames; between frames the object turns by an angle uniform in [0, --max-deg] about a random axis
// through its origin and moves by a distance uniform in [0, --max-cm] in a random direction (kept
// 0.7-1.1 m from the camera and within 15 cm of the optical axis: a move that would leave is
// mirrored). Each frame rendered by our renderer in front of a wall and measured by the Kinect model
// (bench/refine_scenes.hpp). ADD is evaluate::add_error against the frame's true pose. Time: the
// ICP call only (rendering and noise excluded), one thread: its CPU time (what an idle core would
// take; the table) and wall clock (the JSON line). Run on one core: taskset -c 1.
//
// Usage: build/bench/eval_icp_tracking [--frames 200] [--max-cm 2] [--max-deg 5] [--seed 1]
//        [--dump DIR [--dump-frames 30]]
// Prints a Markdown table per object, then one JSON line. --dump writes the first --dump-frames
// frames of each object for bench/compare_icp.py (the same clouds and starts for Open3D's ICP):
// DIR/obj_<id>/model.f32 (the ICP's model points, x y z nx ny nz float32 rows), eval.f64 (the ADD
// points, x y z float64 rows), depth_<frame>.u16 (the raw depth image, row-major uint16), and
// DIR/manifest.json (camera, diameters, and per frame the start, the truth, our ICP's pose and
// CPU time).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_data.hpp"
#include "bench_stats.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/refine/icp.hpp"
#include "refine_scenes.hpp"

using namespace pose6d;

namespace {

void write_binary(const std::string& path, const void* data, std::size_t bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!out) {
    std::fprintf(stderr, "eval_icp_tracking: cannot write %s\n", path.c_str());
    std::exit(1);
  }
}

nlohmann::json matrix_json(const Eigen::Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}

// The model points ICP fits and the ADD points of one object, for compare_icp.py.
void dump_model(const std::string& dir, const model::ObjectModel& m) {
  std::filesystem::create_directories(dir);
  std::vector<float> rows;
  for (std::size_t i = 0; i < m.surface.size(); ++i) {
    rows.insert(rows.end(), {m.surface.x[i], m.surface.y[i], m.surface.z[i], m.surface.nx[i], m.surface.ny[i], m.surface.nz[i]});
  }
  write_binary(dir + "/model.f32", rows.data(), rows.size() * sizeof(float));
  std::vector<double> eval;
  for (const Eigen::Vector3d& p : m.eval_points) eval.insert(eval.end(), {p.x(), p.y(), p.z()});
  write_binary(dir + "/eval.f64", eval.data(), eval.size() * sizeof(double));
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 200;
  double max_cm = 2.0, max_deg = 5.0;
  std::uint64_t seed = 1;
  std::string dump;
  int dump_frames = 30;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--frames" && has_value) frames = std::atoi(argv[++i]);
    else if (a == "--max-cm" && has_value) max_cm = std::atof(argv[++i]);
    else if (a == "--max-deg" && has_value) max_deg = std::atof(argv[++i]);
    else if (a == "--seed" && has_value) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--dump" && has_value) dump = argv[++i];
    else if (a == "--dump-frames" && has_value) dump_frames = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: eval_icp_tracking [--frames N] [--max-cm CM] [--max-deg DEG] [--seed S] [--dump DIR "
                   "[--dump-frames N]]\n");
      return 2;
    }
  }
  const model::ModelDatabase db = model::load_bop_models(bench::shared_data("lmo"));
  const CameraIntrinsics camera = bench::lmo_camera();
  synth::Renderer renderer;
  std::mt19937_64 rng(seed);
  std::printf("| object | frames | ADD < 0.1 d | median ADD (d) | ICP CPU ms, median | mean | frames/s (1000 / mean) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  nlohmann::json objects = nlohmann::json::array();
  int all_frames = 0, all_good = 0;
  std::vector<double> all_ms, all_cpu_ms;
  nlohmann::json manifest{{"camera", {{"fx", camera.fx}, {"fy", camera.fy}, {"cx", camera.cx}, {"cy", camera.cy},
                                      {"width", camera.width}, {"height", camera.height},
                                      {"depth_scale", camera.depth_scale}}},
                          {"levels", nlohmann::json::array()}, {"objects", nlohmann::json::array()}};
  for (const refine::IcpLevel& level : refine::IcpParams{}.levels) {
    manifest["levels"].push_back({{"max_distance_m", level.max_distance_m}, {"max_iterations", level.max_iterations},
                                  {"point_stride", level.point_stride}});
  }
  for (const int obj_id : {1, 5, 6, 8, 9, 12}) {
    const model::ObjectModel& m = db.at(obj_id);
    const std::string obj_dir = dump.empty() ? "" : dump + "/obj_" + std::to_string(obj_id);
    nlohmann::json dumped = nlohmann::json::array();
    if (!dump.empty()) dump_model(obj_dir, m);
    Eigen::Isometry3d T_gt = bench::random_view(rng);
    Eigen::Isometry3d T_est = T_gt;
    std::vector<double> ms, cpu_ms, add_rel;
    int good = 0;
    for (int f = 0; f < frames; ++f) {
      if (f > 0) T_gt = bench::random_walk_step(T_gt, max_deg, max_cm, rng);  // the object moves
      const DepthImage depth = bench::render_kinect(m, T_gt, rng(), renderer);
      const PointCloud scene = geometry::depth_to_cloud(depth, camera);
      const Eigen::Isometry3d start = T_est;
      const double cpu0 = bench::thread_cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      const refine::IcpResult r = refine::icp_projective(m.surface, scene, camera, T_est);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      cpu_ms.push_back(bench::thread_cpu_ms() - cpu0);
      if (r.ok()) T_est = r.T;  // a failed ICP keeps the previous estimate
      const double add = evaluate::add_error(T_est, T_gt, m) / m.diameter_m;
      add_rel.push_back(add);
      if (!dump.empty() && f < dump_frames) {
        const std::string name = "depth_" + std::to_string(f) + ".u16";
        write_binary(obj_dir + "/" + name, depth.data.data(), depth.data.size() * sizeof(std::uint16_t));
        dumped.push_back({{"depth", name}, {"start", matrix_json(start)}, {"truth", matrix_json(T_gt)},
                          {"pose6d", matrix_json(T_est)}, {"pose6d_cpu_ms", cpu_ms.back()},
                          {"pose6d_add_d", add}});
      }
      good += add < 0.1 ? 1 : 0;
    }
    double mean_ms = 0.0, mean_cpu_ms = 0.0;
    for (const double t : ms) mean_ms += t / static_cast<double>(ms.size());
    for (const double t : cpu_ms) mean_cpu_ms += t / static_cast<double>(cpu_ms.size());
    std::printf("| %d | %d | %.1f %% | %.4f | %.3f | %.3f | %.0f |\n", obj_id, frames, 100.0 * good / frames,
                bench::median_or_nan(add_rel), bench::median_or_nan(cpu_ms), mean_cpu_ms, 1000.0 / mean_cpu_ms);
    objects.push_back({{"obj_id", obj_id}, {"frames", frames}, {"success", static_cast<double>(good) / frames},
                       {"median_add_d", bench::median_or_nan(add_rel)}, {"median_ms", bench::median_or_nan(ms)},
                       {"mean_ms", mean_ms}, {"median_cpu_ms", bench::median_or_nan(cpu_ms)},
                       {"mean_cpu_ms", mean_cpu_ms}});
    if (!dump.empty()) {
      manifest["objects"].push_back({{"obj_id", obj_id}, {"dir", "obj_" + std::to_string(obj_id)},
                                     {"diameter_m", m.diameter_m}, {"frames", dumped}});
    }
    all_frames += frames;
    all_good += good;
    all_ms.insert(all_ms.end(), ms.begin(), ms.end());
    all_cpu_ms.insert(all_cpu_ms.end(), cpu_ms.begin(), cpu_ms.end());
  }
  double mean_ms = 0.0, mean_cpu_ms = 0.0;
  for (const double t : all_ms) mean_ms += t / static_cast<double>(all_ms.size());
  for (const double t : all_cpu_ms) mean_cpu_ms += t / static_cast<double>(all_cpu_ms.size());
  std::printf("\nall: ADD < 0.1 d in %.2f %% of %d frames; ICP CPU median %.3f ms, mean %.3f ms (%.0f frames/s); "
              "wall median %.3f ms, mean %.3f ms\n",
              100.0 * all_good / all_frames, all_frames, bench::median_or_nan(all_cpu_ms), mean_cpu_ms,
              1000.0 / mean_cpu_ms, bench::median_or_nan(all_ms), mean_ms);
  const nlohmann::json out{{"frames", frames}, {"max_cm", max_cm}, {"max_deg", max_deg}, {"seed", seed},
                           {"success", static_cast<double>(all_good) / all_frames},
                           {"median_ms", bench::median_or_nan(all_ms)}, {"mean_ms", mean_ms},
                           {"median_cpu_ms", bench::median_or_nan(all_cpu_ms)}, {"mean_cpu_ms", mean_cpu_ms},
                           {"objects", objects}};
  std::printf("%s\n", out.dump().c_str());
  if (!dump.empty()) {
    std::ofstream(dump + "/manifest.json") << manifest.dump(1) << "\n";
    std::fprintf(stderr, "eval_icp_tracking: wrote %s/manifest.json\n", dump.c_str());
  }
  return 0;
}
