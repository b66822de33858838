// Registration on the cluttered synthetic benchmark: every target of every frame searched by
// registration::register_object with the register method's defaults (one voting thread), and how
// often, how well and how fast it finds it.
//
// Frames: bench/clutter_frames.hpp (LM-O models, Kinect noise, 5-8 targets, --distractors
// primitives per scene; seed 7 by default: tune on another seed). The scene is prepared once per
// frame (registration::make_registration_scene), each target's model once per run.
// Errors, computed from the poses by the evaluate stage, independently of the code under test:
// ADD(-S) (evaluate::add_s_error; ADD-S for the LM-O models that declare a symmetry, the eggbox and
// the glue), the symmetry-aware rotation and translation errors (evaluate::rotation_translation_error)
// and MSSD / MSPD for the BOP19 average recalls. A target is found when its ADD(-S) < 0.1 d.
// AR_MSSD and AR_MSPD are computed here as `pose6d eval` computes them ([BOP]: the recall over the
// thresholds 0.05..0.5 d and 5..50 px, averaged; targets visib_fract >= 0.1), which with one
// instance of each object per frame (5-8 targets of 8 distinct models) pairs each target with the
// one pose reported for it. --write DIR also writes the frames as a BOP dataset (DIR/dataset) and
// the poses as a BOP results CSV (DIR/results.csv), for `pose6d eval` and the peers
// (bench/compare_register.py).
// Times: this thread's CPU time of register_object per target (the PPF scene sampling, the
// voting, the ICP and the scoring), the scene's preparation per frame apart.
//
// Failure analysis (--no-diagnose to skip): for each target more than half visible that is not
// found, the same PPF hypotheses are recomputed through the public API (make_ppf_scene on the
// scene's normals at the model's sampling voxel, match_ppf with up to 100 clusters), each refined
// by the same ICP and scored by score_hypothesis, and the miss is put in one class:
//   no pose     register_object returned nothing (no hypothesis refined)
//   score       a hypothesis among the refined ones (the first refine_hypotheses) refines to a
//               correct pose, but a wrong one scores higher
//   ppf rank    the first hypothesis that refines to a correct pose ranks beyond them (by votes)
//   icp         a hypothesis within 0.1 d before ICP among the refined ones, which ICP moved away
//   missing     none of the 100 clusters refines to a correct pose or lies within 0.1 d
//
// Usage: build/bench/eval_register_clutter [--frames 100] [--seed 7] [--distractors 2]
//            [--images-per-scene 5] [--first 0] [--write DIR] [--no-diagnose] [--rows FILE] [--verify]
//            [--icp-score] [--hypotheses FILE] [--peaks N] [--peak-fraction F] [--reference-step N]
//            [--reference-voxel R] [--cluster-rotation DEG] [--cluster-translation R] [--refine N]
// The last seven set registration::PpfMatchParams (peaks_per_reference, peak_fraction,
// reference_step, reference_voxel_rel, cluster_rotation_deg, cluster_translation_rel) and
// RegisterParams::refine_hypotheses, to tune them on a tuning seed; the defaults otherwise.
// --first K starts at frame K (to split a run); --rows FILE writes one JSON line per target (its
// errors, time, miss class and the pose found: R row-major, t_m in metres).
// --verify ranks the refined poses by verification (RegisterParams::verify) instead of the default;
// --icp-score by the ICP term alone (RegisterParams::depth_score off: the score before the depth
// check). --hypotheses FILE writes every one of the first 20 refined hypotheses of every target
// with its votes, ICP report, ADD(-S) and depth-check counts (one JSON line each), to choose a score
// on a tuning seed. The winners' ROC AUC: the score of each target's pose, correct (ADD(-S) < 0.1 d)
// against wrong.
// Prints tables, then one JSON line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_stats.hpp"
#include "clutter_frames.hpp"
#include "hypothesis_dump.hpp"
#include "pose6d/evaluate/bop_evaluation.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/registration/register_object.hpp"

using namespace pose6d;

namespace {


double arg_number(int& i, int argc, char** argv) {
  if (i + 1 >= argc) {
    std::fprintf(stderr, "eval_register_clutter: %s needs a value\n", argv[i]);
    std::exit(2);
  }
  return std::atof(argv[++i]);
}

struct Row {
  int frame = 0, scene_id = 0, im_id = 0, obj_id = 0;
  double visib = 0.0;
  bool has_pose = false;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  double score = 0.0;
  double add_rel = INFINITY;  // ADD(-S) / d
  double rot_deg = NAN, trans_mm = NAN;
  double mssd_rel = INFINITY, mspd_px = INFINITY;
  double ms = 0.0;
  std::string failure;  // the miss's class (diagnosed misses only)
  std::string failure_detail;
};

// The class of a miss (see the header): the hypotheses recomputed through the public API.
void diagnose(const registration::RegistrationModel& rm, const registration::RegistrationScene& scene,
              const registration::RegisterParams& params, const model::ObjectModel& m, const Eigen::Isometry3d& T_gt,
              Row& row) {
  if (!row.has_pose) {
    row.failure = "no pose";
    return;
  }
  const registration::PpfScene ppf_scene = registration::make_ppf_scene(
      scene.normals_cloud, rm.ppf->params().sampling_rel * rm.diameter_m, scene.keep.empty() ? nullptr : &scene.keep);
  registration::PpfMatchParams match = params.match;
  match.max_hypotheses = 100;
  const std::vector<registration::PpfHypothesis> hyps = registration::match_ppf(*rm.ppf, ppf_scene, match);
  registration::PoseVerifier verifier(params.verification);
  int first_correct = -1, first_close_before = -1;
  double correct_score = 0.0, best_refined_score = -1.0, best_refined_add = INFINITY;
  for (std::size_t h = 0; h < hyps.size(); ++h) {
    const bool refined_by_default = static_cast<int>(h) < params.refine_hypotheses;
    const double before = evaluate::add_s_error(hyps[h].T_cam_obj, T_gt, m) / m.diameter_m;
    if (before < 0.1 && first_close_before < 0) first_close_before = static_cast<int>(h);
    registration::ObjectPose pose;
    pose.votes = hyps[h].votes;
    pose.icp = refine::icp_projective(rm.icp_points, scene.cloud, *scene.camera, hyps[h].T_cam_obj, params.icp);
    if (!pose.icp.ok()) continue;
    pose.T_cam_obj = pose.icp.T;
    registration::score_hypothesis(rm, scene, params, verifier, pose, hyps.front().votes);
    const double after = evaluate::add_s_error(pose.T_cam_obj, T_gt, m) / m.diameter_m;
    if (refined_by_default && pose.score > best_refined_score) {
      best_refined_score = pose.score;
      best_refined_add = after;
    }
    if (after < 0.1 && first_correct < 0) {
      first_correct = static_cast<int>(h);
      correct_score = pose.score;
    }
  }
  char detail[200];
  if (first_correct >= 0 && first_correct < params.refine_hypotheses) {
    row.failure = "score";
    std::snprintf(detail, sizeof detail, "correct pose from cluster %d scores %.3f, the winner %.3f (ADD(-S) %.2f d)",
                  first_correct + 1, correct_score, row.score, row.add_rel);
  } else if (first_correct >= 0) {
    row.failure = "ppf rank";
    std::snprintf(detail, sizeof detail, "first cluster refining to a correct pose: %d of %zu (score %.3f)",
                  first_correct + 1, hyps.size(), correct_score);
  } else if (first_close_before >= 0 && first_close_before < params.refine_hypotheses) {
    row.failure = "icp";
    std::snprintf(detail, sizeof detail, "cluster %d within 0.1 d before ICP, not after", first_close_before + 1);
  } else {
    row.failure = "missing";
    std::snprintf(detail, sizeof detail, "none of %zu clusters refines to a correct pose", hyps.size());
  }
  row.failure_detail = detail;
  // The recomputation must agree with register_object's answer, or the classes mean nothing.
  if (std::abs(best_refined_add - row.add_rel) > 1e-6)
    row.failure_detail += " [recomputed winner differs: " + std::to_string(best_refined_add) + " d]";
}

// ROC AUC of the winners' scores, correct (ADD(-S) < 0.1 d) against wrong: the chance that a correct
// pose outscores a wrong one (ties count a half), by the pair count; NaN without both classes.
double winner_auc(const std::vector<Row>& rows, double min_visib) {
  std::vector<double> right, wrong;
  for (const Row& r : rows) {
    if (!r.has_pose || !(r.visib > min_visib)) continue;
    (r.add_rel < 0.1 ? right : wrong).push_back(r.score);
  }
  if (right.empty() || wrong.empty()) return NAN;
  double wins = 0.0;
  for (double a : right)
    for (double b : wrong) wins += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
  return wins / (static_cast<double>(right.size()) * static_cast<double>(wrong.size()));
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / static_cast<double>(v.size());
}

}  // namespace

int main(int argc, char** argv) {
  bench::ClutterFrameSet set;
  int first = 0;
  bool diagnose_misses = true;
  bool verify = false;  // RegisterParams::verify: rank the refined poses by rendering (off: the default)
  bool icp_score = false;  // RegisterParams::depth_score off: the ICP term alone (the score before the depth check)
  std::string write_dir, rows_path, hypotheses_path;
  registration::PpfMatchParams match;  // the voting's parameters (flags below; the defaults otherwise)
  int refine_hypotheses = registration::RegisterParams{}.refine_hypotheses;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames") set.frames = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--seed") set.seed = static_cast<std::uint64_t>(arg_number(i, argc, argv));
    else if (a == "--distractors") set.distractors = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--images-per-scene") set.images_per_scene = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--first") first = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--peaks") match.peaks_per_reference = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--peak-fraction") match.peak_fraction = arg_number(i, argc, argv);
    else if (a == "--reference-step") match.reference_step = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--reference-voxel") match.reference_voxel_rel = arg_number(i, argc, argv);
    else if (a == "--cluster-rotation") match.cluster_rotation_deg = arg_number(i, argc, argv);
    else if (a == "--cluster-translation") match.cluster_translation_rel = arg_number(i, argc, argv);
    else if (a == "--refine") refine_hypotheses = static_cast<int>(arg_number(i, argc, argv));
    else if (a == "--no-diagnose") diagnose_misses = false;
    else if (a == "--verify") verify = true;
    else if (a == "--icp-score") icp_score = true;
    else if (a == "--write" && i + 1 < argc) write_dir = argv[++i];
    else if (a == "--rows" && i + 1 < argc) rows_path = argv[++i];
    else if (a == "--hypotheses" && i + 1 < argc) hypotheses_path = argv[++i];
    else {
      std::fprintf(stderr, "eval_register_clutter: unknown argument '%s' (see the header of bench/eval_register_clutter.cpp)\n",
                   a.c_str());
      return 2;
    }
  }
  if (set.frames < 1 || set.images_per_scene < 1 || first < 0 || set.distractors < 0) {
    std::fprintf(stderr, "eval_register_clutter: --frames, --images-per-scene >= 1, --first, --distractors >= 0\n");
    return 2;
  }
  if (!write_dir.empty() && (first % set.images_per_scene != 0 || set.frames % set.images_per_scene != 0)) {
    std::fprintf(stderr, "eval_register_clutter: --write needs --first and --frames multiples of --images-per-scene\n");
    return 2;
  }

  const model::ModelDatabase db = bench::lmo_models();
  const std::vector<synth::SynthObject> objects = synth::make_synth_objects(db);
  synth::SynthParams sp = bench::clutter_synth_params(set);
  synth::FrameGenerator generator(objects, sp);
  const CameraIntrinsics& camera = sp.camera;

  // The register method's defaults (estimate::RegisterMethodParams), one voting thread.
  const registration::RegistrationModelParams model_params;
  const registration::SceneParams scene_params;
  registration::RegisterParams params;
  params.match = match;
  params.refine_hypotheses = refine_hypotheses;
  params.match.threads = 1;
  params.verify = verify;
  params.depth_score = !icp_score;
  std::map<int, registration::RegistrationModel> reg_models;
  std::vector<double> model_ms;
  for (const model::ObjectModel& m : db) {
    const double t0 = bench::thread_cpu_ms();
    reg_models.emplace(m.obj_id, registration::make_registration_model(m, model_params));
    model_ms.push_back(bench::thread_cpu_ms() - t0);
  }

  std::vector<Row> rows;
  std::ofstream hypotheses_out;
  if (!hypotheses_path.empty()) hypotheses_out.open(hypotheses_path);
  std::vector<double> scene_ms;
  std::vector<io::BopResult> results;
  synth::SynthFrame f;
  for (int n = first; n < first + set.frames; ++n) {
    generator.make(n / set.images_per_scene, n % set.images_per_scene, f, true);
    double t0 = bench::thread_cpu_ms();
    const registration::RegistrationScene scene = registration::make_registration_scene(f.depth, camera, nullptr, scene_params);
    scene_ms.push_back(bench::thread_cpu_ms() - t0);
    double frame_ms = scene_ms.back();
    const std::size_t frame_begin = rows.size();
    for (std::size_t k = 0; k < f.gt.size(); ++k) {
      const model::ObjectModel& m = db.at(f.gt[k].obj_id);
      const Eigen::Isometry3d& T_gt = f.gt[k].T_cam_obj;
      Row row;
      row.frame = n;
      row.scene_id = f.scene_id;
      row.im_id = f.im_id;
      row.obj_id = f.gt[k].obj_id;
      row.visib = f.info[k].visib_fract;
      t0 = bench::thread_cpu_ms();
      const std::vector<registration::ObjectPose> poses = registration::register_object(reg_models.at(row.obj_id), scene, params);
      row.ms = bench::thread_cpu_ms() - t0;
      frame_ms += row.ms;
      if (!poses.empty()) {
        row.has_pose = true;
        row.T = poses[0].T_cam_obj;
        row.score = poses[0].score;
        row.add_rel = evaluate::add_s_error(row.T, T_gt, m) / m.diameter_m;
        const evaluate::RotationTranslationError rt = evaluate::rotation_translation_error(row.T, T_gt, m.symmetry_transforms);
        row.rot_deg = rt.rotation_deg;
        row.trans_mm = 1e3 * rt.translation_m;
        row.mssd_rel = evaluate::mssd_error(row.T, T_gt, m) / m.diameter_m;
        row.mspd_px = evaluate::mspd_error(row.T, T_gt, camera, m) * 640.0 / camera.width;
      }
      if (diagnose_misses && row.visib > 0.5 && !(row.add_rel < 0.1))
        diagnose(reg_models.at(row.obj_id), scene, params, m, T_gt, row);
      if (hypotheses_out.is_open()) bench::dump_hypotheses(reg_models.at(row.obj_id), scene, params, m, T_gt, row.frame, row.visib, 20, hypotheses_out);
      rows.push_back(row);
    }
    for (std::size_t r = frame_begin; r < rows.size(); ++r) {
      if (!rows[r].has_pose) continue;
      io::BopResult res;
      res.scene_id = rows[r].scene_id;
      res.im_id = rows[r].im_id;
      res.obj_id = rows[r].obj_id;
      res.score = rows[r].score;
      res.R = rows[r].T.linear();
      res.t_mm = 1e3 * rows[r].T.translation();
      res.time_s = 1e-3 * frame_ms;
      results.push_back(res);
    }
    std::fprintf(stderr, "frame %d: %zu targets, %.0f ms\n", n, f.gt.size(), frame_ms);
  }

  // Per object and overall, for the targets more than half visible and for all.
  struct Tally {
    int n = 0, found = 0;
    std::vector<double> rot, trans, ms;
  };
  std::map<int, Tally> per_object;
  Tally half, all;
  std::map<std::string, int> failures;
  const auto add_to = [](Tally& t, const Row& r) {
    ++t.n;
    t.ms.push_back(r.ms);
    if (r.add_rel < 0.1) {
      ++t.found;
      t.rot.push_back(r.rot_deg);
      t.trans.push_back(r.trans_mm);
    }
  };
  for (const Row& r : rows) {
    add_to(all, r);
    if (r.visib <= 0.5) continue;
    add_to(half, r);
    add_to(per_object[r.obj_id], r);
    if (!r.failure.empty()) ++failures[r.failure];
  }
  // BOP19 recalls over the targets (visib_fract >= 0.1), one pose per target.
  const std::vector<double> mssd_k = evaluate::bop19_fraction_thresholds();
  const std::vector<double> mspd_k = evaluate::bop19_mspd_thresholds_px();
  double ar_mssd = 0.0, ar_mspd = 0.0;
  int targets = 0;
  for (const Row& r : rows) {
    if (r.visib < sp.target_min_visib_fract) continue;
    ++targets;
    for (double k : mssd_k) ar_mssd += r.mssd_rel < k ? 1.0 : 0.0;
    for (double k : mspd_k) ar_mspd += r.mspd_px < k ? 1.0 : 0.0;
  }
  ar_mssd /= std::max(1.0, static_cast<double>(targets * mssd_k.size()));
  ar_mspd /= std::max(1.0, static_cast<double>(targets * mspd_k.size()));

  std::printf("| obj | targets visib > 0.5 | found (ADD(-S) < 0.1 d) | recall | median rot deg | median trans mm | median CPU ms |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& [id, t] : per_object)
    std::printf("| %d %s | %d | %d | %.3f | %.2f | %.2f | %.0f |\n", id, db.at(id).name.c_str(), t.n, t.found,
                t.n ? static_cast<double>(t.found) / t.n : NAN, bench::median_or_nan(t.rot), bench::median_or_nan(t.trans),
                bench::median_or_nan(t.ms));
  std::printf("\nmisses of targets more than half visible, by class:");
  for (const auto& [name, count] : failures) std::printf(" %s %d;", name.c_str(), count);
  std::printf("\n");
  for (const Row& r : rows)
    if (!r.failure.empty())
      std::printf("  frame %d obj %d visib %.2f: ADD(-S) %.2f d, %s: %s\n", r.frame, r.obj_id, r.visib, r.add_rel,
                  r.failure.c_str(), r.failure_detail.c_str());

  const double recall_half = half.n ? static_cast<double>(half.found) / half.n : NAN;
  const double recall_all = all.n ? static_cast<double>(all.found) / all.n : NAN;
  std::printf("\nframes %d-%d (seed %llu, Kinect noise, %d distractors): %d targets, %d more than half visible\n", first,
              first + set.frames - 1, static_cast<unsigned long long>(set.seed), set.distractors, all.n, half.n);
  std::printf("ADD(-S) < 0.1 d recall: %.4f visib > 0.5 (%d / %d), %.4f all (%d / %d)\n", recall_half, half.found, half.n,
              recall_all, all.found, all.n);
  std::printf("found, visib > 0.5: median rotation %.3f deg, median translation %.3f mm\n", bench::median_or_nan(half.rot),
              bench::median_or_nan(half.trans));
  const double auc_half = winner_auc(rows, 0.5), auc_all = winner_auc(rows, sp.target_min_visib_fract - 1e-9);
  std::printf("ROC AUC of the winners' score, correct against wrong: %.4f visib > 0.5, %.4f visib >= %.2f\n", auc_half,
              auc_all, sp.target_min_visib_fract);
  std::printf("AR_MSSD %.4f, AR_MSPD %.4f (%d targets visib >= %.2f)\n", ar_mssd, ar_mspd, targets, sp.target_min_visib_fract);
  std::printf("CPU ms per object: median %.1f, mean %.1f; scene per frame: median %.1f; model build: median %.1f\n",
              bench::median_or_nan(all.ms), mean_of(all.ms), bench::median_or_nan(scene_ms), bench::median_or_nan(model_ms));

  if (!rows_path.empty()) {
    std::ofstream out(rows_path);
    for (const Row& r : rows) {
      nlohmann::json j = {{"frame", r.frame}, {"scene_id", r.scene_id}, {"im_id", r.im_id}, {"obj_id", r.obj_id},
                          {"visib", r.visib}, {"found", r.add_rel < 0.1}, {"ms", r.ms}, {"failure", r.failure}};
      if (r.has_pose) {
        j["add_rel"] = r.add_rel;
        j["rot_deg"] = r.rot_deg;
        j["trans_mm"] = r.trans_mm;
        j["score"] = r.score;
        std::vector<double> R, t;
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) R.push_back(r.T.linear()(a, b));
          t.push_back(r.T.translation()(a));
        }
        j["R"] = R;  // row-major
        j["t_m"] = t;
      }
      out << j.dump() << "\n";
    }
  }
  if (!write_dir.empty()) {
    synth::SynthParams wp = sp;
    wp.scenes = (first + set.frames) / set.images_per_scene;
    // Only this run's scenes: a shard-free run writes scenes 0.. scenes - 1; earlier ones are left empty
    // by --first 0, the only start --write is meant for (checked below).
    if (first != 0) {
      std::fprintf(stderr, "eval_register_clutter: --write writes frames from 0: use --first 0\n");
      return 2;
    }
    const std::string ds = write_dir + "/dataset";
    std::filesystem::create_directories(write_dir);
    synth::write_synthetic_dataset(ds, objects, wp);
    io::write_results_csv(write_dir + "/results.csv", results);
    // The written depth must be the depth registered above (the same generator, params and seed).
    generator.make(0, 0, f, false);
    const DepthImage written = io::read_depth(ds + "/test/000000/depth/000000.png");
    const bool same = written.width == f.depth.width && written.height == f.depth.height &&
                      std::equal(written.data.begin(), written.data.end(), f.depth.data.begin());
    std::printf("wrote %s and %s/results.csv (frame 0's depth %s the registered one)\n", ds.c_str(), write_dir.c_str(),
                same ? "equals" : "DIFFERS FROM");
    if (!same) return 1;
  }

  nlohmann::json j = {{"frames", set.frames},
                      {"first", first},
                      {"seed", set.seed},
                      {"distractors", set.distractors},
                      {"targets", all.n},
                      {"targets_half_visible", half.n},
                      {"recall_half_visible", recall_half},
                      {"recall_all", recall_all},
                      {"median_rot_deg", bench::median_or_nan(half.rot)},
                      {"median_trans_mm", bench::median_or_nan(half.trans)},
                      {"ar_mssd", ar_mssd},
                      {"auc_half_visible", auc_half},
                      {"auc", auc_all},
                      {"ar_mspd", ar_mspd},
                      {"ms_per_object_median", bench::median_or_nan(all.ms)},
                      {"ms_per_object_mean", mean_of(all.ms)},
                      {"scene_ms_median", bench::median_or_nan(scene_ms)},
                      {"failures", failures}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
