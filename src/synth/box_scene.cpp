#include "pose6d/synth/box_scene.hpp"

#include <cmath>
#include <limits>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::synth {

namespace {

// Camera looking at `target` from `eye`, world z up, OpenCV axes (x right, y down, z forward).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight down: any x will do
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

// Ray-box intersection by slabs in the box frame; returns the entry distance or +inf.
double hit_box(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const Eigen::Vector3d& lo,
               const Eigen::Vector3d& hi) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-15) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t0 = (lo[a] - origin[a]) / dir[a];
    double t1 = (hi[a] - origin[a]) / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  return (t_near <= t_far && t_near > 0) ? t_near : std::numeric_limits<double>::infinity();
}

}  // namespace

void BoxSceneParams::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  require_param(positive(length_m), "BoxSceneParams.length_m", "finite and > 0", length_m);
  require_param(positive(width_m), "BoxSceneParams.width_m", "finite and > 0", width_m);
  require_param(positive(height_m), "BoxSceneParams.height_m", "finite and > 0", height_m);
  require_param(std::isfinite(box_x_m), "BoxSceneParams.box_x_m", "finite", box_x_m);
  require_param(std::isfinite(box_y_m), "BoxSceneParams.box_y_m", "finite", box_y_m);
  require_param(std::isfinite(box_yaw_rad), "BoxSceneParams.box_yaw_rad", "finite", box_yaw_rad);
  require_param(positive(camera_distance_m), "BoxSceneParams.camera_distance_m", "finite and > 0", camera_distance_m);
  require_param(camera_pitch_rad > 0 && camera_pitch_rad <= M_PI / 2, "BoxSceneParams.camera_pitch_rad", "in (0, pi/2]",
                camera_pitch_rad);
  require_param(std::isfinite(camera_azimuth_rad), "BoxSceneParams.camera_azimuth_rad", "finite", camera_azimuth_rad);
  camera.validate();
}

BoxScene make_box_scene(const BoxSceneParams& p) {
  p.validate();
  const int w = p.camera.width > 0 ? p.camera.width : 640;
  const int h = p.camera.height > 0 ? p.camera.height : 480;

  BoxScene scene;
  scene.T_world_box = Eigen::Isometry3d::Identity();
  scene.T_world_box.linear() = Eigen::AngleAxisd(p.box_yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  scene.T_world_box.translation() = Eigen::Vector3d(p.box_x_m, p.box_y_m, 0.0);
  // Aim at the middle of the box so that it sits near the image centre.
  const Eigen::Vector3d target(p.box_x_m, p.box_y_m, p.height_m / 2);
  const Eigen::Vector3d eye =
      target + p.camera_distance_m * Eigen::Vector3d(std::cos(p.camera_pitch_rad) * std::cos(p.camera_azimuth_rad),
                                                     std::cos(p.camera_pitch_rad) * std::sin(p.camera_azimuth_rad),
                                                     std::sin(p.camera_pitch_rad));
  scene.T_world_cam = look_at(eye, target);
  scene.T_cam_box = scene.T_world_cam.inverse() * scene.T_world_box;

  const Eigen::Isometry3d T_box_cam = scene.T_cam_box.inverse();
  const Eigen::Vector3d lo(-p.length_m / 2, -p.width_m / 2, 0.0);
  const Eigen::Vector3d hi(p.length_m / 2, p.width_m / 2, p.height_m);
  const double units_per_metre = 1.0 / p.camera.metres_per_unit();

  scene.depth = DepthImage(w, h, 1, 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // A ray with z = 1 in the camera frame: its parameter t is the z-depth of the hit.
      const Eigen::Vector3d d_cam((u - p.camera.cx) / p.camera.fx, (v - p.camera.cy) / p.camera.fy, 1.0);
      const Eigen::Vector3d d_world = scene.T_world_cam.linear() * d_cam;
      const double t_floor = d_world.z() < -1e-12 ? -eye.z() / d_world.z() : std::numeric_limits<double>::infinity();
      const double t_box = hit_box(T_box_cam.translation(), T_box_cam.linear() * d_cam, lo, hi);
      const double t = std::min(t_floor, t_box);
      if (!std::isfinite(t)) continue;
      const double raw = std::round(t * units_per_metre);
      if (raw < 1 || raw > 65535) continue;
      scene.depth.at(u, v) = static_cast<std::uint16_t>(raw);
      (t_box <= t_floor ? scene.box_pixels : scene.floor_pixels)++;
    }
  }
  return scene;
}

}  // namespace pose6d::synth
