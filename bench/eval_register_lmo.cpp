// Registration on the real LM-O frame (scene 2, image 3, depth only; ../shared/data/lmo): every
// annotated object searched in the whole frame with one parameter set, its ADD(-S) against the
// ground truth as a fraction of the diameter, and the time per object (this thread's CPU time).
//   build/bench/eval_register_lmo [threads [sampling distance_step reference_step margin refine_hypotheses]]
// POSE6D_OBJECTS=,5,8, searches only those ids; POSE6D_ALL=1 also lists every refined hypothesis
// with its ADD(-S) (where the right pose ranks). For the speed sweep: POSE6D_PLANES=N (the scene's
// planes left out of the PPF scene at most, 0 = none), POSE6D_SCENE_FACTOR=F (the PPF scene's voxel a
// multiple of the model's), POSE6D_ANGLE_STEP=deg, POSE6D_SCORE_RESIDUAL=0|1. For the hypotheses:
// POSE6D_PEAKS, POSE6D_PEAK_FRACTION, POSE6D_REFERENCE_VOXEL, POSE6D_CLUSTER_ROTATION (below).
// POSE6D_HYPOTHESES=ppf|sift|both: where the hypotheses come from (RegisterParams::hypotheses; sift
// and both read the frame's rgb/000003.png and build each model's SIFT keypoints, through the cache
// folder POSE6D_SIFT_CACHE when set); POSE6D_SIFT_VIEWS=N, POSE6D_SIFT_RATIO=R.
// docs/benchmarks.md has the figures.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>

#include "bench_data.hpp"
#include "bench_stats.hpp"
#include "hypothesis_dump.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/register_object.hpp"
#include "pose6d/registration/sift_cache.hpp"

int main(int argc, char** argv) {
  using namespace pose6d;
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  // Optional overrides for exploring: sampling, distance step, reference step, margin, refine count,
  // verify (1/0), verification's tolerance as a fraction of the diameter, its minimum visible share.
  registration::RegistrationModelParams model_params;
  registration::RegisterParams params;
  params.match.threads = threads;
  if (argc > 2) model_params.ppf.sampling_rel = std::atof(argv[2]);
  if (argc > 3) model_params.ppf.distance_step_rel = std::atof(argv[3]);
  if (argc > 4) params.match.reference_step = std::atoi(argv[4]);
  if (argc > 5) params.match.neighbour_margin = std::atof(argv[5]);
  if (argc > 6) params.refine_hypotheses = std::atoi(argv[6]);
  if (argc > 7) params.verify = std::atoi(argv[7]) != 0;
  if (argc > 8) params.verification.tolerance_diameter_fraction = std::atof(argv[8]);
  if (argc > 9) params.verification.min_visible_fraction = std::atof(argv[9]);
  // POSE6D_PLANES=N: the scene's planes left out of the PPF scene at most (0: none).
  registration::SceneParams scene_params;
  if (const char* planes = std::getenv("POSE6D_PLANES")) {
    scene_params.planes.enabled = std::atoi(planes) > 0;
    if (scene_params.planes.enabled) scene_params.planes.max_planes = std::atoi(planes);
  }
  if (const char* f = std::getenv("POSE6D_SCENE_FACTOR")) params.scene_sampling_factor = std::atof(f);
  if (const char* a = std::getenv("POSE6D_ANGLE_STEP")) model_params.ppf.angle_step_deg = std::atof(a);
  if (const char* r = std::getenv("POSE6D_SCORE_RESIDUAL")) params.score_residual = std::atoi(r) != 0;
  // The depth score's check (RegisterParams::depth_check): POSE6D_DEPTH_TOL=metres (its floor),
  // POSE6D_OUTLINE_PX=half-width.
  if (const char* t = std::getenv("POSE6D_DEPTH_TOL")) params.depth_check.min_tolerance_m = std::atof(t);
  if (const char* o = std::getenv("POSE6D_OUTLINE_PX")) params.depth_check.outline_window_px = std::atoi(o);
  // The hypotheses (PpfMatchParams): POSE6D_PEAKS=N (peaks_per_reference), POSE6D_PEAK_FRACTION=F,
  // POSE6D_REFERENCE_VOXEL=R (reference_voxel_rel), POSE6D_CLUSTER_ROTATION=deg.
  if (const char* v = std::getenv("POSE6D_PEAKS")) params.match.peaks_per_reference = std::atoi(v);
  if (const char* v = std::getenv("POSE6D_PEAK_FRACTION")) params.match.peak_fraction = std::atof(v);
  if (const char* v = std::getenv("POSE6D_REFERENCE_VOXEL")) params.match.reference_voxel_rel = std::atof(v);
  if (const char* v = std::getenv("POSE6D_CLUSTER_ROTATION")) params.match.cluster_rotation_deg = std::atof(v);
  if (const char* v = std::getenv("POSE6D_HYPOTHESES")) params.hypotheses = registration::parse_hypothesis_source(v);
  const bool sift = params.hypotheses != registration::HypothesisSource::ppf;
  registration::SiftModelParams sift_params;
  if (const char* v = std::getenv("POSE6D_SIFT_VIEWS")) sift_params.views = std::atoi(v);
  if (const char* v = std::getenv("POSE6D_SIFT_RATIO")) params.sift.ratio = std::atof(v);
  registration::ModelCache sift_cache;
  if (const char* v = std::getenv("POSE6D_SIFT_CACHE")) sift_cache.dir = v;
  const char* only = std::getenv("POSE6D_OBJECTS");
  // POSE6D_DUMP=FILE: every one of the first 20 refined hypotheses of each object, one JSON line each
  // (bench/hypothesis_dump.hpp), to choose a score.
  std::ofstream dump;
  if (const char* d = std::getenv("POSE6D_DUMP")) dump.open(d);
  const std::string root = bench::shared_data("lmo");
  const model::ModelDatabase models = model::load_bop_models(root);
  const CameraIntrinsics camera = io::read_camera_json(root + "/camera.json");
  const DepthImage depth = io::read_depth(root + "/test/000002/depth/000003.png");
  const auto gt = io::read_scene_gt(root + "/test/000002/scene_gt.json").at(3);
  const auto info = io::read_scene_gt_info(root + "/test/000002/scene_gt_info.json").at(3);

  double t0 = bench::thread_cpu_ms();
  registration::RegistrationScene scene = registration::make_registration_scene(depth, camera, nullptr, scene_params);
  const double scene_ms = bench::thread_cpu_ms() - t0;
  if (sift) {
    t0 = bench::thread_cpu_ms();
    registration::add_frame_sift(scene, io::read_color(root + "/test/000002/rgb/000003.png"));
    std::printf("frame SIFT: %.1f ms, %zu keypoints lifted\n", bench::thread_cpu_ms() - t0, scene.sift->size());
  }
  std::size_t kept = 0;
  for (std::uint8_t k : scene.keep) kept += k;
  std::printf("scene (cloud + normals + planes): %.1f ms, %zu planes, %zu of %zu normal points kept for the PPF scene\n",
              scene_ms, scene.planes.size(), scene.keep.empty() ? scene.normals_cloud.size() : kept,
              scene.normals_cloud.size());
  std::printf("obj  visib  add/d   score  votes  model_ms  ppf_pts scene_pts  refs   pairs     votes  samp_ms match_ms icp_ms score_ms total_ms"
              " src  sift_model_ms sift_kp matches right sift_hyp sift_ms\n");
  for (std::size_t k = 0; k < gt.size(); ++k) {
    if (only && std::string(only).find("," + std::to_string(gt[k].obj_id) + ",") == std::string::npos) continue;
    const model::ObjectModel& m = models.at(gt[k].obj_id);
    t0 = bench::thread_cpu_ms();
    registration::RegistrationModel rm = registration::make_registration_model(m, model_params);
    const double model_ms = bench::thread_cpu_ms() - t0;
    double sift_model_ms = 0.0;
    if (sift) {
      t0 = bench::thread_cpu_ms();
      rm.sift = std::make_shared<const registration::SiftModel>(registration::cached_sift_model(m, sift_params, sift_cache));
      sift_model_ms = bench::thread_cpu_ms() - t0;
    }
    // SIFT matches that the ground truth confirms: the model keypoint within 2 cm of its frame keypoint.
    std::size_t right = 0;
    if (sift) {
      for (const registration::SiftMatch& sm : registration::match_sift(*rm.sift, *scene.sift, params.sift.ratio)) {
        const Eigen::Vector3d p = gt[k].T_cam_obj * rm.sift->features.points[sm.model].cast<double>();
        if ((p - scene.sift->points[sm.frame].cast<double>()).norm() < 0.02) ++right;
      }
    }
    registration::RegisterStats stats;
    t0 = bench::thread_cpu_ms();
    const auto poses = registration::register_object(rm, scene, params, &stats);
    const double total_ms = bench::thread_cpu_ms() - t0;
    const double err = poses.empty() ? -1.0 : evaluate::add_s_error(poses[0].T_cam_obj, gt[k].T_cam_obj, m) / m.diameter_m;
    std::printf("%3d  %.2f  %6.3f  %.3f %6.0f  %8.1f  %7zu %9zu %5zu %7zu %9zu  %7.1f %8.1f %6.1f %8.2f %8.1f %4s %13.1f %7zu %7zu %5zu %8zu %7.1f\n",
                gt[k].obj_id, info[k].visib_fract, err, poses.empty() ? 0.0 : poses[0].score,
                poses.empty() ? 0.0 : poses[0].votes, model_ms, rm.ppf->points().size(), stats.match.scene_points,
                stats.match.reference_points, stats.match.pairs, stats.match.votes, stats.scene_ms, stats.match_ms,
                stats.refine_ms, stats.verify_ms, total_ms, poses.empty() ? "-" : registration::to_string(poses[0].source),
                sift_model_ms, stats.sift.model_keypoints, stats.sift.matches, right, stats.sift_hypotheses, stats.sift_ms);
    if (dump.is_open()) bench::dump_hypotheses(rm, scene, params, m, gt[k].T_cam_obj, 0, info[k].visib_fract, 20, dump);
    if (std::getenv("POSE6D_ALL")) {
      params.instances = 100;
      for (const auto& p : registration::register_object(rm, scene, params))
        std::printf("      %s add/d %.3f score %.3f votes %.0f pairs %zu cand %zu icp_inliers %.3f rms_mm %.2f drawn %d agree %d violate %d "
                    "occluded %d fit %.3f support %.3f | depth front %zu occluded %zu violation %zu outline %zu agree %zu\n",
                    registration::to_string(p.source), evaluate::add_s_error(p.T_cam_obj, gt[k].T_cam_obj, m) / m.diameter_m, p.score, p.votes, p.icp.pairs,
                    p.icp.candidates, p.icp.inlier_fraction, 1e3 * p.icp.rms_m, p.verification.drawn_pixels, p.verification.agree_pixels,
                    p.verification.violation_pixels, p.verification.occluded_pixels, p.verification.fit,
                    p.verification.support, p.depth.front, p.depth.occluded, p.depth.violation, p.depth.outline,
                    p.depth.agree);
      params.instances = 1;
    }
  }
  return 0;
}
