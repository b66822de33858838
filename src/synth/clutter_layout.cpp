#include "pose6d/synth/clutter_layout.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "geometry2d.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "random.hpp"

namespace pose6d::synth {

namespace {
constexpr double kMarchStepM = 0.005;   // the inward march's step, metres
constexpr double kContactStepM = 0.0005;  // the bisection stops when the bracket is this narrow
}  // namespace

void ClutterParams::validate() const {
  require_param(objects_min >= 1, "ClutterParams.objects_min", ">= 1", objects_min);
  require_param(objects_max >= objects_min, "ClutterParams.objects_max", ">= objects_min", objects_max);
  require_param(distractors >= 0, "ClutterParams.distractors", ">= 0", distractors);
  require_param(side_probability >= 0.0 && side_probability <= 1.0, "ClutterParams.side_probability", "in [0, 1]",
                side_probability);
  require_param(std::isfinite(gap_m) && gap_m >= 0.0, "ClutterParams.gap_m", "finite and >= 0", gap_m);
  require_param(max_tries >= 1, "ClutterParams.max_tries", ">= 1", max_tries);
  require_param(std::isfinite(distance_min_m) && distance_min_m > 0.0, "ClutterParams.distance_min_m", "finite and > 0",
                distance_min_m);
  require_param(std::isfinite(distance_max_m) && distance_max_m >= distance_min_m, "ClutterParams.distance_max_m",
                "finite and >= distance_min_m", distance_max_m);
  require_param(pitch_min_rad > 0.0 && pitch_min_rad < 0.5 * kPi, "ClutterParams.pitch_min_rad", "in (0, pi/2)",
                pitch_min_rad);
  require_param(pitch_max_rad >= pitch_min_rad && pitch_max_rad < 0.5 * kPi, "ClutterParams.pitch_max_rad",
                "in [pitch_min_rad, pi/2)", pitch_max_rad);
  require_param(std::isfinite(look_at_jitter_m) && look_at_jitter_m >= 0.0, "ClutterParams.look_at_jitter_m",
                "finite and >= 0", look_at_jitter_m);
}

namespace {

std::vector<Eigen::Vector3d> hull_of(const SynthObject& object) {
  if (!object.hull.empty()) return object.hull;
  std::vector<Eigen::Vector3d> points;
  points.reserve(object.model->mesh.vertices.size());
  for (const Eigen::Vector3f& v : object.model->mesh.vertices) points.push_back(v.cast<double>());
  return convex_hull(points, 1e-9).vertices;
}

// The stable pose an object is put down in: the most probable one, or with side_probability one of
// the others by their probabilities.
std::size_t pick_stable_pose(const SynthObject& object, double side_probability, detail::Rng& rng) {
  const std::vector<StablePose>& poses = object.stable_poses;
  if (poses.size() < 2 || rng.uniform() >= side_probability) return 0;
  double rest = 0.0;
  for (std::size_t s = 1; s < poses.size(); ++s) rest += poses[s].probability;
  double u = rng.uniform() * rest;
  std::size_t s = 1;
  while (s + 1 < poses.size() && u >= poses[s].probability) {
    u -= poses[s].probability;
    ++s;
  }
  return s;
}

struct Footprint {
  detail::Polygon outline;
  Eigen::Vector2d at;
  double radius = 0.0;  // of the outline about its origin
};

double outline_radius(const detail::Polygon& outline) {
  double r = 0.0;
  for (const Eigen::Vector2d& p : outline) r = std::max(r, p.norm());
  return r;
}

}  // namespace

ClutterScene make_clutter_scene(const std::vector<SynthObject>& models, const std::vector<SynthObject>& distractor_models,
                                const ClutterParams& params, std::uint64_t seed, int scene_id) {
  params.validate();
  if (models.empty()) throw InvalidArgument("clutter: no models");
  if (params.distractors > 0 && distractor_models.empty()) {
    throw InvalidArgument("clutter: " + std::to_string(params.distractors) + " distractor(s) asked for, no distractor models");
  }
  for (const std::vector<SynthObject>* set : {&models, &distractor_models}) {
    for (const SynthObject& m : *set) {
      if (m.stable_poses.empty()) throw InvalidArgument("clutter: model " + std::to_string(m.obj_id()) + " has no stable pose");
    }
  }
  std::vector<std::vector<Eigen::Vector3d>> hulls, distractor_hulls;
  for (const SynthObject& m : models) hulls.push_back(hull_of(m));
  for (const SynthObject& m : distractor_models) distractor_hulls.push_back(hull_of(m));

  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeClutter, static_cast<std::uint64_t>(scene_id)));
  const int targets = params.objects_min + static_cast<int>(rng.below(static_cast<std::uint64_t>(params.objects_max - params.objects_min + 1)));
  // The order of placement: targets and distractors shuffled together (Fisher-Yates), so that
  // distractors stand inside the group as well as at its rim.
  std::vector<bool> is_target(static_cast<std::size_t>(targets), true);
  is_target.resize(static_cast<std::size_t>(targets + params.distractors), false);
  for (std::size_t i = is_target.size(); i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng.below(i));
    const bool t = is_target[i - 1];
    is_target[i - 1] = is_target[j];
    is_target[j] = t;
  }

  ClutterScene scene;
  std::vector<Footprint> placed;
  std::vector<std::size_t> pool;  // targets: distinct models while they last
  for (const bool target : is_target) {
    std::size_t m = 0;
    if (target) {
      if (pool.empty()) {
        for (std::size_t k = 0; k < models.size(); ++k) pool.push_back(k);
      }
      const std::size_t pick = static_cast<std::size_t>(rng.below(pool.size()));
      m = pool[pick];
      pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(pick));
    } else {
      m = static_cast<std::size_t>(rng.below(distractor_models.size()));
    }
    const SynthObject& object = target ? models[m] : distractor_models[m];
    const std::vector<Eigen::Vector3d>& hull = target ? hulls[m] : distractor_hulls[m];

    bool done = false;
    for (int attempt = 0; attempt < params.max_tries && !done; ++attempt) {
      const std::size_t s = pick_stable_pose(object, params.side_probability, rng);
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(rng.uniform(0.0, 2.0 * kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix() * object.stable_poses[s].R_rest;
      const double theta = rng.uniform(0.0, 2.0 * kPi);
      Footprint f;
      f.outline = detail::footprint(hull, R);
      f.radius = outline_radius(f.outline);
      const auto free_at = [&](double d) {
        const Eigen::Vector2d at = d * Eigen::Vector2d(std::cos(theta), std::sin(theta));
        for (const Footprint& p : placed) {
          if (!detail::separated(f.outline, at, p.outline, p.at, params.gap_m)) return false;
        }
        return true;
      };
      double d_free = 0.0;
      if (!placed.empty()) {
        // From outside the group inwards until the first contact, then the contact by bisection.
        double d = f.radius + params.gap_m + kMarchStepM;
        for (const Footprint& p : placed) d = std::max(d, p.at.norm() + p.radius + f.radius + params.gap_m + kMarchStepM);
        double d_hit = -1.0;
        for (; d > 0.0; d -= kMarchStepM) {
          if (!free_at(d)) {
            d_hit = d;
            break;
          }
          d_free = d;
        }
        if (d_hit < 0.0) continue;  // slipped through the group without touching: another direction
        while (d_free - d_hit > kContactStepM) {
          const double mid = 0.5 * (d_free + d_hit);
          (free_at(mid) ? d_free : d_hit) = mid;
        }
      }
      f.at = d_free * Eigen::Vector2d(std::cos(theta), std::sin(theta));
      double lowest = INFINITY;  // resting on the table: the lowest vertex at z = 0
      for (const Eigen::Vector3f& v : object.model->mesh.vertices) lowest = std::min(lowest, (R * v.cast<double>()).z());
      PlacedObject p;
      p.model = m;
      p.obj_id = object.obj_id();
      p.T_world_obj.linear() = R;
      p.T_world_obj.translation() = Eigen::Vector3d(f.at.x(), f.at.y(), -lowest);
      (target ? scene.objects : scene.distractors).push_back(p);
      placed.push_back(f);
      done = true;
    }
    if (!done) ++scene.left_out;
  }
  return scene;
}

Eigen::Isometry3d sample_clutter_camera(const ClutterScene& scene, const ClutterParams& params, std::uint64_t seed,
                                        int scene_id, int im_id) {
  params.validate();
  // The tabletop layout's camera, aimed at the targets, with the clutter layout's ranges.
  TabletopScene targets;
  targets.objects = scene.objects;
  TabletopParams camera;
  camera.distance_min_m = params.distance_min_m;
  camera.distance_max_m = params.distance_max_m;
  camera.pitch_min_rad = params.pitch_min_rad;
  camera.pitch_max_rad = params.pitch_max_rad;
  camera.look_at_jitter_m = params.look_at_jitter_m;
  return sample_tabletop_camera(targets, camera, seed, scene_id, im_id);
}

}  // namespace pose6d::synth
