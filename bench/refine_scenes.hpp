#pragma once
// The synthetic frames of the refine stage's benchmarks: an LM-O model rendered by our renderer at a
// known pose in front of a wall, measured by the Kinect sensor model (LM-O's camera), as the
// organised cloud ICP reads. The same scene as tests/refine/test_icp.cpp's.
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "bench_data.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/synth/renderer.hpp"
#include "bench_stats.hpp"
#include "pose6d/synth/sensor.hpp"

namespace pose6d::bench {

// LM-O's Kinect, from the dataset's own camera.json (depth in mm).
inline CameraIntrinsics lmo_camera() {
  static const CameraIntrinsics c = io::read_camera_json(shared_data("lmo/camera.json"));
  return c;
}

// The model at T_cam_obj, a wall 0.25 m behind its origin, Kinect noise with this seed.
inline DepthImage render_kinect(const model::ObjectModel& m, const Eigen::Isometry3d& T_cam_obj, std::uint64_t seed,
                                synth::Renderer& renderer) {
  synth::RenderObject object;
  object.mesh = &m.mesh;
  object.T_cam_obj = T_cam_obj;
  object.closed = m.closed;
  synth::SupportPlane wall;
  wall.normal = Eigen::Vector3d::UnitZ();
  wall.offset_m = -(T_cam_obj.translation().z() + 0.25);
  synth::RenderedFrame frame;
  renderer.render(lmo_camera(), {object}, wall, frame);
  synth::SensorParams sensor;
  sensor.kind = synth::SensorKind::kinect;
  return synth::simulate_sensor(frame.depth, lmo_camera(), sensor, seed);
}

inline Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

inline Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// A random view: any orientation, the origin within 8 cm of (0, 0, 0.9 m).
inline Eigen::Isometry3d random_view(std::mt19937_64& rng) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = random_rotation(rng);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  T.translation() = Eigen::Vector3d(u(rng), u(rng), 0.9 + u(rng));
  return T;
}

// T turned by angle_rad about a random axis through its origin and moved shift_m in a random direction.
inline Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, double angle_rad, double shift_m, std::mt19937_64& rng) {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(angle_rad, random_unit(rng)).toRotationMatrix() * T.linear();
  out.translation() += shift_m * random_unit(rng);
  return out;
}

// One step of the tracking benchmarks' random walk: T turned by an angle uniform in [0, max_deg]
// about a random axis through its origin and moved by a distance uniform in [0, max_cm] in a random
// direction, kept 0.7-1.1 m from the camera and within 15 cm of the optical axis (a move that would
// leave is mirrored back).
inline Eigen::Isometry3d random_walk_step(const Eigen::Isometry3d& T, double max_deg, double max_cm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double angle = unit(rng) * max_deg * M_PI / 180.0;
  const double shift = unit(rng) * max_cm * 0.01;
  Eigen::Isometry3d next = perturbed(T, angle, shift, rng);
  Eigen::Vector3d t = next.translation();
  for (int k = 0; k < 2; ++k) {
    if (std::abs(t(k)) > 0.15) t(k) = 2.0 * std::copysign(0.15, t(k)) - t(k);
  }
  if (t.z() < 0.7) t.z() = 1.4 - t.z();
  if (t.z() > 1.1) t.z() = 2.2 - t.z();
  next.translation() = t;
  return next;
}

}  // namespace pose6d::bench
