// The world frame from a support plane: exact on made-up planes, and against the exact camera poses of
// synthetic D435 tabletop frames with the plane the locator fits on the rendered depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/estimate/world_frame.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/sensor.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;
using pose6d::test::expect_error;

namespace {

using pose6d::kPi;
constexpr double kDeg = 180.0 / kPi;

Eigen::Matrix3d rot(const Eigen::Vector3d& axis, double a) { return Eigen::AngleAxisd(a, axis).toRotationMatrix(); }

// A camera made level (looking along world +y, x along world x, y down), pitched down by `pitch`
// about its x axis, turned by `roll` about its z axis, at `height` above the plane z = 0, yawed.
Eigen::Isometry3d camera(double height, double pitch, double roll, double yaw) {
  Eigen::Matrix3d level;
  level.col(0) = Eigen::Vector3d::UnitX();
  level.col(1) = -Eigen::Vector3d::UnitZ();
  level.col(2) = Eigen::Vector3d::UnitY();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rot(Eigen::Vector3d::UnitZ(), yaw) * level * rot(Eigen::Vector3d::UnitX(), -pitch) * rot(Eigen::Vector3d::UnitZ(), roll);
  T.translation() = Eigen::Vector3d(0.3, -0.2, height);
  return T;
}

// The truth's own angles, from the pose (not from a plane): the optical axis below the horizontal,
// and the turn of the camera's x axis out of the horizontal about the optical axis.
double true_pitch(const Eigen::Isometry3d& T) { return std::asin(-T.linear()(2, 2)); }
double true_roll(const Eigen::Isometry3d& T) { return std::atan2(-T.linear()(2, 0), -T.linear()(2, 1)); }

}  // namespace

TEST(WorldFrame, ExactOnKnownCameras) {
  for (double pitch : {-0.3, 0.0, 0.4, 1.0, 1.5}) {
    for (double roll : {-0.6, 0.0, 0.25}) {
      const Eigen::Isometry3d T = camera(1.3, pitch, roll, 0.7);
      // The plane z = 0 in the camera frame, with a normal of another length and the wrong sign.
      const Eigen::Vector3d n = T.linear().transpose() * Eigen::Vector3d::UnitZ();
      const CameraOnPlane c = camera_on_plane(-2.0 * n, -2.0 * T.translation().z());
      EXPECT_NEAR(c.height_m, 1.3, 1e-12);
      EXPECT_NEAR(c.pitch_rad, pitch, 1e-9);
      EXPECT_NEAR(c.roll_rad, roll, 1e-9);
      EXPECT_TRUE(is_rotation(c.T_world_cam.linear(), 1e-12));
      // z up along the normal, the camera above the origin, x along the optical axis on the plane.
      EXPECT_TRUE(c.T_world_cam.translation().isApprox(Eigen::Vector3d(0, 0, 1.3), 1e-12));
      const Eigen::Vector3d axis = c.T_world_cam.linear().col(2);
      EXPECT_NEAR(axis.y(), 0.0, 1e-12);
      EXPECT_GT(axis.x(), 0.0);
      // The frame differs from the truth only by a turn about z and a shift in the plane.
      const Eigen::Isometry3d D = T * c.T_world_cam.inverse();
      EXPECT_NEAR(D.linear()(2, 2), 1.0, 1e-12);
      EXPECT_NEAR(D.translation().z(), 0.0, 1e-12);
    }
  }
  // Straight down: forward is the image's up.
  const CameraOnPlane down = camera_on_plane(Eigen::Vector3d(0, 0, -1), 0.8);
  EXPECT_NEAR(down.pitch_rad, kPi / 2, 1e-12);
  EXPECT_EQ(down.roll_rad, 0.0);
  EXPECT_TRUE((down.T_world_cam.linear() * Eigen::Vector3d(0, -1, 0)).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
}

TEST(WorldFrame, BadPlanesAreRefused) {
  expect_error<InvalidArgument>([] { camera_on_plane(Eigen::Vector3d::Zero(), 1.0); }, {"camera_on_plane", "normal", "non-zero"});
  expect_error<InvalidArgument>([] { camera_on_plane(Eigen::Vector3d(0, NAN, 1), 1.0); }, {"normal", "finite"});
  expect_error<InvalidArgument>([] { camera_on_plane(Eigen::Vector3d(0, 0, 1), INFINITY); }, {"offset d", "finite"});
  expect_error<InvalidArgument>([] { camera_on_plane(Eigen::Vector3d(0, 0, 1), 0.0); }, {"camera centre lies on the plane"});
}

// 120 synthetic D435 tabletop frames (5 primitives, distance 0.6-1.1 m, pitch 30-80 degrees), half of
// them with the camera turned about its optical axis by up to +-30 degrees (rendered here, as the
// generator renders its own cameras); the plane from the standard locator's fit. Measured (seed 21):
// height max 0.24 mm, pitch max 0.024 deg, roll max 0.052 deg; the guards are the targets (5 mm,
// 0.3 deg).
TEST(WorldFrame, MatchesSyntheticD435Cameras) {
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(2);
  synth::SynthParams sp;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.seed = 21;
  synth::FrameGenerator generator(models, sp);
  synth::Renderer renderer(sp.render);
  synth::SensorSimulator sensor(sp.sensor);
  PlaneLocator locator(LocateParams::standard());
  synth::SynthFrame frame;
  synth::RenderedFrame rendered;
  DepthImage depth;
  double max_height = 0, max_pitch = 0, max_roll = 0, max_true_roll = 0;
  int frames = 0;
  for (int f = 0; f < 120; ++f) {
    generator.make(f / 4, f % 4, frame, false);
    Eigen::Isometry3d T_world_cam = frame.T_world_cam;
    const DepthImage* measured = &frame.depth;
    if (f % 2 == 1) {  // the same scene seen by the same camera turned about its optical axis
      T_world_cam.linear() = T_world_cam.linear() * rot(Eigen::Vector3d::UnitZ(), (f % 13 - 6) * 5.0 / kDeg);
      const synth::TabletopScene& scene = generator.tabletop_scene(f / 4);
      std::vector<synth::RenderObject> objects;
      for (const synth::PlacedObject& o : scene.objects) {
        synth::RenderObject r;
        r.mesh = &models[o.model].model->mesh;
        r.T_cam_obj = T_world_cam.inverse() * o.T_world_obj;
        r.closed = models[o.model].model->closed;
        objects.push_back(r);
      }
      renderer.render(sp.camera, objects, synth::table_in_camera(T_world_cam), rendered);
      sensor.simulate(rendered.depth, sp.camera, 1000 + static_cast<std::uint64_t>(f), depth);
      measured = &depth;
    }
    const LocateResult r = locator.locate(*measured, sp.camera);
    ASSERT_NE(r.reason, segment::Reason::no_plane_found) << "frame " << f;
    const CameraOnPlane c = camera_on_plane(r.plane.normal.cast<double>(), r.plane.d);
    max_height = std::max(max_height, std::abs(c.height_m - T_world_cam.translation().z()));
    max_pitch = std::max(max_pitch, std::abs(c.pitch_rad - true_pitch(T_world_cam)) * kDeg);
    max_roll = std::max(max_roll, std::abs(c.roll_rad - true_roll(T_world_cam)) * kDeg);
    max_true_roll = std::max(max_true_roll, std::abs(true_roll(T_world_cam)) * kDeg);
    ++frames;
  }
  EXPECT_EQ(frames, 120);
  EXPECT_GT(max_true_roll, 29.0);  // the turned cameras do turn
  EXPECT_LT(max_height * 1e3, 5.0);
  EXPECT_LT(max_pitch, 0.3);
  EXPECT_LT(max_roll, 0.3);
}

// The locator carries that frame itself when no T_world_cam is given (LocateResult::world_frame and
// EstimateResult::world_frame): camera_on_plane of its support plane, every object's T_world_obj =
// T_world_cam * T_cam_obj in it, and the objects' heights in it those of the true world (the table
// top is z = 0 in both). With a given T_world_cam there is no plane frame and T_world_obj is in the
// given one.
TEST(WorldFrame, LocateResultCarriesThePlanesFrame) {
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(2);
  synth::SynthParams sp;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.seed = 33;
  synth::FrameGenerator generator(models, sp);
  PlaneLocator locator(LocateParams::standard());
  LocateEstimator estimator(LocateParams::standard());
  synth::SynthFrame frame;
  int objects = 0;
  for (int f = 0; f < 12; ++f) {
    generator.make(f, 0, frame, false);
    const Eigen::Isometry3d& truth = frame.T_world_cam;
    const LocateResult r = locator.locate(frame.depth, sp.camera);
    ASSERT_TRUE(r.ok()) << "frame " << f << ": " << r.message;
    ASSERT_TRUE(r.world_frame.has_value()) << "frame " << f;
    const CameraOnPlane c = camera_on_plane(r.plane.normal.cast<double>(), r.plane.d);
    EXPECT_TRUE(r.world_frame->T_world_cam.isApprox(c.T_world_cam, 1e-12)) << "frame " << f;
    EXPECT_EQ(r.world_frame->height_m, c.height_m);
    EXPECT_NEAR(r.world_frame->height_m, truth.translation().z(), 0.005) << "frame " << f;
    EXPECT_NEAR(r.world_frame->pitch_rad * kDeg, true_pitch(truth) * kDeg, 0.3) << "frame " << f;
    EXPECT_NEAR(r.world_frame->roll_rad * kDeg, true_roll(truth) * kDeg, 0.3) << "frame " << f;
    for (const LocatedObject& o : r.objects) {
      ASSERT_TRUE(o.T_world_obj.has_value());
      const Eigen::Isometry3d expected = c.T_world_cam * o.T_cam_obj;
      EXPECT_TRUE(o.T_world_obj->isApprox(expected, 1e-12)) << "frame " << f;
      // The box centre's height above the table and its up axis (float poses: 1e-6), against the true world.
      const Eigen::Isometry3d in_truth = truth * o.T_cam_obj;
      EXPECT_NEAR(o.T_world_obj->translation().z(), in_truth.translation().z(), 0.005) << "frame " << f;
      EXPECT_GT(o.T_world_obj->linear().col(2).z(), 1.0 - 1e-6) << "frame " << f;
      ++objects;
    }
    // The estimator interface passes the same frame and poses on.
    Frame input;
    input.depth = frame.depth;
    input.camera = sp.camera;
    const EstimateResult e = estimator.estimate(input);
    ASSERT_TRUE(e.world_frame.has_value());
    EXPECT_TRUE(e.world_frame->T_world_cam.isApprox(c.T_world_cam, 1e-12));
    ASSERT_EQ(e.detections.size(), r.objects.size());
    for (std::size_t k = 0; k < e.detections.size(); ++k) {
      ASSERT_TRUE(e.detections[k].T_world_obj.has_value());
      EXPECT_TRUE(e.detections[k].T_world_obj->isApprox(c.T_world_cam * e.detections[k].T_cam_obj, 1e-12));
    }
    // A given T_world_cam: that frame, no plane frame.
    const LocateResult g = locator.locate(frame.depth, sp.camera, truth);
    EXPECT_FALSE(g.world_frame.has_value());
    for (const LocatedObject& o : g.objects) {
      ASSERT_TRUE(o.T_world_obj.has_value());
      EXPECT_TRUE(o.T_world_obj->isApprox(truth * o.T_cam_obj, 1e-12));
    }
  }
  EXPECT_GT(objects, 24);  // the frames hold objects, so the pose checks ran
}
