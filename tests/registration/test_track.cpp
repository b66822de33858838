#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/registration/track.hpp"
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

// A random walk of the size (up to 2 cm and 5 degrees a frame), rendered with Kinect noise:
// the ICP alone follows it, every frame's pose within 0.1 d by ADD (the evaluate stage's, against
// the rendered truth), no frame re-detected, every score at or above min_score.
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
    const TrackStep s = tracker.step(test::rendered_kinect(m, T, 300 + static_cast<std::uint64_t>(f)), test::lmo_camera());
    EXPECT_EQ(s.frame, static_cast<std::size_t>(f));
    EXPECT_LT(evaluate::add_error(s.T_cam_obj, T, m) / m.diameter_m, 0.1) << "frame " << f;
    EXPECT_FALSE(s.redetected) << "frame " << f;
    EXPECT_FALSE(s.lost) << "frame " << f;
    EXPECT_GE(s.score, tracker.params().min_score) << "frame " << f;
    EXPECT_TRUE(s.icp.ok());
    EXPECT_DOUBLE_EQ(s.score, s.icp.inlier_fraction);  // the ICP's fraction: verify is off by default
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

// A frame without the object (only the wall): nothing scores min_score, the frame is lost, and the
// track keeps its last good pose, from which the ICP finds the object again when it reappears.
TEST(Tracker, AHiddenObjectIsLostAndFoundAgain) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(13);
  const Eigen::Isometry3d T0 = test::random_view(rng);
  Tracker tracker(driller(), T0);
  ASSERT_FALSE(tracker.step(test::rendered_kinect(m, T0, 1), test::lmo_camera()).lost);
  const Eigen::Isometry3d good = tracker.pose();
  // The object moved out of the image (20 m to the side): the wall is all that is left.
  const Eigen::Isometry3d away = moved(T0, 0.0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d(20.0, 0, 0));
  DepthImage wall = test::rendered_kinect(m, away, 2);
  const TrackStep hidden = tracker.step(wall, test::lmo_camera());
  EXPECT_TRUE(hidden.redetected);
  EXPECT_TRUE(hidden.lost);
  EXPECT_TRUE(tracker.lost());
  EXPECT_LT(hidden.score, tracker.params().min_score);
  EXPECT_TRUE(tracker.pose().isApprox(good));
  const Eigen::Isometry3d T1 = moved(T0, 2.0 * M_PI / 180.0, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0.01, 0, 0));
  const TrackStep back = tracker.step(test::rendered_kinect(m, T1, 3), test::lmo_camera());
  EXPECT_FALSE(back.lost);
  EXPECT_FALSE(back.redetected);
  EXPECT_LT(evaluate::add_error(back.T_cam_obj, T1, m) / m.diameter_m, 0.1);
}

// Steady motion of 8 cm and 8 degrees a frame, twice the ICP's first pair distance: with the
// constant-velocity prediction every frame is tracked by the ICP alone within 0.1 d; started from
// the last pose instead, the ICP falls short and frames need the detection.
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
    if (f >= 2) {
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
  bad = {};
  bad.icp.min_pairs = 2;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"IcpParams.min_pairs"});
  expect_error<InvalidArgument>([&] { Tracker(driller(), Eigen::Isometry3d::Identity(), bad); }, {"IcpParams.min_pairs"});
  Eigen::Isometry3d skew = Eigen::Isometry3d::Identity();
  skew.linear()(0, 1) = 0.5;
  expect_error<InvalidArgument>([&] { Tracker(driller(), skew); }, {"T_init", "rigid"});
  RegistrationModel no_table = driller();
  no_table.ppf.reset();
  expect_error<InvalidArgument>([&] { Tracker(no_table, Eigen::Isometry3d::Identity()); }, {"model 8", "PPF"});

  Tracker tracker(driller(), Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.9)));
  expect_error<InvalidArgument>([&] { tracker.step(DepthImage(), test::lmo_camera()); }, {"depth image is empty"});
  expect_error<InvalidArgument>([&] { tracker.step(DepthImage(320, 240), test::lmo_camera()); },
                                {"camera is 640x480", "depth image 320x240"});
}

}  // namespace
