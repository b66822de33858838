#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/registration/track.hpp"
#include "pose6d/synth/primitives.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
using test::expect_error;

const RegistrationModel& driller() {
  static const RegistrationModel m = make_registration_model(test::lmo_models().at(8));
  return m;
}

// T turned by angle_rad about `axis` through its origin and moved by `shift` (camera frame).
Eigen::Isometry3d moved(const Eigen::Isometry3d& T, double angle_rad, const Eigen::Vector3d& axis,
                        const Eigen::Vector3d& shift) {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix() * T.linear();
  out.translation() += shift;
  return out;
}

// The model at T_cam_obj before the wall (as rendered_kinect), with a 40 x 40 cm board 20 cm in
// front of its origin that hides it wholly.
DepthImage rendered_behind_board(const model::ObjectModel& m, const Eigen::Isometry3d& T_cam_obj, std::uint64_t seed) {
  static const TriangleMesh board = synth::primitive_mesh(synth::make_cuboid(0.40, 0.40, 0.01));
  synth::RenderParams rp;
  rp.shade = false;
  synth::Renderer renderer(rp);
  std::vector<synth::RenderObject> objects(2);
  objects[0].mesh = &m.mesh;
  objects[0].T_cam_obj = T_cam_obj;
  objects[0].closed = m.closed;
  objects[1].mesh = &board;
  objects[1].T_cam_obj = Eigen::Isometry3d(Eigen::Translation3d(T_cam_obj.translation() - Eigen::Vector3d(0, 0, 0.20)));
  synth::SupportPlane wall;
  wall.normal = Eigen::Vector3d::UnitZ();
  wall.offset_m = -(T_cam_obj.translation().z() + 0.25);
  synth::RenderedFrame frame;
  renderer.render(test::lmo_camera(), objects, wall, frame);
  synth::SensorParams sp;
  sp.kind = synth::SensorKind::kinect;
  return synth::simulate_sensor(frame.depth, test::lmo_camera(), sp, seed);
}

// A random walk of the size (up to 2 cm and 5 degrees a frame), rendered with Kinect noise:
// the ICP alone follows it, every frame's pose within 0.1 d by ADD (the evaluate stage's, against
// the rendered truth), no frame re-detected, every score (verification's, recomputed by verify_pose)
// at or above min_score.
TEST(Tracker, FollowsAMovingObjectByIcpAlone) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Isometry3d T = test::random_view(rng);
  Tracker tracker(driller(), T);
  for (int f = 0; f < 15; ++f) {
    if (f > 0) {
      const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      T = moved(T, unit(rng) * 5.0 * M_PI / 180.0, Eigen::Vector3d(g(rng), g(rng), g(rng)), unit(rng) * 0.02 * dir);
    }
    const DepthImage depth = test::rendered_kinect(m, T, 300 + static_cast<std::uint64_t>(f));
    const TrackStep s = tracker.step(depth, test::lmo_camera());
    EXPECT_EQ(s.frame, static_cast<std::size_t>(f));
    EXPECT_LT(evaluate::add_error(s.T_cam_obj, T, m) / m.diameter_m, 0.1) << "frame " << f;
    EXPECT_FALSE(s.redetected) << "frame " << f;
    EXPECT_FALSE(s.lost) << "frame " << f;
    EXPECT_GE(s.score, s.threshold) << "frame " << f;
    EXPECT_TRUE(s.icp.ok());
    // The score is verification's of the reported pose (TrackParams::verify is on by default).
    EXPECT_DOUBLE_EQ(s.score, verify_pose(test::lmo_camera(), depth, m, s.T_cam_obj, tracker.params().verification).score);
    EXPECT_FALSE(s.hidden);
    EXPECT_EQ(s.detect_ms, 0.0);
    EXPECT_GE(s.total_ms, s.icp_ms);
  }
}

// The object jumps 12 cm and 40 degrees between two frames, beyond the ICP's 4 cm basin: the ICP's
// pose scores below min_score, the frame is detected again, and the detection's pose (within 0.1 d)
// is reported and tracked from on the next frame by ICP alone.
TEST(Tracker, FallsBackToDetectionWhenTheObjectJumps) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(12);
  const Eigen::Isometry3d T0 = test::random_view(rng);
  Tracker tracker(driller(), T0);
  const TrackStep first = tracker.step(test::rendered_kinect(m, T0, 1), test::lmo_camera());
  ASSERT_FALSE(first.redetected);
  const Eigen::Isometry3d T1 = moved(T0, 40.0 * M_PI / 180.0, Eigen::Vector3d(1, 2, 0.5), Eigen::Vector3d(0.12, 0, 0));
  const TrackStep jump = tracker.step(test::rendered_kinect(m, T1, 2), test::lmo_camera());
  EXPECT_TRUE(jump.redetected);
  EXPECT_TRUE(jump.from_detection);
  EXPECT_FALSE(jump.lost);
  EXPECT_GT(jump.detect_ms, 0.0);
  EXPECT_LT(evaluate::add_error(jump.T_cam_obj, T1, m) / m.diameter_m, 0.1);
  // The ICP's own attempt, reported beside the detection, did not reach the pose.
  EXPECT_GT(evaluate::add_error(jump.icp.T, T1, m) / m.diameter_m, 0.1);
  const Eigen::Isometry3d T2 = moved(T1, 3.0 * M_PI / 180.0, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0.01, 0));
  const TrackStep after = tracker.step(test::rendered_kinect(m, T2, 3), test::lmo_camera());
  EXPECT_FALSE(after.redetected);
  EXPECT_LT(evaluate::add_error(after.T_cam_obj, T2, m) / m.diameter_m, 0.1);
}

// A frame where a board in front hides the object wholly: the tracked pose is hidden (verification's
// occluded pixels), the frame lost without a detection (which would find only the board and the
// wall), the last good pose kept and reported; when the board is gone the ICP finds the object
// again from there.
TEST(Tracker, AHiddenObjectIsLostAndFoundAgain) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(13);
  const Eigen::Isometry3d T0 = test::random_view(rng);
  Tracker tracker(driller(), T0);
  ASSERT_FALSE(tracker.step(test::rendered_kinect(m, T0, 1), test::lmo_camera()).lost);
  const Eigen::Isometry3d good = tracker.pose();
  const Eigen::Isometry3d T1 = moved(T0, 2.0 * M_PI / 180.0, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.01, 0, 0));
  const TrackStep hidden = tracker.step(rendered_behind_board(m, T1, 2), test::lmo_camera());
  EXPECT_TRUE(hidden.hidden);
  EXPECT_TRUE(hidden.lost);
  EXPECT_FALSE(hidden.redetected);
  EXPECT_TRUE(tracker.lost());
  EXPECT_TRUE(hidden.T_cam_obj.isApprox(good));
  EXPECT_TRUE(tracker.pose().isApprox(good));
  const Eigen::Isometry3d T2 = moved(T1, 2.0 * M_PI / 180.0, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.01, 0, 0));
  const TrackStep back = tracker.step(test::rendered_kinect(m, T2, 3), test::lmo_camera());
  EXPECT_FALSE(back.lost);
  EXPECT_FALSE(back.hidden);
  EXPECT_FALSE(back.redetected);
  EXPECT_LT(evaluate::add_error(back.T_cam_obj, T2, m) / m.diameter_m, 0.1);
}

// Steady motion of 8 cm and 8 degrees a frame, twice the ICP's first pair distance: with the
// constant-velocity prediction every frame once the velocity is learnt is tracked by the ICP
// alone, and every frame within 0.1 d; started from the last pose instead, the ICP falls short and
// frames need the detection.
TEST(Tracker, ConstantVelocityPredictionFollowsSteadyFastMotion) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(14);
  Eigen::Isometry3d T0 = test::random_view(rng);
  T0.translation() = Eigen::Vector3d(-0.22, 0.0, 0.9);
  TrackParams with;
  with.constant_velocity = true;
  Tracker predicted(driller(), T0, with);
  Tracker plain(driller(), T0);
  Eigen::Isometry3d T = T0;
  int plain_redetections = 0;
  for (int f = 0; f < 6; ++f) {
    // The first step is small (the velocity is learnt from it), then 8 cm and 8 degrees each.
    if (f == 1) T = moved(T, 2.0 * M_PI / 180.0, Eigen::Vector3d(0, 1, 0.3), Eigen::Vector3d(0.0125, 0, 0));
    if (f > 1) T = moved(T, 8.0 * M_PI / 180.0, Eigen::Vector3d(0, 1, 0.3), Eigen::Vector3d(0.08, 0, 0));
    const DepthImage depth = test::rendered_kinect(m, T, 400 + static_cast<std::uint64_t>(f));
    const TrackStep p = predicted.step(depth, test::lmo_camera());
    const TrackStep q = plain.step(depth, test::lmo_camera());
    if (f >= 3) {  // frame 2 jumps from the learnt 1.25 cm to 8 cm: its prediction is 6.75 cm short
      EXPECT_FALSE(p.redetected) << "frame " << f;
    }
    EXPECT_LT(evaluate::add_error(p.T_cam_obj, T, m) / m.diameter_m, 0.1) << "frame " << f;
    plain_redetections += q.redetected ? 1 : 0;
  }
  EXPECT_GE(plain_redetections, 2);
}

TEST(Tracker, BadInputIsAClearError) {
  POSE6D_REQUIRE_DATA();
  TrackParams bad;
  bad.min_score = 1.5;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"TrackParams.min_score", "[0, 1]"});
  bad.min_score = 0.5;
  bad.hidden_visible_fraction = -0.1;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"TrackParams.hidden_visible_fraction", "[0, 1]"});
  TrackParams bad_icp;
  bad_icp.icp.min_pairs = 2;
  expect_error<InvalidArgument>([&] { bad_icp.validate(); }, {"IcpParams.min_pairs"});
  expect_error<InvalidArgument>([&] { Tracker(driller(), Eigen::Isometry3d::Identity(), bad_icp); },
                                {"IcpParams.min_pairs"});
  Eigen::Isometry3d skew = Eigen::Isometry3d::Identity();
  skew.linear()(0, 1) = 0.5;
  const TrackParams defaults;
  expect_error<InvalidArgument>([&] { Tracker(driller(), skew, defaults); }, {"T_init", "rigid"});
  RegistrationModel no_table = driller();
  no_table.ppf.reset();
  expect_error<InvalidArgument>([&] { Tracker(no_table, Eigen::Isometry3d::Identity(), defaults); }, {"model 8", "PPF"});

  Tracker tracker(driller(), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.9)));
  expect_error<InvalidArgument>([&] { tracker.step(DepthImage(), test::lmo_camera()); }, {"depth image is empty"});
  expect_error<InvalidArgument>([&] { tracker.step(DepthImage(320, 240), test::lmo_camera()); },
                                {"camera is 640x480", "depth image 320x240"});
}

}  // namespace
