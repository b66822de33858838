#include "pose6d/synth/scene_layout.hpp"

#include <cmath>
#include <string>

#include "geometry2d.hpp"
#include "placement.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "random.hpp"
#include "require.hpp"

namespace pose6d::synth {

namespace {

using detail::require;

// A range [min, max] of finite values: `max_field` must be finite and >= the (already checked) min.
void require_max(const char* max_field, const char* min_name, double min, double max) {
  if (!(std::isfinite(max) && max >= min)) {
    throw_bad_param(max_field, std::string("finite and >= ") + min_name + " = " + param_value_text(min), param_value_text(max));
  }
}

}  // namespace

void TabletopParams::validate() const {
  require_param(objects >= 1, "TabletopParams.objects", ">= 1", objects);
  require_param(std::isfinite(area_half_extent_m) && area_half_extent_m > 0.0, "TabletopParams.area_half_extent_m",
                "finite and > 0", area_half_extent_m);
  require_param(std::isfinite(min_gap_m) && min_gap_m >= 0.0, "TabletopParams.min_gap_m", "finite and >= 0", min_gap_m);
  require_param(max_tries >= 1, "TabletopParams.max_tries", ">= 1", max_tries);
  require_param(std::isfinite(distance_min_m) && distance_min_m > 0.0, "TabletopParams.distance_min_m", "finite and > 0",
                distance_min_m);
  require_max("TabletopParams.distance_max_m", "distance_min_m", distance_min_m, distance_max_m);
  require_param(pitch_min_rad > 0.0 && pitch_min_rad < 0.5 * kPi, "TabletopParams.pitch_min_rad", "in (0, pi/2)",
                pitch_min_rad);
  require_param(pitch_max_rad < 0.5 * kPi, "TabletopParams.pitch_max_rad", "< pi/2", pitch_max_rad);
  require_max("TabletopParams.pitch_max_rad", "pitch_min_rad", pitch_min_rad, pitch_max_rad);
  require_param(std::isfinite(look_at_jitter_m) && look_at_jitter_m >= 0.0, "TabletopParams.look_at_jitter_m",
                "finite and >= 0", look_at_jitter_m);
}

void SingleParams::validate() const {
  require_param(std::isfinite(x_min_m), "SingleParams.x_min_m", "finite", x_min_m);
  require_max("SingleParams.x_max_m", "x_min_m", x_min_m, x_max_m);
  require_param(std::isfinite(y_min_m), "SingleParams.y_min_m", "finite", y_min_m);
  require_max("SingleParams.y_max_m", "y_min_m", y_min_m, y_max_m);
  require_param(std::isfinite(z_min_m) && z_min_m > 0.0, "SingleParams.z_min_m", "finite and > 0", z_min_m);
  require_max("SingleParams.z_max_m", "z_min_m", z_min_m, z_max_m);
  require_param(max_tries >= 1, "SingleParams.max_tries", ">= 1", max_tries);
}

namespace {



// Shoemake's uniform random rotation (Graphics Gems III, 1992) from three uniforms.
Eigen::Matrix3d uniform_rotation(detail::Rng& rng) {
  const double u1 = rng.uniform(), u2 = rng.uniform(), u3 = rng.uniform();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2.0 * kPi * u3), a * std::sin(2.0 * kPi * u2), a * std::cos(2.0 * kPi * u2),
                             b * std::sin(2.0 * kPi * u3));
  return q.normalized().toRotationMatrix();
}

}  // namespace

TabletopScene make_tabletop_scene(const std::vector<SynthObject>& models, const TabletopParams& params,
                                  std::uint64_t seed, int scene_id) {
  params.validate();
  require(!models.empty(), "tabletop: no models");
  std::vector<std::vector<Eigen::Vector3d>> hulls(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    require(!models[m].stable_poses.empty(), "tabletop: model " + std::to_string(models[m].obj_id()) + " has no stable pose");
    if (!models[m].hull.empty()) {
      hulls[m] = models[m].hull;
      continue;
    }
    std::vector<Eigen::Vector3d> points;
    points.reserve(models[m].model->mesh.vertices.size());
    for (const Eigen::Vector3f& v : models[m].model->mesh.vertices) points.push_back(v.cast<double>());
    hulls[m] = convex_hull(points, 1e-9).vertices;
  }

  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeLayout, static_cast<std::uint64_t>(scene_id)));
  TabletopScene scene;
  detail::PlacementArea area;
  area.half_x_m = area.half_y_m = params.area_half_extent_m;
  area.min_gap_m = params.min_gap_m;
  area.max_tries = params.max_tries;
  scene.left_out = detail::place_resting_objects(models, hulls, params.objects, area, rng, scene.objects);
  return scene;
}

Eigen::Isometry3d sample_tabletop_camera(const TabletopScene& scene, const TabletopParams& params, std::uint64_t seed,
                                         int scene_id, int im_id) {
  params.validate();
  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeCamera, static_cast<std::uint64_t>(scene_id),
                                      static_cast<std::uint64_t>(im_id)));
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  for (const PlacedObject& o : scene.objects) target += o.T_world_obj.translation();
  if (!scene.objects.empty()) target /= static_cast<double>(scene.objects.size());
  // Uniform in the disc: radius sqrt(u) R.
  const double jitter_r = params.look_at_jitter_m * std::sqrt(rng.uniform());
  const double jitter_a = rng.uniform(0.0, 2.0 * kPi);
  target = Eigen::Vector3d(target.x() + jitter_r * std::cos(jitter_a), target.y() + jitter_r * std::sin(jitter_a), 0.0);

  const double distance = rng.uniform(params.distance_min_m, params.distance_max_m);
  const double pitch = rng.uniform(params.pitch_min_rad, params.pitch_max_rad);
  const double azimuth = rng.uniform(0.0, 2.0 * kPi);
  const Eigen::Vector3d centre =
      target + distance * Eigen::Vector3d(std::cos(pitch) * std::cos(azimuth), std::cos(pitch) * std::sin(azimuth), std::sin(pitch));
  const Eigen::Vector3d forward = (target - centre).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = right;
  T.linear().col(1) = down;
  T.linear().col(2) = forward;
  T.translation() = centre;
  return T;
}

SupportPlane table_in_camera(const Eigen::Isometry3d& T_world_cam) {
  SupportPlane plane;
  plane.normal = T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
  plane.offset_m = T_world_cam.translation().z();
  return plane;
}

Eigen::Isometry3d single_top_view_world_from_camera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}

Eigen::Isometry3d sample_single_pose(const SynthObject& object, const CameraIntrinsics& camera, const SingleParams& params,
                                     std::uint64_t seed, int scene_id, int im_id) {
  params.validate();
  camera.validate();
  require(!params.require_in_view || (camera.width > 0 && camera.height > 0),
          "single: require_in_view needs a camera of known size");
  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeSingle, static_cast<std::uint64_t>(scene_id),
                                      static_cast<std::uint64_t>(im_id)));
  for (int attempt = 0; attempt < params.max_tries; ++attempt) {
    Eigen::Matrix3d R;
    if (object.primitive) {
      const EulerRange r = table_c2_rotation_range(object.primitive->kind);
      EulerXYZ e;
      e.phi = rng.uniform(r.phi_min, r.phi_max);
      e.theta = rng.uniform(r.theta_min, r.theta_max);
      e.psi = rng.uniform(r.psi_min, r.psi_max);
      R = rotation_from_euler_xyz(e);
      if (params.top_view) R = single_top_view_world_from_camera().linear() * R;  // Rx(pi) is its own inverse
    } else {
      R = uniform_rotation(rng);
    }
    const Eigen::Vector3d t(rng.uniform(params.x_min_m, params.x_max_m), rng.uniform(params.y_min_m, params.y_max_m),
                            rng.uniform(params.z_min_m, params.z_max_m));
    if (params.require_in_view) {
      const double u = camera.fx * t.x() / t.z() + camera.cx;
      const double v = camera.fy * t.y() / t.z() + camera.cy;
      if (!(u >= 0.0 && u <= camera.width - 1.0 && v >= 0.0 && v <= camera.height - 1.0)) continue;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = t;
    return T;
  }
  throw InvalidArgument("single: no pose with the object in view after " + std::to_string(params.max_tries) +
                        " draws; widen the camera or narrow the X/Y ranges");
}

}  // namespace pose6d::synth
