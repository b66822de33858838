#pragma once
// Shared inputs of the registration tests: the LM-O models and camera, and an LM-O model rendered
// by our renderer at a known pose in front of a wall with Kinect noise (as tests/refine does).
#include <Eigen/Geometry>
#include <random>

#include "pose6d/io/camera_json.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/sensor.hpp"
#include "test_support.hpp"

namespace pose6d::test {

// Call after POSE6D_REQUIRE_DATA().
inline const model::ModelDatabase& lmo_models() {
  static const model::ModelDatabase db = model::load_bop_models(shared_data("lmo"));
  return db;
}

inline CameraIntrinsics lmo_camera() {
  static const CameraIntrinsics c = io::read_camera_json(shared_data("lmo/camera.json"));
  return c;
}

// The model at T_cam_obj, a wall 0.25 m behind its origin, LM-O's Kinect with its noise (seeded).
inline DepthImage rendered_kinect(const model::ObjectModel& m, const Eigen::Isometry3d& T_cam_obj, std::uint64_t seed) {
  synth::RenderParams rp;
  rp.shade = false;
  synth::Renderer renderer(rp);
  synth::RenderObject object;
  object.mesh = &m.mesh;
  object.T_cam_obj = T_cam_obj;
  object.closed = m.closed;
  synth::SupportPlane wall;
  wall.normal = Eigen::Vector3d::UnitZ();
  wall.offset_m = -(T_cam_obj.translation().z() + 0.25);
  synth::RenderedFrame frame;
  renderer.render(lmo_camera(), {object}, wall, frame);
  synth::SensorParams sp;
  sp.kind = synth::SensorKind::kinect;
  return synth::simulate_sensor(frame.depth, lmo_camera(), sp, seed);
}

// Any orientation (a normalised 4D Gaussian quaternion), the origin within 8 cm of (0, 0, 0.9 m).
inline Eigen::Isometry3d random_view(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  T.translation() = Eigen::Vector3d(u(rng), u(rng), 0.9 + u(rng));
  return T;
}

}  // namespace pose6d::test
