#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/registration/register_object.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
using test::expect_error;

// LM-O models rendered at random views (any orientation) in front of a wall with Kinect noise: the
// best pose of the whole-frame search is within 0.1 d (ADD(-S), the evaluate stage's) of the truth.
// (Slow: six full frames, about 18 s; the sanitizer stage leaves it out.)
TEST(RegisterObjectSlow, RenderedLmoModelsAreFoundWithinATenthOfTheDiameter) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(2026);
  for (int obj_id : {5, 8, 9}) {
    const model::ObjectModel& m = test::lmo_models().at(obj_id);
    const RegistrationModel rm = make_registration_model(m);
    for (int view = 0; view < 2; ++view) {
      const Eigen::Isometry3d T = test::random_view(rng);
      const RegistrationScene scene =
          make_registration_scene(test::rendered_kinect(m, T, 100 + static_cast<std::uint64_t>(view)), test::lmo_camera());
      const std::vector<ObjectPose> poses = register_object(rm, scene);
      ASSERT_FALSE(poses.empty()) << "obj " << obj_id << " view " << view;
      const double error = evaluate::add_s_error(poses[0].T_cam_obj, T, m) / m.diameter_m;
      EXPECT_LT(error, 0.1) << "obj " << obj_id << " view " << view;
      EXPECT_GE(poses[0].score, 0.0);
      EXPECT_LE(poses[0].score, 1.0);
      EXPECT_TRUE(poses[0].icp.has_covariance);
    }
  }
}

// The score: on a depth frame by default the depth check's free-space share, the ICP term and the
// votes (score_hypothesis; checked against check_depth's counts here); with RegisterParams::verify,
// verification's score of the same refined pose, exactly what verify_pose gives there (rendered
// driller, Kinect noise).
// Which pose verification puts first is not asserted: on this frame it ranks a pose hidden behind
// the wall first (its few visible pixels agree; docs/benchmarks.md, "Registration"), which is why
// verify is off by default.
TEST(RegisterObject, VerifyScoresTheRefinedPoseByRendering) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(77);
  const model::ObjectModel& m = test::lmo_models().at(8);
  const RegistrationModel rm = make_registration_model(m);
  const Eigen::Isometry3d T = test::random_view(rng);
  const DepthImage depth = test::rendered_kinect(m, T, 5);
  const RegistrationScene scene = make_registration_scene(depth, test::lmo_camera());
  const std::vector<ObjectPose> by_icp = register_object(rm, scene);
  ASSERT_FALSE(by_icp.empty());
  EXPECT_FALSE(by_icp[0].verified);
  ASSERT_TRUE(by_icp[0].depth_checked);
  const DepthCheck counts = check_depth(rm.icp_points, by_icp[0].T_cam_obj, scene);
  EXPECT_EQ(counts.agree, by_icp[0].depth.agree);
  EXPECT_EQ(counts.violation, by_icp[0].depth.violation);
  // The votes term is at most 1: the score is at most free^8 times the ICP term.
  const double icp_term =
      by_icp[0].icp.inlier_fraction * (1.0 - by_icp[0].icp.rms_m / RegisterParams{}.icp.levels.back().max_distance_m);
  const double free = static_cast<double>(counts.agree) / static_cast<double>(counts.agree + counts.violation);
  EXPECT_LE(by_icp[0].score, std::pow(free, 8.0) * icp_term + 1e-12);
  EXPECT_GT(by_icp[0].score, 0.5);
  RegisterParams params;
  params.verify = true;
  const std::vector<ObjectPose> verified = register_object(rm, scene, params);
  ASSERT_FALSE(verified.empty());
  for (const ObjectPose& pose : verified) {
    EXPECT_TRUE(pose.verified);
    const VerifyResult independent = verify_pose(test::lmo_camera(), depth, m, pose.T_cam_obj, params.verification);
    EXPECT_DOUBLE_EQ(pose.score, independent.score);
  }
  // A cloud scene (no depth image) and a point model fall back to the ICP fraction.
  const RegistrationModel points = make_registration_model(8, rm.icp_points, m.diameter_m);
  const std::vector<ObjectPose> fallback = register_object(points, scene, params);
  ASSERT_FALSE(fallback.empty());
  EXPECT_FALSE(fallback[0].verified);
  RegisterParams bad = params;
  bad.verification.tolerance_sigmas = 0.0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"VerifyParams.tolerance_sigmas"});
}

TEST(RegisterObject, BadInputIsAClearError) {
  // A model without faces has no normals to register with.
  model::ObjectModel points_only;
  points_only.obj_id = 3;
  points_only.name = "scan";
  points_only.diameter_m = 0.1;
  expect_error<InvalidArgument>([&] { make_registration_model(points_only); }, {"model 3 (scan)", "no faces"});
  // An empty depth image, a camera of another size.
  expect_error<InvalidArgument>([&] { make_registration_scene(DepthImage{}, CameraIntrinsics{}); }, {"depth image is empty"});
  CameraIntrinsics camera;  // 640 x 480
  expect_error<InvalidArgument>([&] { make_registration_scene(DepthImage(320, 240), camera); }, {"640x480", "320x240"});
  PointCloud no_points;
  expect_error<InvalidArgument>([&] { make_registration_scene(no_points); }, {"no valid point"});
  RegisterParams bad;
  bad.refine_hypotheses = 0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"RegisterParams.refine_hypotheses", ">= 1", "0"});
  bad = {};
  bad.scene_sampling_factor = 0.5;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"RegisterParams.scene_sampling_factor", "[1, 4]", "0.5"});
}

// The ICP term of the score (the whole score with depth_score off): the ICP's inlier fraction times
// (1 - rms / the last level's distance) by default, the fraction alone with score_residual off; the
// same refined poses either way.
TEST(RegisterObject, ScoreWeighsTheInlierFractionByTheResidual) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(19);
  const model::ObjectModel& m = test::lmo_models().at(6);
  const RegistrationModel rm = make_registration_model(m);
  const RegistrationScene scene = make_registration_scene(test::rendered_kinect(m, test::random_view(rng), 9), test::lmo_camera());
  RegisterParams weighted, plain;
  weighted.instances = plain.instances = 100;  // every refined pose
  plain.score_residual = false;
  weighted.depth_score = plain.depth_score = false;
  const std::vector<ObjectPose> a = register_object(rm, scene, weighted);
  const std::vector<ObjectPose> b = register_object(rm, scene, plain);
  ASSERT_FALSE(a.empty());
  const double last_distance = weighted.icp.levels.back().max_distance_m;
  for (const ObjectPose& p : a) {
    ASSERT_GT(p.icp.rms_m, 0.0);
    EXPECT_NEAR(p.score, p.icp.inlier_fraction * (1.0 - p.icp.rms_m / last_distance), 1e-12);
    EXPECT_LT(p.score, p.icp.inlier_fraction);
  }
  for (const ObjectPose& p : b) EXPECT_EQ(p.score, p.icp.inlier_fraction);
}

// A scene sampled coarser than the model (scene_sampling_factor): the PPF scene is the frame's points
// on the larger voxel, fewer of them (counted by make_ppf_scene directly).
TEST(RegisterObject, SceneSamplingFactorCoarsensOnlyTheScene) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(23);
  const model::ObjectModel& m = test::lmo_models().at(8);
  const RegistrationModel rm = make_registration_model(m);
  const RegistrationScene scene = make_registration_scene(test::rendered_kinect(m, test::random_view(rng), 2), test::lmo_camera());
  const double voxel = rm.ppf->params().sampling_rel * rm.diameter_m;
  const std::vector<std::uint8_t>* keep = scene.keep.empty() ? nullptr : &scene.keep;
  RegisterParams coarse;
  coarse.scene_sampling_factor = 2.0;
  RegisterStats fine_stats, coarse_stats;
  register_object(rm, scene, {}, &fine_stats);
  register_object(rm, scene, coarse, &coarse_stats);
  EXPECT_EQ(fine_stats.match.scene_points, make_ppf_scene(scene.normals_cloud, voxel, keep).points.size());
  EXPECT_EQ(coarse_stats.match.scene_points, make_ppf_scene(scene.normals_cloud, 2.0 * voxel, keep).points.size());
  EXPECT_LT(coarse_stats.match.scene_points * 2, fine_stats.match.scene_points);
}

// A depth frame with no measurement: no hypothesis, an empty result (not an exception).
TEST(RegisterObject, FrameWithoutDepthFindsNothing) {
  POSE6D_REQUIRE_DATA();
  const RegistrationModel rm = make_registration_model(test::lmo_models().at(8));
  const RegistrationScene scene = make_registration_scene(DepthImage(640, 480), test::lmo_camera());
  EXPECT_TRUE(register_object(rm, scene).empty());
}

// The real LM-O frame (scene 2, image 3, depth only), the whole frame searched for each object with
// the default parameters. Measured (docs/benchmarks.md): ADD(-S) 0.029 d (can), 0.036 (cat), 0.014
// (driller), 0.043 (duck), 0.038 (holepuncher); asserted with a 0.02 d margin. The eggbox (10) and the
// glue (11) are not found with these parameters (docs/benchmarks.md), and so not asserted.
TEST(RegistrationSlow, RealLmoFrameObjectsWithinATenthOfTheDiameter) {
  POSE6D_REQUIRE_DATA();
  const std::string root = test::shared_data("lmo");
  const auto gt = io::read_scene_gt(root + "/test/000002/scene_gt.json").at(3);
  const RegistrationScene scene =
      make_registration_scene(io::read_depth(root + "/test/000002/depth/000003.png"), test::lmo_camera());
  const std::map<int, double> measured = {{5, 0.029}, {6, 0.036}, {8, 0.014}, {9, 0.043}, {12, 0.038}};
  for (const io::GtPose& g : gt) {
    const auto it = measured.find(g.obj_id);
    if (it == measured.end()) continue;
    const model::ObjectModel& m = test::lmo_models().at(g.obj_id);
    const std::vector<ObjectPose> poses = register_object(make_registration_model(m), scene);
    ASSERT_FALSE(poses.empty()) << "obj " << g.obj_id;
    EXPECT_LT(evaluate::add_s_error(poses[0].T_cam_obj, g.T_cam_obj, m) / m.diameter_m, it->second + 0.02)
        << "obj " << g.obj_id;
  }
}

}  // namespace
