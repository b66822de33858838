// The convergence basin of point-to-plane ICP (refine/icp.hpp): the share of starts from which it
// reaches ADD < 0.1 d, against the initial error, and its time per call.
//
// Frames: each of the six asymmetric LM-O objects (1 ape, 5 can, 6 cat, 8 driller, 9 duck, 12
// holepuncher; the eggbox and glue are symmetric) in --views random orientations 0.82-0.98 m from the
// Kinect, rendered by our renderer in front of a wall and measured by the Kinect model
// (bench/refine_scenes.hpp). Per view and initial error (a turn of `deg` about a random axis
// through the object's origin and a move of `cm` in a random direction), --starts starts.
// ADD is evaluate::add_error against the rendered pose. Time: icp_projective (or icp_kdtree with
// --kdtree, the tree built once per frame, outside the time), one thread, CPU and wall clock.
//
// Usage: build/bench/eval_icp_basin [--views 10] [--starts 5] [--seed 1] [--kdtree]
//                                   [--levels 4:0.04:10,2:0.02:10,1:0.01:15] [--kernel tukey|huber|none]
//                                   [--window 24] [--no-self-occlusion]   (IcpParams' fields)
// Prints a Markdown table (success rate per cm x deg cell), then one JSON line.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <sstream>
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

std::vector<refine::IcpLevel> parse_levels(const std::string& text) {
  std::vector<refine::IcpLevel> levels;
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    refine::IcpLevel level;
    if (std::sscanf(item.c_str(), "%d:%lf:%d", &level.point_stride, &level.max_distance_m, &level.max_iterations) != 3) {
      std::fprintf(stderr, "eval_icp_basin: --levels wants stride:distance_m:iterations,..., got '%s'\n", item.c_str());
      std::exit(2);
    }
    levels.push_back(level);
  }
  return levels;
}

}  // namespace

int main(int argc, char** argv) {
  int views = 10, starts = 5;
  std::uint64_t seed = 1;
  bool kdtree = false;
  refine::IcpParams params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--views" && has_value) views = std::atoi(argv[++i]);
    else if (a == "--starts" && has_value) starts = std::atoi(argv[++i]);
    else if (a == "--seed" && has_value) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--kdtree") kdtree = true;
    else if (a == "--window" && has_value) params.projective_window_px = std::atoi(argv[++i]);
    else if (a == "--no-self-occlusion") params.self_occlusion = false;
    else if (a == "--levels" && has_value) params.levels = parse_levels(argv[++i]);
    else if (a == "--kernel" && has_value) {
      const std::string k = argv[++i];
      params.kernel = k == "none" ? refine::RobustKernel::none
                      : k == "huber" ? refine::RobustKernel::huber : refine::RobustKernel::tukey;
    } else {
      std::fprintf(stderr,
                   "usage: eval_icp_basin [--views N] [--starts N] [--seed S] [--kdtree] [--levels ...] [--kernel K]"
                   " [--window PX] [--no-self-occlusion]\n");
      return 2;
    }
  }
  params.validate();
  const model::ModelDatabase db = model::load_bop_models(bench::shared_data("lmo"));
  const std::vector<double> shifts_cm{0, 1, 2, 3, 4, 5};
  const std::vector<double> turns_deg{0, 5, 10, 15, 20, 30};
  std::vector<std::vector<int>> success(shifts_cm.size(), std::vector<int>(turns_deg.size(), 0));
  int per_cell = 0;
  std::vector<double> times_ms, cpu_ms;
  std::mt19937_64 rng(seed);
  synth::Renderer renderer;
  const CameraIntrinsics camera = bench::lmo_camera();
  for (const int obj_id : {1, 5, 6, 8, 9, 12}) {
    const model::ObjectModel& m = db.at(obj_id);
    for (int view = 0; view < views; ++view) {
      const Eigen::Isometry3d T_gt = bench::random_view(rng);
      const PointCloud scene = geometry::depth_to_cloud(bench::render_kinect(m, T_gt, rng(), renderer), camera);
      PointCloud packed;
      if (kdtree) geometry::depth_to_points(geometry::cloud_to_depth(scene, camera), camera, {}, packed);
      std::optional<geometry::KdTree> tree;
      if (kdtree) tree.emplace(packed);
      per_cell += starts;
      for (std::size_t a = 0; a < shifts_cm.size(); ++a) {
        for (std::size_t b = 0; b < turns_deg.size(); ++b) {
          for (int s = 0; s < starts; ++s) {
            const Eigen::Isometry3d T0 = bench::perturbed(T_gt, turns_deg[b] * M_PI / 180.0, shifts_cm[a] * 0.01, rng);
            const double cpu0 = bench::thread_cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
            const refine::IcpResult r = kdtree ? refine::icp_kdtree(m.surface, packed, *tree, T0, params)
                                               : refine::icp_projective(m.surface, scene, camera, T0, params);
            times_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            cpu_ms.push_back(bench::thread_cpu_ms() - cpu0);
            if (r.ok() && evaluate::add_error(r.T, T_gt, m) < 0.1 * m.diameter_m) ++success[a][b];
          }
        }
      }
    }
  }
  std::printf("ICP (%s) success rate, ADD < 0.1 d, %d starts per cell (6 objects x %d views x %d)\n\n",
              kdtree ? "kdtree" : "projective", per_cell, views, starts);
  std::printf("| start error |");
  for (const double d : turns_deg) std::printf(" %g deg |", d);
  std::printf("\n|---|");
  for (std::size_t b = 0; b < turns_deg.size(); ++b) std::printf("---|");
  std::printf("\n");
  nlohmann::json cells = nlohmann::json::array();
  for (std::size_t a = 0; a < shifts_cm.size(); ++a) {
    std::printf("| %g cm |", shifts_cm[a]);
    for (std::size_t b = 0; b < turns_deg.size(); ++b) {
      const double rate = static_cast<double>(success[a][b]) / per_cell;
      std::printf(" %.1f %% |", 100.0 * rate);
      cells.push_back({{"cm", shifts_cm[a]}, {"deg", turns_deg[b]}, {"success", rate}});
    }
    std::printf("\n");
  }
  const double median = bench::median_or_nan(times_ms);
  const double p90 = bench::quantile_or_nan(times_ms, 0.9);
  const double cpu_median = bench::median_or_nan(cpu_ms);
  std::printf("\ntime per ICP call: CPU median %.3f ms; wall median %.3f ms, 90th percentile %.3f ms (%zu calls)\n",
              cpu_median, median, p90, times_ms.size());
  nlohmann::json out{{"method", kdtree ? "kdtree" : "projective"}, {"views", views}, {"starts", starts},
                     {"window_px", params.projective_window_px}, {"self_occlusion", params.self_occlusion},
                     {"kernel", refine::robust_kernel_name(params.kernel)},
                     {"seed", seed}, {"cells", cells}, {"median_ms", median}, {"p90_ms", p90},
                     {"median_cpu_ms", cpu_median}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
