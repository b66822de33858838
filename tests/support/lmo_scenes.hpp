#pragma once
// LM-O inputs shared by the refine and registration tests: the models and the Kinect camera of
// ../shared/data/lmo (loaded once per test program), seeded random views, and a model rendered by
// our renderer at a known pose in front of a wall, measured by a sensor model. Call the loaders
// after POSE6D_REQUIRE_DATA().
#include <Eigen/Geometry>
#include <cstdint>
#include <random>

#include "pose6d/io/camera_json.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/sensor.hpp"
#include "test_support.hpp"

namespace pose6d::test {

// The LM-O models (models/ meshes, models_eval eval points, 2048 surface samples each).
inline const model::ModelDatabase& lmo_models() {
  static const model::ModelDatabase db = model::load_bop_models(shared_data("lmo"));
  return db;
}

// LM-O's Kinect, from the dataset's own camera.json (depth in mm).
inline CameraIntrinsics lmo_camera() {
  static const CameraIntrinsics c = io::read_camera_json(shared_data("lmo/camera.json"));
  return c;
}

// A rotation uniform on SO(3) (a normalised 4D Gaussian quaternion).
inline Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

// Any orientation, the origin within 8 cm of (0, 0, 0.9 m).
inline Eigen::Isometry3d random_view(std::mt19937_64& rng) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = random_rotation(rng);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  T.translation() = Eigen::Vector3d(u(rng), u(rng), 0.9 + u(rng));
  return T;
}

// The model at T_cam_obj, a wall 0.25 m behind its origin (so that the silhouette has a background
// to be confused with), through LM-O's camera and `sensor` (seeded; exact gives the render itself).
inline DepthImage rendered_depth(const model::ObjectModel& m, const Eigen::Isometry3d& T_cam_obj,
                                 synth::SensorKind sensor, std::uint64_t seed) {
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
  sp.kind = sensor;
  return synth::simulate_sensor(frame.depth, lmo_camera(), sp, seed);
}

}  // namespace pose6d::test
