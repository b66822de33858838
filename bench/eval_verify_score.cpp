// What the verification score (registration/verify.hpp) means: how well it separates correct poses
// from wrong ones on cluttered synthetic frames, and its time per hypothesis.
//
// Frames: `pose6d synth --layout clutter` frames in memory (synth::FrameGenerator) of the LM-O
// models, Kinect noise, 5-8 objects each, --distractors primitives that are no targets. Per target
// instance at least --min-visib visible, hypotheses:
//   - the true pose;
//   - --perturbed perturbations of it: half small (a turn of up to 5 degrees about a random axis
//     through the model's origin and a move of up to 0.05 d in a random direction, d the diameter),
//     half large (up to 30 degrees and 0.3 d);
//   - every other model at the instance's pose, its box centre put on the true model's (a wrong
//     object where the true one is).
// Labels, computed independently of the score: correct when ADD-S (evaluate::adds_error, BOP's
// closest-point error) < 0.1 d of the true model, wrong otherwise and for every wrong object. With
// --adds-label add: ADD(-S) instead (ADD for the asymmetric models).
// Reports the ROC AUC (the probability that a random correct pose scores above a random wrong one,
// ties counted half: the Mann-Whitney statistic), the reliability of the score (the share of correct
// poses in each tenth of the score's range) as a PNG, and the time per hypothesis (verify_poses on
// one thread, wall clock, all hypotheses of a frame in one call).
//
// Usage: build/bench/eval_verify_score [--frames 100] [--seed 1] [--distractors 2] [--perturbed 8]
//            [--min-visib 0.1] [--png verify_reliability.png] [--adds-label adds|add]
//            [--min-tolerance-m 0.004] [--tolerance-sigmas 3] [--min-visible-fraction 0.1]
//            [--tolerance-diameter-fraction 0.05] [--threads 1]
// Prints a table, then one JSON line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_stats.hpp"
#include "pose6d/evaluate/plot.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/verify.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"

using namespace pose6d;

namespace {

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, double max_deg, double max_shift_m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Isometry3d out = T;
  // Turned about the model's own origin: R' = R * dR, the translation kept, then moved.
  out.linear() = T.linear() * Eigen::AngleAxisd(u(rng) * max_deg * M_PI / 180.0, random_unit(rng)).toRotationMatrix();
  out.translation() += u(rng) * max_shift_m * random_unit(rng);
  return out;
}

// The Mann-Whitney AUC: P(score of a positive > score of a negative), ties half.
double roc_auc(std::vector<double> positives, std::vector<double> negatives) {
  if (positives.empty() || negatives.empty()) return std::nan("");
  std::sort(negatives.begin(), negatives.end());
  double sum = 0.0;
  for (const double p : positives) {
    const auto lo = std::lower_bound(negatives.begin(), negatives.end(), p);
    const auto hi = std::upper_bound(negatives.begin(), negatives.end(), p);
    sum += static_cast<double>(lo - negatives.begin()) + 0.5 * static_cast<double>(hi - lo);
  }
  return sum / (static_cast<double>(positives.size()) * static_cast<double>(negatives.size()));
}

double arg_double(int& i, int argc, char** argv) {
  if (i + 1 >= argc) {
    std::fprintf(stderr, "eval_verify_score: %s needs a value\n", argv[i]);
    std::exit(2);
  }
  return std::atof(argv[++i]);
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 100, distractors = 2, perturbed_count = 8;
  std::uint64_t seed = 1;
  double min_visib = 0.1;
  std::string png = "verify_reliability.png", label_kind = "adds";
  registration::VerifyParams vp;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames") frames = static_cast<int>(arg_double(i, argc, argv));
    else if (a == "--seed") seed = static_cast<std::uint64_t>(arg_double(i, argc, argv));
    else if (a == "--distractors") distractors = static_cast<int>(arg_double(i, argc, argv));
    else if (a == "--perturbed") perturbed_count = static_cast<int>(arg_double(i, argc, argv));
    else if (a == "--min-visib") min_visib = arg_double(i, argc, argv);
    else if (a == "--min-tolerance-m") vp.min_tolerance_m = arg_double(i, argc, argv);
    else if (a == "--tolerance-diameter-fraction") vp.tolerance_diameter_fraction = arg_double(i, argc, argv);
    else if (a == "--tolerance-sigmas") vp.tolerance_sigmas = arg_double(i, argc, argv);
    else if (a == "--min-visible-fraction") vp.min_visible_fraction = arg_double(i, argc, argv);
    else if (a == "--threads") vp.threads = static_cast<int>(arg_double(i, argc, argv));
    else if (a == "--png" && i + 1 < argc) png = argv[++i];
    else if (a == "--adds-label" && i + 1 < argc) label_kind = argv[++i];
    else {
      std::fprintf(stderr, "eval_verify_score: unknown argument '%s' (see the header of bench/eval_verify_score.cpp)\n", a.c_str());
      return 2;
    }
  }
  const model::ModelDatabase db = model::load_bop_models(std::string(POSE6D_SHARED_DATA) + "/lmo");
  const std::vector<synth::SynthObject> objects = synth::make_synth_objects(db);
  synth::SynthParams sp;
  sp.layout = synth::LayoutKind::clutter;
  sp.sensor.kind = synth::SensorKind::kinect;
  sp.seed = seed;
  sp.render.shade = false;
  sp.write_masks = false;
  sp.clutter.distractors = distractors;
  sp.images_per_scene = 5;
  synth::FrameGenerator generator(objects, sp);
  std::mt19937_64 rng(seed * 7919 + 1);

  std::vector<double> correct_scores, wrong_scores, wrong_pose_scores, wrong_object_scores, true_scores, us_per_hypothesis;
  std::vector<double> all_scores;
  std::vector<std::vector<double>> by_error(16);  // scores of the right object's poses per 0.02 d of ADD-S
  std::vector<int> all_labels;
  synth::SynthFrame f;
  long long hypotheses_total = 0;
  for (int n = 0; n < frames; ++n) {
    generator.make(n / sp.images_per_scene, n % sp.images_per_scene, f, true);
    std::vector<registration::PoseHypothesis> hyps;
    std::vector<int> labels;  // 1 correct, 0 wrong pose, -1 wrong object
    std::vector<int> is_true;
    std::vector<double> rel_error;  // ADD-S / d (1 for a wrong object)
    for (std::size_t k = 0; k < f.gt.size(); ++k) {
      if (f.info[k].visib_fract < min_visib) continue;
      const model::ObjectModel& m = db.at(f.gt[k].obj_id);
      const Eigen::Isometry3d& T = f.gt[k].T_cam_obj;
      hyps.push_back({&m, T, nullptr});
      labels.push_back(1);
      rel_error.push_back(0.0);
      is_true.push_back(1);
      for (int p = 0; p < perturbed_count; ++p) {
        const bool small = p % 2 == 0;
        const Eigen::Isometry3d Tp = perturbed(T, small ? 5.0 : 30.0, (small ? 0.05 : 0.3) * m.diameter_m, rng);
        const double e = label_kind == "add" ? evaluate::add_s_error(Tp, T, m) : evaluate::adds_error(Tp, T, m);
        hyps.push_back({&m, Tp, nullptr});
        labels.push_back(e < 0.1 * m.diameter_m ? 1 : 0);
        rel_error.push_back(e / m.diameter_m);
        is_true.push_back(0);
      }
      const Eigen::Vector3d centre = m.bbox_min + 0.5 * m.bbox_size;
      for (const model::ObjectModel& other : db) {
        if (other.obj_id == m.obj_id) continue;
        Eigen::Isometry3d To = T;
        To.translation() = T * centre - T.linear() * (other.bbox_min + 0.5 * other.bbox_size);
        hyps.push_back({&other, To, nullptr});
        labels.push_back(-1);
        rel_error.push_back(1.0);
        is_true.push_back(0);
      }
    }
    if (hyps.empty()) continue;
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<registration::VerifyResult> results = registration::verify_poses(sp.camera, f.depth, hyps, vp);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    us_per_hypothesis.push_back(us / static_cast<double>(hyps.size()));
    hypotheses_total += static_cast<long long>(hyps.size());
    for (std::size_t h = 0; h < hyps.size(); ++h) {
      const double s = results[h].score;
      all_scores.push_back(s);
      all_labels.push_back(labels[h] == 1 ? 1 : 0);
      if (labels[h] == 1) correct_scores.push_back(s);
      else wrong_scores.push_back(s);
      if (labels[h] == -1) wrong_object_scores.push_back(s);
      if (labels[h] == 0) wrong_pose_scores.push_back(s);
      if (labels[h] >= 0) by_error[std::min(15, static_cast<int>(rel_error[h] / 0.02))].push_back(s);
      if (is_true[h]) true_scores.push_back(s);
    }
  }

  const double auc = roc_auc(correct_scores, wrong_scores);
  const double auc_pose = roc_auc(correct_scores, wrong_pose_scores);
  const double auc_object = roc_auc(correct_scores, wrong_object_scores);

  // Reliability: the share of correct hypotheses per tenth of the score.
  constexpr int kBins = 10;
  std::vector<int> bin_total(kBins, 0), bin_correct(kBins, 0);
  for (std::size_t i = 0; i < all_scores.size(); ++i) {
    const int b = std::min(kBins - 1, static_cast<int>(all_scores[i] * kBins));
    ++bin_total[b];
    bin_correct[b] += all_labels[i];
  }
  evaluate::PlotPanel reliability;
  reliability.title = "Verification score: share of correct poses per score bin";
  reliability.x_label = "score";
  reliability.y_label = "correct (ADD-S < 0.1 d)";
  evaluate::PlotSeries measured{"measured", {}, {}, true}, ideal{"ideal (diagonal)", {0.0, 1.0}, {0.0, 1.0}, false};
  std::printf("| score bin | hypotheses | correct | share correct |\n|---|---|---|---|\n");
  for (int b = 0; b < kBins; ++b) {
    const double share = bin_total[b] > 0 ? static_cast<double>(bin_correct[b]) / bin_total[b] : std::nan("");
    std::printf("| %.1f-%.1f | %d | %d | %.3f |\n", b / 10.0, (b + 1) / 10.0, bin_total[b], bin_correct[b], share);
    if (bin_total[b] > 0) {
      measured.x.push_back((b + 0.5) / kBins);
      measured.y.push_back(share);
    }
  }
  reliability.series = {measured, ideal};
  evaluate::PlotPanel histogram;
  histogram.title = "Score histogram (per 0.05)";
  histogram.x_label = "score";
  histogram.y_label = "share of the class";
  evaluate::PlotSeries hc{"correct", {}, {}, true}, hw{"wrong", {}, {}, false};
  double y_max = 0.0;
  for (int b = 0; b < 20; ++b) {
    const double lo = b * 0.05, hi = (b + 1) * 0.05;
    auto share = [&](const std::vector<double>& v) {
      double c = 0;
      for (double s : v) c += (s >= lo && (s < hi || (b == 19 && s <= 1.0))) ? 1 : 0;
      return v.empty() ? 0.0 : c / v.size();
    };
    hc.x.push_back(lo + 0.025);
    hc.y.push_back(share(correct_scores));
    hw.x.push_back(lo + 0.025);
    hw.y.push_back(share(wrong_scores));
    y_max = std::max({y_max, hc.y.back(), hw.y.back()});
  }
  histogram.y_max = std::min(1.0, y_max * 1.1 + 0.01);
  histogram.series = {hc, hw};
  evaluate::write_plot_png(png, {reliability, histogram});

  const double median_us = bench::median_or_nan(us_per_hypothesis);
  std::printf("\nframes %d (seed %llu, Kinect noise, %d distractor(s)), hypotheses %lld: %zu correct, %zu wrong (%zu wrong objects)\n",
              frames, static_cast<unsigned long long>(seed), distractors, hypotheses_total, correct_scores.size(),
              wrong_scores.size(), wrong_object_scores.size());
  std::printf("ROC AUC correct vs wrong: %.4f (vs wrong poses %.4f, vs wrong objects %.4f)\n", auc, auc_pose, auc_object);
  // The score against the pose error: its quartiles per 0.02 d of ADD-S (or ADD(-S)).
  std::printf("\n| %s / d | poses | score 5 %% | 25 %% | median | 75 %% | 95 %% |\n|---|---|---|---|---|---|---|\n",
              label_kind == "add" ? "ADD(-S)" : "ADD-S");
  for (int b = 0; b < 16; ++b) {
    const std::vector<double>& v = by_error[b];
    if (v.empty()) continue;
    std::printf("| %.2f-%.2f%s | %zu | %.3f | %.3f | %.3f | %.3f | %.3f |\n", b * 0.02, (b + 1) * 0.02, b == 15 ? "+" : "",
                v.size(), bench::quantile_or_nan(v, 0.05), bench::quantile_or_nan(v, 0.25), bench::median_or_nan(v),
                bench::quantile_or_nan(v, 0.75), bench::quantile_or_nan(v, 0.95));
  }
  std::printf("true poses: median score %.3f, 5 %% quantile %.3f\n", bench::median_or_nan(true_scores),
              bench::quantile_or_nan(true_scores, 0.05));
  std::printf("time per hypothesis (one thread, median over frames): %.1f us; reliability curve: %s\n", median_us, png.c_str());
  nlohmann::json j = {{"frames", frames},
                      {"seed", seed},
                      {"distractors", distractors},
                      {"label", label_kind},
                      {"hypotheses", hypotheses_total},
                      {"correct", correct_scores.size()},
                      {"wrong", wrong_scores.size()},
                      {"auc", auc},
                      {"auc_wrong_pose", auc_pose},
                      {"auc_wrong_object", auc_object},
                      {"true_median_score", bench::median_or_nan(true_scores)},
                      {"us_per_hypothesis", median_us}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}
