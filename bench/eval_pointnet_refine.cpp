// The PointNet pose before and after the ICP refinement (learn/refine_pose.hpp) on a synthetic test
// split of [PointNetGrasp]'s primitives (learn/primitive_samples.hpp, a seed not used in training):
// per class, the mean translation error (cm), the mean rotation error modulo the object's symmetries
// (degrees) and the sign-of-psi accuracy where it is defined, before and after, and the refinement's
// CPU time per object.
//
//   eval_pointnet_refine [--frames 350] [--seed 7] [--model DIR] [--class predicted|true]
//                        [--start network|centroid] [--association model_to_scene|scene_to_model]
//                        [--offset-deg 30] [--offset-steps 1] [--finalists 3] [--size-rounds 2]
//                        [--tie-score 0.02] [--no-face-starts] [--verbose]
//
// --start centroid leaves the networks out of the pose: every start is the identity rotation of
// Table C.2's world (R_cam_obj = Rx(pi)^T, the middle of its ranges) at the cluster's centroid, to
// show what the ICP's multi-start alone recovers ("before" is then that start).
//
// The sign "after": psi's sign of the refined rotation turned by the symmetry that brings it
// nearest the truth (the same S the rotation error minimises over), against the truth's.
#include <CLI/CLI.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_stats.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/learn/pointnet_method.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/learn/primitive_samples.hpp"
#include "pose6d/learn/refine_pose.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/scene_layout.hpp"

using namespace pose6d;

namespace {

struct Sums {
  int n = 0, signs = 0, sign_ok_before = 0, sign_ok_after = 0;
  double t_before = 0, t_after = 0, r_before = 0, r_after = 0, ms = 0;
  void add(const Sums& o) {
    n += o.n;
    signs += o.signs;
    sign_ok_before += o.sign_ok_before;
    sign_ok_after += o.sign_ok_after;
    t_before += o.t_before;
    t_after += o.t_after;
    r_before += o.r_before;
    r_after += o.r_after;
    ms += o.ms;
  }
};

// psi's sign of R_cam_obj turned by the symmetry nearest the truth, in the networks' world.
bool psi_positive_nearest(const Eigen::Matrix3d& R_cam_obj, const Eigen::Matrix3d& R_gt, const model::ObjectModel& m,
                          const Eigen::Matrix3d& R_world_cam) {
  double best = 1e9;
  Eigen::Matrix3d chosen = R_cam_obj;
  for (const Eigen::Isometry3d& S : m.symmetry_transforms) {
    const Eigen::Matrix3d R = R_cam_obj * S.linear();
    const double c = std::clamp(((R.transpose() * R_gt).trace() - 1.0) / 2.0, -1.0, 1.0);
    if (std::acos(c) < best) {
      best = std::acos(c);
      chosen = R;
    }
  }
  return euler_xyz_from_rotation(R_world_cam * chosen).psi > 0.0;
}

void print_row(const char* name, const Sums& s) {
  const double n = std::max(1, s.n);
  std::printf("%-16s %4d   %6.2f -> %6.2f   %6.1f -> %6.1f   ", name, s.n, 100 * s.t_before / n, 100 * s.t_after / n,
              s.r_before / n, s.r_after / n);
  if (s.signs > 0) {
    std::printf("%5.3f -> %5.3f", double(s.sign_ok_before) / s.signs, double(s.sign_ok_after) / s.signs);
  } else {
    std::printf("    -           ");
  }
  std::printf("   %7.1f\n", s.ms / n);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The PointNet pose before and after the ICP refinement on a synthetic test split"};
  int frames = 350;
  std::uint64_t seed = 7;
  std::string model_dir = learn::default_model_dir();
  std::string cls = "predicted", start = "network", association = "model_to_scene";
  learn::PoseRefineParams params;
  app.add_option("--frames", frames, "test frames (frame i shows class i mod 7)");
  app.add_option("--seed", seed, "the split's seed (the shipped model trained with seed 1)");
  app.add_option("--model", model_dir, "a `pose6d train --task all` folder");
  app.add_option("--class", cls, "the class the networks and the refinement take")->check(CLI::IsMember({"predicted", "true"}));
  app.add_option("--start", start, "the refinement's start")->check(CLI::IsMember({"network", "centroid"}));
  app.add_option("--association", association, "ICP pairing")->check(CLI::IsMember({"scene_to_model", "model_to_scene"}));
  app.add_option("--offset-deg", params.start_offset_deg, "PoseRefineParams::start_offset_deg");
  app.add_option("--offset-steps", params.start_offset_steps, "PoseRefineParams::start_offset_steps");
  app.add_option("--finalists", params.finalists, "PoseRefineParams::finalists");
  app.add_option("--size-rounds", params.size_rounds, "PoseRefineParams::size_rounds");
  app.add_option("--tie-score", params.tie_score, "PoseRefineParams::tie_score");
  bool no_face_starts = false;
  app.add_flag("--no-face-starts", no_face_starts, "PoseRefineParams::face_starts off");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "one line per object: errors, score, the size found");
  CLI11_PARSE(app, argc, argv);
  params.face_starts = !no_face_starts;
  params.association =
      association == "scene_to_model" ? learn::IcpAssociation::scene_to_model : learn::IcpAssociation::model_to_scene;

  const learn::PointNetModel model = learn::PointNetModel::load(model_dir);
  learn::SampleSourceParams source;
  source.points = model.points();
  source.seed = seed;
  source.keep_cluster = true;
  source.threads = 2;
  const learn::SampleSet set = learn::make_primitive_samples(source, learn::Split::test, frames);
  std::vector<learn::ObjectPoints> objects;
  std::vector<int> truth;
  for (const learn::PrimitiveSample& s : set.samples) {
    objects.push_back(s.points);
    truth.push_back(s.label);
  }
  std::vector<int> labels = truth;
  int correct = 0;
  if (cls == "predicted") {
    const std::vector<learn::ClassPrediction> classes = model.classifier.classify(objects);
    for (std::size_t i = 0; i < classes.size(); ++i) {
      labels[i] = classes[i].label;
      correct += labels[i] == truth[i] ? 1 : 0;
    }
  }
  const std::vector<learn::PoseOutput> t = model.translation.predict(objects, labels);
  const std::vector<learn::PoseOutput> r = model.rotation.predict(objects, labels);
  const std::vector<learn::PoseOutput> sg = model.sign.predict(objects, labels);
  const Eigen::Matrix3d R_world_cam = synth::single_top_view_world_from_camera().linear();
  const Eigen::Matrix3d R_cam_world = R_world_cam.transpose();

  std::array<Sums, 7> per_class{};
  for (std::size_t i = 0; i < set.samples.size(); ++i) {
    const learn::PrimitiveSample& s = set.samples[i];
    const bool sign_defined = learn::psi_sign_defined(*s.model);
    const bool label_sign_defined = learn::primitive_psi_sign_defined(labels[i]);
    Eigen::Isometry3d T0 = Eigen::Isometry3d::Identity();
    std::vector<Eigen::Isometry3d> starts;
    if (start == "network") {
      T0.linear() = R_cam_world * learn::rotation_from_outputs(r[i].euler_rad, sg[i].psi_positive >= 0.5);
      T0.translation() = t[i].translation_m;
      starts = learn::pointnet_starts(T0, R_cam_world, label_sign_defined);
    } else {
      T0.linear() = R_cam_world;
      T0.translation() = s.points.centroid.cast<double>();
      starts = {T0};
    }
    const double t0 = bench::thread_cpu_ms();
    const learn::RefinedPose refined = learn::refine_primitive_pose(s.cluster, labels[i], starts, params);
    const double ms = bench::thread_cpu_ms() - t0;

    // Errors computed here from the sample's truth, not from the refiner's residuals.
    const Eigen::Matrix3d& R_gt = s.T_cam_obj.linear();
    Sums& c = per_class[static_cast<std::size_t>(s.label)];
    ++c.n;
    c.t_before += (T0.translation() - s.T_cam_obj.translation()).norm();
    c.t_after += (refined.T_cam_obj.translation() - s.T_cam_obj.translation()).norm();
    c.r_before += learn::rotation_error_rad(T0.linear(), R_gt, *s.model) * 180.0 / M_PI;
    c.r_after += learn::rotation_error_rad(refined.T_cam_obj.linear(), R_gt, *s.model) * 180.0 / M_PI;
    c.ms += ms;
    if (verbose) {
      std::printf("%3d %-16s t %5.2f -> %5.2f cm  r %5.1f -> %5.1f deg  score %.3f (fit %.3f, cover %.3f) rms %.2f mm  "
                  "%s %d it  start %d  %s (truth box %.1f x %.1f x %.1f mm)\n",
                  s.image, synth::primitive_name(synth::kPrimitiveKinds[static_cast<std::size_t>(s.label)]),
                  100 * (T0.translation() - s.T_cam_obj.translation()).norm(),
                  100 * (refined.T_cam_obj.translation() - s.T_cam_obj.translation()).norm(),
                  learn::rotation_error_rad(T0.linear(), R_gt, *s.model) * 180.0 / M_PI,
                  learn::rotation_error_rad(refined.T_cam_obj.linear(), R_gt, *s.model) * 180.0 / M_PI, refined.score,
                  refined.fit_fraction, refined.coverage, 1e3 * refined.rms_m, refine::icp_status_name(refined.status), refined.iterations, refined.start,
                  refined.shape.describe().c_str(), 1e3 * s.model->bbox_size.x(),
                  1e3 * s.model->bbox_size.y(), 1e3 * s.model->bbox_size.z());
    }
    if (sign_defined) {
      const bool truth_positive = learn::euler_target(s.T_world_obj()).z() > 0.0;
      ++c.signs;
      c.sign_ok_before += psi_positive_nearest(T0.linear(), R_gt, *s.model, R_world_cam) == truth_positive ? 1 : 0;
      c.sign_ok_after +=
          psi_positive_nearest(refined.T_cam_obj.linear(), R_gt, *s.model, R_world_cam) == truth_positive ? 1 : 0;
    }
  }

  std::printf("eval_pointnet_refine: %d frames (%d skipped), seed %llu, class %s, start %s, association %s, "
              "offsets %.0f deg x %d, finalists %d, size rounds %d, tie %.3f, face starts %s\n",
              set.frames, set.skipped, static_cast<unsigned long long>(seed), cls.c_str(), start.c_str(),
              association.c_str(), params.start_offset_deg, params.start_offset_steps, params.finalists,
              params.size_rounds, params.tie_score, params.face_starts ? "on" : "off");
  if (cls == "predicted") {
    std::printf("classifier accuracy %.3f\n", double(correct) / std::max<std::size_t>(1, set.samples.size()));
  }
  std::printf("%-16s %4s   %-16s   %-16s   %-14s   %s\n", "class", "n", "transl. cm", "rotation deg", "sign of psi",
              "refine ms");
  Sums all;
  for (std::size_t k = 0; k < per_class.size(); ++k) {
    print_row(synth::primitive_name(synth::kPrimitiveKinds[k]), per_class[k]);
    all.add(per_class[k]);
  }
  print_row("all", all);
  return 0;
}
