// The depth check of a pose (depth_check.hpp) and the score made of it (score_hypothesis), on
// constructed depth frames whose expected counts follow from the geometry alone: a flat wall, a wall
// with a nearer occluder, a table with a box on it. The model points are the test's own samples.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "pose6d/core/error.hpp"
#include "pose6d/registration/depth_check.hpp"
#include "pose6d/registration/register_object.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
using test::expect_error;

// 640 x 480, f = 600 px, depth in millimetres.
CameraIntrinsics camera() {
  CameraIntrinsics c;
  c.fx = c.fy = 600.0;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  return c;
}

// The depth image whose pixel (u, v) holds depth_m(u, v) metres (0: no measurement).
DepthImage depth_image(const std::function<double(int, int)>& depth_m) {
  const CameraIntrinsics c = camera();
  DepthImage d(c.width, c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) d.at(u, v) = static_cast<std::uint16_t>(std::lround(1000.0 * depth_m(u, v)));
  return d;
}

// A square patch of side `side_m` in the model's z = 0 plane, n x n points, normals towards -z (at
// the identity rotation they face the camera).
PointCloud patch(double side_m, int n) {
  PointCloud p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      p.x.push_back(static_cast<float>(side_m * ((i + 0.5) / n - 0.5)));
      p.y.push_back(static_cast<float>(side_m * ((j + 0.5) / n - 0.5)));
      p.z.push_back(0.0f);
      p.nx.push_back(0.0f);
      p.ny.push_back(0.0f);
      p.nz.push_back(-1.0f);
    }
  p.width = static_cast<std::uint32_t>(p.x.size());
  return p;
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// The pixel a camera-frame point falls in (rounded as a depth pixel is sampled at its centre).
Eigen::Vector2i pixel(const Eigen::Vector3d& p) {
  const CameraIntrinsics c = camera();
  return {static_cast<int>(std::lround(c.fx * p.x() / p.z() + c.cx)), static_cast<int>(std::lround(c.fy * p.y() / p.z() + c.cy))};
}

// A refined pose with a given ICP report and votes, for score_hypothesis.
ObjectPose refined(const Eigen::Isometry3d& T, double inlier_fraction, double rms_m, double votes) {
  ObjectPose p;
  p.T_cam_obj = T;
  p.icp.status = refine::IcpStatus::converged;
  p.icp.T = T;
  p.icp.inlier_fraction = inlier_fraction;
  p.icp.rms_m = rms_m;
  p.votes = votes;
  return p;
}

// A wall 1 m away: the patch on it agrees everywhere; 10 cm in front of it every point is a
// free-space violation (the wall is measured behind it at every pixel of the window), and the score
// of that pose is 0 where the true one's is the ICP term times the votes term.
TEST(DepthCheck, APoseInFrontOfAMeasuredWallViolatesFreeSpace) {
  const RegistrationScene scene = make_registration_scene(depth_image([](int, int) { return 1.0; }), camera());
  const PointCloud model = patch(0.1, 20);  // 400 points, 10 cm
  const DepthCheck on_wall = check_depth(model, at(0.0, 0.0, 1.0), scene);
  EXPECT_EQ(on_wall.front, 400u);
  EXPECT_EQ(on_wall.agree, 400u);
  EXPECT_EQ(on_wall.violation + on_wall.outline + on_wall.occluded + on_wall.unknown, 0u);
  const DepthCheck in_front = check_depth(model, at(0.0, 0.0, 0.9), scene);
  EXPECT_EQ(in_front.front, 400u);
  EXPECT_EQ(in_front.violation, 400u);
  EXPECT_EQ(in_front.agree, 0u);

  RegistrationModel rm;
  rm.icp_points = model;
  rm.diameter_m = 0.1 * std::sqrt(2.0);
  const RegisterParams params;
  PoseVerifier verifier;
  ObjectPose right = refined(at(0.0, 0.0, 1.0), 0.9, 0.001, 50.0);
  ObjectPose wrong = refined(at(0.0, 0.0, 0.9), 0.9, 0.001, 100.0);
  score_hypothesis(rm, scene, params, verifier, right, 100.0);
  score_hypothesis(rm, scene, params, verifier, wrong, 100.0);
  EXPECT_TRUE(right.depth_checked);
  // free = 400 / 400; icp = 0.9 (1 - 1 mm / 1 cm); votes = 50 / 100.
  EXPECT_NEAR(right.score, 0.9 * 0.9 * std::sqrt(0.5), 1e-12);
  EXPECT_EQ(wrong.score, 0.0);
  EXPECT_GT(right.score, wrong.score);
  // Without the depth check (or for a cloud scene) the score is the ICP term alone.
  RegisterParams icp_only;
  icp_only.depth_score = false;
  score_hypothesis(rm, scene, icp_only, verifier, wrong, 100.0);
  EXPECT_FALSE(wrong.depth_checked);
  EXPECT_NEAR(wrong.score, 0.9 * 0.9, 1e-12);
}

// A nearer surface (a box face 0.8 m away over the image's left of column 320) hides the left part
// of the patch lying on the 1 m wall: those points are occluded, not violations, and the free-space
// share stays 1. A patch at 0.9 m, 10 cm before the wall, is hidden there too and violates free space
// only where the wall is seen.
TEST(DepthCheck, AnOccludedPartIsNotCountedAgainstThePose) {
  const auto depth_m = [](int u, int) { return u < 320 ? 0.8 : 1.0; };
  const RegistrationScene scene = make_registration_scene(depth_image(depth_m), camera());
  const PointCloud model = patch(0.1, 20);
  for (const double z : {1.0, 0.9}) {
    const Eigen::Isometry3d T = at(0.0, 0.0, z);
    std::size_t hidden = 0;
    for (std::size_t i = 0; i < model.size(); ++i)
      hidden += pixel(T * Eigen::Vector3d(model.x[i], model.y[i], model.z[i])).x() < 320 ? 1 : 0;
    ASSERT_GT(hidden, 100u);
    ASSERT_LT(hidden, 300u);
    const DepthCheck c = check_depth(model, T, scene);
    EXPECT_EQ(c.front, 400u);
    EXPECT_EQ(c.occluded, hidden);
    if (z == 1.0) {
      EXPECT_EQ(c.agree, 400u - hidden);
      EXPECT_EQ(c.violation + c.outline, 0u);
    } else {
      // Beside the occluder's edge (2 px) the window sees the 0.8 m face: outline points, not violations.
      std::size_t near_edge = 0;
      for (std::size_t i = 0; i < model.size(); ++i) {
        const int u = pixel(T * Eigen::Vector3d(model.x[i], model.y[i], model.z[i])).x();
        near_edge += u >= 320 && u <= 321 ? 1 : 0;
      }
      EXPECT_EQ(c.agree, 0u);
      EXPECT_EQ(c.outline, near_edge);
      EXPECT_EQ(c.violation, 400u - hidden - near_edge);
    }
  }
  // The score of the half-hidden true pose equals that of the same pose on the bare wall.
  RegistrationModel rm;
  rm.icp_points = model;
  rm.diameter_m = 0.14;
  PoseVerifier verifier;
  const RegistrationScene bare = make_registration_scene(depth_image([](int, int) { return 1.0; }), camera());
  ObjectPose hidden_pose = refined(at(0.0, 0.0, 1.0), 0.8, 0.002, 10.0);
  ObjectPose bare_pose = hidden_pose;
  score_hypothesis(rm, scene, RegisterParams{}, verifier, hidden_pose, 10.0);
  score_hypothesis(rm, bare, RegisterParams{}, verifier, bare_pose, 10.0);
  EXPECT_NEAR(hidden_pose.score, 0.8 * 0.8, 1e-12);
  EXPECT_EQ(hidden_pose.score, bare_pose.score);
}

// The surface points of an axis-aligned box of half sizes h centred at the model origin, with
// outward normals: a grid of n x n on each face.
PointCloud box_points(const Eigen::Vector3d& h, int n) {
  PointCloud p;
  for (int axis = 0; axis < 3; ++axis)
    for (const double sign : {-1.0, 1.0})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          Eigen::Vector3d q, normal = Eigen::Vector3d::Zero();
          const int a = (axis + 1) % 3, b = (axis + 2) % 3;
          q[axis] = sign * h[axis];
          q[a] = h[a] * (2.0 * (i + 0.5) / n - 1.0);
          q[b] = h[b] * (2.0 * (j + 0.5) / n - 1.0);
          normal[axis] = sign;
          p.x.push_back(static_cast<float>(q.x()));
          p.y.push_back(static_cast<float>(q.y()));
          p.z.push_back(static_cast<float>(q.z()));
          p.nx.push_back(static_cast<float>(normal.x()));
          p.ny.push_back(static_cast<float>(normal.y()));
          p.nz.push_back(static_cast<float>(normal.z()));
        }
  p.width = static_cast<std::uint32_t>(p.x.size());
  return p;
}

// The camera looks straight down at a table 1 m away, a 6 x 6 x 5 cm box standing on it under the
// optical axis (the depth ray-cast here: the box's top at 0.95 m, its sides, then the table). The
// box's true pose agrees (only its top face, 144 points, faces the camera); the same box lying on the
// empty table 15 cm aside stands out of the table everywhere but its lowest 5 mm: its top face and
// the side facing the optical axis (144 points each) violate free space but for the side's lowest
// row (12 points, 2.1 mm above the table; the next is 6.3 mm up, beyond the 5 mm tolerance), and it
// scores below the true pose with the same ICP report and votes.
TEST(DepthCheck, AWrongPoseLyingOnTheTableScoresBelowTheTrueOne) {
  const Eigen::Vector3d h(0.03, 0.03, 0.025);
  const Eigen::Vector3d centre(0.0, 0.0, 0.975);
  const CameraIntrinsics c = camera();
  const auto depth_m = [&](int u, int v) {
    const Eigen::Vector3d d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
    // The ray's entry into the box (slabs), else the table.
    double t0 = 0.0, t1 = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double lo = (centre[k] - h[k]) / d[k], hi = (centre[k] + h[k]) / d[k];
      t0 = std::max(t0, std::min(lo, hi));
      t1 = std::min(t1, std::max(lo, hi));
    }
    return t0 <= t1 ? t0 * d.z() : 1.0;
  };
  const RegistrationScene scene = make_registration_scene(depth_image(depth_m), camera());
  const PointCloud model = box_points(h, 12);  // 864 points, 144 a face
  const DepthCheck right = check_depth(model, at(centre.x(), centre.y(), centre.z()), scene);
  const DepthCheck lying = check_depth(model, at(0.15, 0.0, centre.z()), scene);
  EXPECT_EQ(right.front, 144u);
  EXPECT_EQ(right.agree, 144u);
  EXPECT_EQ(right.violation, 0u);
  EXPECT_EQ(lying.front, 288u);
  EXPECT_EQ(lying.agree, 12u);
  EXPECT_EQ(lying.violation, 276u);

  RegistrationModel rm;
  rm.icp_points = model;
  rm.diameter_m = 2.0 * h.norm();
  PoseVerifier verifier;
  ObjectPose right_pose = refined(at(centre.x(), centre.y(), centre.z()), 0.95, 0.001, 80.0);
  ObjectPose lying_pose = refined(at(0.15, 0.0, centre.z()), 0.95, 0.001, 80.0);
  score_hypothesis(rm, scene, RegisterParams{}, verifier, right_pose, 80.0);
  score_hypothesis(rm, scene, RegisterParams{}, verifier, lying_pose, 80.0);
  const double free_right = static_cast<double>(right.agree) / static_cast<double>(right.agree + right.violation);
  EXPECT_NEAR(right_pose.score, std::pow(free_right, 8.0) * 0.95 * 0.9, 1e-12);
  EXPECT_LT(lying_pose.score, 0.01 * right_pose.score);
}

TEST(DepthCheck, BadInputIsAClearError) {
  DepthCheckParams bad;
  bad.outline_window_px = 9;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"DepthCheckParams.outline_window_px", "[0, 8]", "9"});
  bad = {};
  bad.min_tolerance_m = -1.0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"DepthCheckParams.min_tolerance_m", ">= 0"});
  RegisterParams params;
  params.free_space_power = -1.0;
  expect_error<InvalidArgument>([&] { params.validate(); }, {"RegisterParams.free_space_power", ">= 0"});
  // A cloud scene has no depth to check against; points without normals cannot face the camera.
  PointCloud cloud = patch(0.1, 10);
  cloud.nx.clear();
  cloud.ny.clear();
  cloud.nz.clear();
  const RegistrationScene cloud_scene = make_registration_scene(cloud);
  expect_error<InvalidArgument>([&] { check_depth(patch(0.1, 4), Eigen::Isometry3d::Identity(), cloud_scene); },
                                {"check_depth", "not a depth frame"});
  const RegistrationScene wall = make_registration_scene(depth_image([](int, int) { return 1.0; }), camera());
  expect_error<InvalidArgument>([&] { check_depth(cloud, at(0.0, 0.0, 1.0), wall); }, {"check_depth", "no normals"});
}

}  // namespace
