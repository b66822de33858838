// Tracking with occluders, clutter and the fall-back to detection: registration::Tracker (ICP from
// the last pose; register_object when the score drops below TrackParams::min_score) on synthetic
// sequences harder than eval_icp_tracking's, which has the object alone before a wall.
//
// Per asymmetric LM-O object (1, 5, 6, 8, 9, 12; ADD applies), --frames frames of the same random
// walk as eval_icp_tracking (bench/refine_scenes.hpp: up to --max-cm and --max-deg a frame), each
// rendered by our renderer with LM-O's Kinect noise, and in the frame:
//   - the table: a plane tilted 50 degrees from the view direction, 0.25 m behind the object;
//   - a distractor: the next object of the list, standing still 18 cm beside the object's start;
//   - a passing occluder: a 6 x 6 x 20 cm box 15 cm in front of the object that sweeps across it
//     from 30 cm left to 30 cm right over 60 frames, every 100 frames (frames 20-80, 120-180, ...);
//   - a forced loss: a 40 x 40 cm board 20 cm in front hides the object wholly for 5 frames at
//     --hide-at (200), and at --jump-at (250) the object jumps 12 cm and 90 degrees.
// The first frame starts from the true pose. The object's visible fraction is its pixels in the
// frame over its pixels rendered alone (as BOP's visib_fract). ADD is evaluate::add_error against
// the frame's true pose. Time: Tracker::step (deprojection, ICP, score, and the detection when it
// runs; rendering and noise excluded), one thread's CPU time; run on one core: taskset -c 1.
//
// Usage: build/bench/eval_track_clutter [--frames 300] [--max-cm 2] [--max-deg 5] [--seed 1]
//        [--min-score 0.5] [--velocity] [--hide-at 200] [--jump-at 250]
// Prints a Markdown table per object, then one JSON line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_data.hpp"
#include "bench_stats.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/track.hpp"
#include "pose6d/synth/primitives.hpp"
#include "refine_scenes.hpp"

using namespace pose6d;

namespace {

double mean_or_nan(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

std::size_t count_id(const LabelImage& ids, std::uint16_t id) {
  std::size_t n = 0;
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u) n += ids.at(u, v) == id ? 1 : 0;
  return n;
}

std::size_t count_drawn(const Image<float>& depth) {
  std::size_t n = 0;
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) n += depth.at(u, v) > 0.0f ? 1 : 0;
  return n;
}

Eigen::Isometry3d at(const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t;
  return T;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 300, hide_at = 200, jump_at = 250;
  double max_cm = 2.0, max_deg = 5.0;
  std::uint64_t seed = 1;
  bool trace = false;  // one stderr line per frame
  int only = 0;        // 0: every object
  registration::TrackParams params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--frames" && has_value) frames = std::atoi(argv[++i]);
    else if (a == "--max-cm" && has_value) max_cm = std::atof(argv[++i]);
    else if (a == "--max-deg" && has_value) max_deg = std::atof(argv[++i]);
    else if (a == "--seed" && has_value) seed = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--min-score" && has_value) params.min_score = std::atof(argv[++i]);
    else if (a == "--hide-at" && has_value) hide_at = std::atoi(argv[++i]);
    else if (a == "--jump-at" && has_value) jump_at = std::atoi(argv[++i]);
    else if (a == "--velocity") params.constant_velocity = true;
    else if (a == "--trace") trace = true;
    else if (a == "--objects" && has_value) only = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: eval_track_clutter [--frames N] [--max-cm CM] [--max-deg DEG] [--seed S] [--min-score X] "
                   "[--velocity] [--hide-at F] [--jump-at F]\n");
      return 2;
    }
  }
  params.validate();
  const model::ModelDatabase db = model::load_bop_models(bench::shared_data("lmo"));
  const CameraIntrinsics camera = bench::lmo_camera();
  synth::RenderParams render_params;
  render_params.shade = false;
  synth::Renderer renderer(render_params);
  const TriangleMesh bottle = synth::primitive_mesh(synth::make_cuboid(0.06, 0.06, 0.20));
  const TriangleMesh board = synth::primitive_mesh(synth::make_cuboid(0.40, 0.40, 0.01));
  std::mt19937_64 rng(seed);
  synth::SensorParams sensor;
  sensor.kind = synth::SensorKind::kinect;
  const Eigen::Vector3d table_normal(0.0, -std::sin(50.0 * M_PI / 180.0), -std::cos(50.0 * M_PI / 180.0));

  std::printf("| object | frames | ADD < 0.1 d, all | visible >= 0.3: frames, ADD < 0.1 d | re-detections | lost | "
              "ICP-only frames: CPU ms mean, frames/s | all frames: CPU ms mean, frames/s | detection CPU ms, median |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const std::vector<int> ids{1, 5, 6, 8, 9, 12};
  nlohmann::json objects = nlohmann::json::array();
  int all_good = 0, all_visible = 0, all_visible_good = 0, all_redetect = 0, all_lost = 0;
  std::vector<double> all_icp_ms, all_ms;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (only != 0 && ids[k] != only) continue;
    const model::ObjectModel& m = db.at(ids[k]);
    const model::ObjectModel& distractor = db.at(ids[(k + 1) % ids.size()]);
    Eigen::Isometry3d T_gt = bench::random_view(rng);
    Eigen::Isometry3d T_distractor = bench::random_view(rng);
    T_distractor.translation() = T_gt.translation() + Eigen::Vector3d(0.18, 0.0, 0.0);
    registration::Tracker tracker(registration::make_registration_model(m), T_gt, params);
    std::vector<double> icp_only_ms, step_ms, detect_ms;
    int good = 0, visible = 0, visible_good = 0, redetect = 0, lost = 0;
    for (int f = 0; f < frames; ++f) {
      if (f == jump_at) {
        T_gt = bench::perturbed(T_gt, M_PI / 2.0, 0.12, rng);
        T_gt = bench::random_walk_step(T_gt, 0.0, 0.0, rng);  // mirrored back into the region
      } else if (f > 0) {
        T_gt = bench::random_walk_step(T_gt, max_deg, max_cm, rng);
      }
      std::vector<synth::RenderObject> scene(2);
      scene[0].mesh = &m.mesh;
      scene[0].T_cam_obj = T_gt;
      scene[0].closed = m.closed;
      scene[1].mesh = &distractor.mesh;
      scene[1].T_cam_obj = T_distractor;
      scene[1].closed = distractor.closed;
      const int phase = f % 100;
      if (phase >= 20 && phase < 80) {  // the passing box, 15 cm in front
        const double x = -0.30 + 0.60 * (phase - 20) / 60.0;
        scene.push_back({&bottle, at(T_gt.translation() + Eigen::Vector3d(x, 0.0, -0.15)), std::nullopt, false});
      }
      if (f >= hide_at && f < hide_at + 5) {  // the board: the object wholly hidden
        Eigen::Isometry3d T_board = at(T_gt.translation() + Eigen::Vector3d(0.0, 0.0, -0.20));
        scene.push_back({&board, T_board, std::nullopt, false});
      }
      synth::SupportPlane table;
      table.normal = table_normal;
      table.offset_m = -table_normal.dot(T_gt.translation() + Eigen::Vector3d(0.0, 0.0, 0.25));
      synth::RenderedFrame frame;
      renderer.render(camera, scene, table, frame);
      Image<float> alone;
      renderer.render_depth(camera, scene[0], alone);
      const std::size_t alone_px = count_drawn(alone);
      const double visib = alone_px == 0 ? 0.0 : static_cast<double>(count_id(frame.instance, 1)) / alone_px;
      const DepthImage depth = synth::simulate_sensor(frame.depth, camera, sensor, rng());

      const double cpu0 = bench::thread_cpu_ms();
      const registration::TrackStep s = tracker.step(depth, camera);
      const double cpu = bench::thread_cpu_ms() - cpu0;
      step_ms.push_back(cpu);
      if (s.redetected) {
        ++redetect;
        detect_ms.push_back(cpu);
      } else {
        icp_only_ms.push_back(cpu);
      }
      lost += s.lost ? 1 : 0;
      const double add_d = evaluate::add_error(s.T_cam_obj, T_gt, m) / m.diameter_m;
      const bool ok = add_d < 0.1;
      if (trace) {
        std::fprintf(stderr, "obj %d frame %d visib %.2f score %.3f icp %.3f %.3f %s redetected %d from_detection %d lost %d ADD %.3f d (ICP %.3f d) %.1f ms\n",
                     ids[k], f, visib, s.score, s.icp_score, s.icp.inlier_fraction, refine::icp_status_name(s.icp.status), s.redetected,
                     s.from_detection, s.lost, add_d, evaluate::add_error(s.icp.T, T_gt, m) / m.diameter_m, cpu);
      }
      good += ok ? 1 : 0;
      if (visib >= 0.3) {
        ++visible;
        visible_good += ok ? 1 : 0;
      }
    }
    const double icp_mean = mean_or_nan(icp_only_ms), all_mean = mean_or_nan(step_ms);
    std::printf("| %d | %d | %.1f %% | %d, %.1f %% | %d | %d | %.3f, %.0f | %.3f, %.0f | %.0f |\n", ids[k], frames,
                100.0 * good / frames, visible, 100.0 * visible_good / std::max(1, visible), redetect, lost, icp_mean,
                1000.0 / icp_mean, all_mean, 1000.0 / all_mean, bench::median_or_nan(detect_ms));
    std::fflush(stdout);
    objects.push_back({{"obj_id", ids[k]}, {"frames", frames}, {"success", static_cast<double>(good) / frames},
                       {"visible_frames", visible},
                       {"visible_success", static_cast<double>(visible_good) / std::max(1, visible)},
                       {"redetections", redetect}, {"lost", lost}, {"icp_only_mean_cpu_ms", icp_mean},
                       {"mean_cpu_ms", all_mean}, {"median_detect_cpu_ms", bench::median_or_nan(detect_ms)}});
    all_good += good;
    all_visible += visible;
    all_visible_good += visible_good;
    all_redetect += redetect;
    all_lost += lost;
    all_icp_ms.insert(all_icp_ms.end(), icp_only_ms.begin(), icp_only_ms.end());
    all_ms.insert(all_ms.end(), step_ms.begin(), step_ms.end());
  }
  const int all_frames = frames * static_cast<int>(ids.size());
  const double icp_mean = mean_or_nan(all_icp_ms), all_mean = mean_or_nan(all_ms);
  std::printf("\nall: ADD < 0.1 d in %.2f %% of %d frames, %.2f %% of the %d at least 0.3 visible; %d re-detections, "
              "%d lost; ICP-only frames %.3f ms CPU mean (%.0f frames/s), all frames %.3f ms (%.0f frames/s)\n",
              100.0 * all_good / all_frames, all_frames, 100.0 * all_visible_good / std::max(1, all_visible),
              all_visible, all_redetect, all_lost, icp_mean, 1000.0 / icp_mean, all_mean, 1000.0 / all_mean);
  const nlohmann::json out{{"frames", frames}, {"max_cm", max_cm}, {"max_deg", max_deg}, {"seed", seed},
                           {"min_score", params.min_score}, {"constant_velocity", params.constant_velocity},
                           {"success", static_cast<double>(all_good) / all_frames},
                           {"visible_success", static_cast<double>(all_visible_good) / std::max(1, all_visible)},
                           {"redetections", all_redetect}, {"lost", all_lost}, {"icp_only_mean_cpu_ms", icp_mean},
                           {"mean_cpu_ms", all_mean}, {"objects", objects}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
