// The rotation network on a test split, scored here from the samples' ground truth (not by the
// training code): the mean rotation error modulo the symmetries, per class, for
//   a 6D head (its own rotation, psi's sign included), or
//   an euler head with psi's sign from the truth (the network alone, as training scores it) and,
//   with --sign, from a sign network (what the pointnet method delivers).
// docs/learn.md "The 6D rotation head, measured" has the commands and the figures.
//
//   learn_rotation_heads --rotation DIR [--sign DIR] [--seed 1] [--frames 350]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pose6d/learn/model_folder.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/learn/pose_regressor.hpp"
#include "pose6d/learn/primitive_samples.hpp"

using namespace pose6d::learn;

namespace {

// Mean of `errors` overall and per class, degrees.
void report(const char* what, const std::vector<PrimitiveSample>& samples, const std::vector<double>& errors_deg) {
  const std::vector<std::string> names = primitive_class_names();
  std::vector<double> sum(names.size(), 0), n(names.size(), 0);
  double all = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto c = static_cast<std::size_t>(samples[i].label);
    sum[c] += errors_deg[i];
    n[c] += 1;
    all += errors_deg[i];
  }
  std::printf("%s: %zu samples, mean rotation error %.2f deg;", what, samples.size(),
              all / static_cast<double>(samples.size()));
  for (std::size_t c = 0; c < names.size(); ++c) std::printf(" %s %.1f", names[c].c_str(), n[c] > 0 ? sum[c] / n[c] : NAN);
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The rotation network's mean error modulo the symmetries on a test split of the primitives"};
  std::string rotation_dir, sign_dir;
  std::uint64_t seed = 1;
  int frames = 350;
  app.add_option("--rotation", rotation_dir, "the rotation network's model folder")->required();
  app.add_option("--sign", sign_dir, "a sign network's model folder (an euler head's psi sign from it)");
  app.add_option("--seed", seed, "the training's seed: its test split")->capture_default_str();
  app.add_option("--frames", frames, "frames of the test split")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const PointNetRegressor rotation = PointNetRegressor::load(rotation_dir);
    SampleSourceParams data;
    data.points = rotation.config().points;
    data.seed = seed;
    const SampleSet set = make_primitive_samples(data, Split::test, frames);
    std::vector<ObjectPoints> objects;
    std::vector<int> labels;
    for (const PrimitiveSample& s : set.samples) {
      objects.push_back(s.points);
      labels.push_back(s.label);
    }
    const std::vector<PoseOutput> out = rotation.predict(objects, labels);
    const auto error_deg = [&](std::size_t i, const Eigen::Matrix3d& R) {
      return rotation_error_rad(R, set.samples[i].T_world_obj().linear(), *set.samples[i].model) * 180.0 / M_PI;
    };
    std::vector<double> errors(objects.size());
    if (rotation.config().rotation_head == RotationHead::six_d) {
      for (std::size_t i = 0; i < objects.size(); ++i) errors[i] = error_deg(i, out[i].rotation);
      report("6d head", set.samples, errors);
      return 0;
    }
    for (std::size_t i = 0; i < objects.size(); ++i) {
      const bool positive = euler_target(set.samples[i].T_world_obj()).z() > 0;
      errors[i] = error_deg(i, rotation_from_outputs(out[i].euler_rad, positive));
    }
    report("euler head, psi's sign from the truth", set.samples, errors);
    if (!sign_dir.empty()) {
      const std::vector<PoseOutput> sign = PointNetRegressor::load(sign_dir).predict(objects, labels);
      for (std::size_t i = 0; i < objects.size(); ++i) {
        errors[i] = error_deg(i, rotation_from_outputs(out[i].euler_rad, sign[i].psi_positive >= 0.5));
      }
      report("euler head, psi's sign from the sign network", set.samples, errors);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "learn_rotation_heads: %s\n", e.what());
    return 1;
  }
  return 0;
}
