// RGB hypotheses ([MixedDL]): SIFT keypoints of a coloured model's rendered views lie on its surface;
// on a rendered colour frame at a known pose, SIFT alone (matching, RANSAC, ICP) recovers the pose;
// the keypoints' disk cache round trip, a damaged or stale file rebuilt; bad input named.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/register_method.hpp"
#include "pose6d/registration/register_frame.hpp"
#include "pose6d/registration/sift.hpp"
#include "pose6d/registration/sift_cache.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;


// An LM-O model rendered in colour (its vertex colours unshaded, as make_sift_model draws its views)
// and exact depth at T before a flat grey wall.
struct SiftTestFrame {
  ColorImage color;
  DepthImage depth;
};
SiftTestFrame sift_test_render(const model::ObjectModel& m, const Eigen::Isometry3d& T) {
  synth::RenderParams rp;
  rp.ambient = 1.0;
  synth::Renderer renderer(rp);
  synth::RenderObject object;
  object.mesh = &m.mesh;
  object.T_cam_obj = T;
  object.closed = m.closed;
  synth::SupportPlane wall;
  wall.normal = Eigen::Vector3d::UnitZ();
  wall.offset_m = -(T.translation().z() + 0.25);
  synth::RenderedFrame frame;
  const CameraIntrinsics camera = test::lmo_camera();
  renderer.render(camera, {object}, wall, frame);
  SiftTestFrame out;
  out.color = frame.color;
  out.depth = DepthImage(camera.width, camera.height);
  for (std::size_t i = 0; i < frame.depth.data.size(); ++i)
    out.depth.data[i] = static_cast<std::uint16_t>(std::lround(frame.depth.data[i] * 1000.0 / camera.depth_scale));
  return out;
}

double sift_test_rotation_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180.0 / M_PI;
}

SiftModelParams sift_test_params(int views) {
  SiftModelParams p;
  p.views = views;
  return p;
}

TEST(Sift, ModelKeypointsLieOnTheModelSurface) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);  // the driller: colour edges on its body
  const SiftModel s = make_sift_model(m, sift_test_params(6));
  ASSERT_GT(s.features.size(), 100u);
  ASSERT_EQ(s.features.descriptors.size(), s.features.size() * kSiftDescriptorLength);
  ASSERT_EQ(s.features.views.size(), s.features.size());
  // Every 5th keypoint against every face of the mesh (brute force, not the renderer).
  std::vector<double> d;
  for (std::size_t i = 0; i < s.features.size(); i += 5) d.push_back(test::distance_to_mesh(m.mesh, s.features.points[i].cast<double>()));
  std::sort(d.begin(), d.end());
  EXPECT_LT(d[d.size() / 2], 1e-5) << "median distance to the mesh, m";
  EXPECT_LT(d.back(), 1e-4) << "largest distance to the mesh, m";
  // And each view saw its own side: the keypoint faces view k's camera (it is in front of the origin).
  for (std::size_t i = 0; i < s.features.size(); i += 5) {
    const Eigen::Isometry3d T = sift_view_pose(s.features.views[i], s.views, sift_test_params(6).distance_m);
    EXPECT_GT((T * s.features.points[i].cast<double>()).z(), 0.0);
  }
}

TEST(Sift, ViewsAreSpreadOverTheSphereAndLookAtTheOrigin) {
  const int n = 42;
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < n; ++k) {
    const Eigen::Isometry3d T = sift_view_pose(k, n, 0.9);
    EXPECT_NEAR(T.translation().z(), 0.9, 1e-12);  // the origin straight ahead
    EXPECT_NEAR(T.translation().head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(T.linear().determinant() - 1.0), 0.0, 1e-12);
    centres.push_back(T.inverse().translation() / 0.9);
  }
  // Every direction of the sphere has a view within 25 degrees (the lattice's spacing is ~32).
  std::mt19937_64 rng(3);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d dir = test::random_rotation(rng).col(0);
    double best = 180.0;
    for (const Eigen::Vector3d& c : centres) best = std::min(best, std::acos(std::clamp(dir.dot(c), -1.0, 1.0)) * 180.0 / M_PI);
    EXPECT_LT(best, 25.0);
  }
}

// The pose of a rendered LM-O model from colour alone: SIFT on the frame, matched to the model's
// keypoints from 42 rendered views, RANSAC, then ICP; the frames' poses are random, none of the
// views'. The can (obj 5): the LM-O models are nearly texture-less, and its label is the most
// SIFT finds (the driller was found in 1 of 6 such frames).
TEST(Sift, RecoversARenderedPoseFromColourAlone) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(5);
  RegistrationModel rm = make_registration_model(m);
  rm.sift = std::make_shared<const SiftModel>(make_sift_model(m));
  std::mt19937_64 rng(21);
  int found = 0;
  const int trials = 6;
  for (int t = 0; t < trials; ++t) {
    const Eigen::Isometry3d T = test::random_view(rng);
    const SiftTestFrame f = sift_test_render(m, T);
    RegistrationScene scene = make_registration_scene(f.depth, test::lmo_camera());
    add_frame_sift(scene, f.color);
    ASSERT_TRUE(scene.sift);
    RegisterParams params;
    params.hypotheses = HypothesisSource::sift;
    RegisterStats stats;
    const std::vector<ObjectPose> poses = register_object(rm, scene, params, &stats);
    EXPECT_EQ(stats.hypotheses, 0u);  // no point-pair hypotheses
    if (poses.empty()) continue;
    EXPECT_EQ(poses.front().source, HypothesisSource::sift);
    const double dt = (poses.front().T_cam_obj.translation() - T.translation()).norm();
    const double dr = sift_test_rotation_deg(poses.front().T_cam_obj, T);
    SCOPED_TRACE("trial " + std::to_string(t) + ": " + std::to_string(dt * 1e3) + " mm, " + std::to_string(dr) + " deg, " +
                 std::to_string(stats.sift.matches) + " matches");
    if (dt < 0.005 && dr < 2.0) ++found;
  }
  // Stated tolerance: 5 mm and 2 degrees, in at least 5 of the 6 frames.
  std::printf("SIFT alone on %d rendered frames of the can: %d within 5 mm and 2 degrees\n", trials, found);
  EXPECT_GE(found, 5);
}

TEST(SiftCache, RoundTripAndADamagedOrStaleFileRebuilt) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  test::TempDir dir;
  const ModelCache cache{dir.path().string()};
  const SiftModelParams params = sift_test_params(3);
  CachedModelReport first, second;
  const SiftModel built = cached_sift_model(m, params, cache, &first);
  EXPECT_EQ(first.outcome, CacheOutcome::built);
  EXPECT_EQ(first.path, sift_cache_path(cache.dir, 8));
  EXPECT_TRUE(first.warning.empty()) << first.warning;
  const SiftModel loaded = cached_sift_model(m, params, cache, &second);
  EXPECT_EQ(second.outcome, CacheOutcome::loaded);
  EXPECT_EQ(loaded.obj_id, 8);
  EXPECT_EQ(loaded.views, 3);
  ASSERT_EQ(loaded.features.size(), built.features.size());
  EXPECT_TRUE(std::equal(loaded.features.points.begin(), loaded.features.points.end(), built.features.points.begin()));
  EXPECT_EQ(loaded.features.descriptors, built.features.descriptors);
  EXPECT_EQ(loaded.features.views, built.features.views);

  // One flipped byte near the end: corrupt, rebuilt, and the rewritten file loads again.
  {
    std::fstream f(first.path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(-7, std::ios::end);
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x5a);
    f.seekp(-7, std::ios::end);
    f.write(&c, 1);
  }
  CachedModelReport damaged;
  const SiftModel rebuilt = cached_sift_model(m, params, cache, &damaged);
  EXPECT_EQ(damaged.outcome, CacheOutcome::rebuilt);
  test::expect_contains(damaged.warning, "corrupt");
  test::expect_contains(damaged.warning, first.path);
  EXPECT_EQ(rebuilt.features.descriptors, built.features.descriptors);
  CachedModelReport again;
  cached_sift_model(m, params, cache, &again);
  EXPECT_EQ(again.outcome, CacheOutcome::loaded);

  // Cut short: corrupt.
  std::filesystem::resize_file(first.path, std::filesystem::file_size(first.path) / 2);
  CachedModelReport cut;
  cached_sift_model(m, params, cache, &cut);
  EXPECT_EQ(cut.outcome, CacheOutcome::rebuilt);
  test::expect_contains(cut.warning, "corrupt");

  // Other parameters: stale, rebuilt.
  CachedModelReport other;
  const SiftModel four = cached_sift_model(m, sift_test_params(4), cache, &other);
  EXPECT_EQ(other.outcome, CacheOutcome::rebuilt);
  test::expect_contains(other.warning, "stale");
  EXPECT_EQ(four.views, 4);
}

TEST(Sift, BadInputIsNamed) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(4);
  const DepthImage depth = test::rendered_depth(m, test::random_view(rng), synth::SensorKind::none, 1);
  RegistrationScene scene = make_registration_scene(depth, test::lmo_camera());
  RegistrationModel rm = make_registration_model(m);
  RegisterParams params;
  params.hypotheses = HypothesisSource::sift;
  // SIFT hypotheses on a frame without colour: a clear error, not an empty answer.
  test::expect_error<InvalidArgument>([&] { register_object(rm, scene, params); }, {"sift", "colour"});
  params.hypotheses = HypothesisSource::both;
  test::expect_error<InvalidArgument>([&] { register_object(rm, scene, params); }, {"both", "colour"});
  // A colour image of another size, or grey.
  test::expect_error<InvalidArgument>([&] { add_frame_sift(scene, ColorImage(320, 240, 3)); }, {"320x240", "640x480"});
  test::expect_error<InvalidArgument>([&] { add_frame_sift(scene, ColorImage(640, 480, 1)); }, {"1 channels"});
  test::expect_error<InvalidArgument>([&] { add_frame_sift(scene, ColorImage()); }, {"colour image is empty"});
  // A cloud scene has no image to lift keypoints from.
  RegistrationScene cloud_scene = make_registration_scene(scene.cloud);
  test::expect_error<InvalidArgument>([&] { add_frame_sift(cloud_scene, ColorImage(640, 480, 3)); }, {"point cloud"});
  // A model without vertex colours has no keypoints.
  model::ObjectModel grey = m;
  grey.mesh.colors.clear();
  test::expect_error<InvalidArgument>([&] { make_sift_model(grey); }, {"model 8", "no vertex colours"});
  // Parameters name their struct and field.
  SiftModelParams bad;
  bad.views = 0;
  test::expect_error<InvalidArgument>([&] { bad.validate(); }, {"SiftModelParams.views", "[1, 500]"});
  SiftMatchParams ratio;
  ratio.ratio = 1.5;
  test::expect_error<InvalidArgument>([&] { ratio.validate(); }, {"SiftMatchParams.ratio"});
  test::expect_error<InvalidArgument>([&] { match_sift(SiftModel{}, SiftFeatures{}, 0.0); }, {"ratio", "(0, 1]"});
  test::expect_error<InvalidArgument>([] { parse_hypothesis_source("rgb"); }, {"'rgb'", "ppf, sift, both"});
  test::expect_error<InvalidArgument>([] { estimate::register_params({{"hypotheses", "rgb"}}); }, {"hypotheses", "'rgb'"});
  test::expect_error<InvalidArgument>([] { estimate::register_params({{"sift_ratio", "0"}}); }, {"SiftMatchParams.ratio"});
}

// A textured model in `both`: its SIFT hypotheses join the point-pair ones; without colours the
// model falls back to the point pairs alone (documented in RegisterParams::hypotheses).
TEST(Sift, BothJoinsTheTwoSetsAndAnUntexturedModelKeepsThePointPairs) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(5);
  std::mt19937_64 rng(21);
  const Eigen::Isometry3d T = test::random_view(rng);
  const SiftTestFrame f = sift_test_render(m, T);
  RegistrationScene scene = make_registration_scene(f.depth, test::lmo_camera());
  add_frame_sift(scene, f.color);
  RegistrationModel rm = make_registration_model(m);
  RegisterParams params;
  params.hypotheses = HypothesisSource::both;
  RegisterStats untextured;
  const std::vector<ObjectPose> ppf_only = register_object(rm, scene, params, &untextured);  // rm.sift is null
  EXPECT_EQ(untextured.sift_hypotheses, 0u);
  EXPECT_GT(untextured.hypotheses, 0u);
  rm.sift = std::make_shared<const SiftModel>(make_sift_model(m));
  RegisterStats both;
  const std::vector<ObjectPose> poses = register_object(rm, scene, params, &both);
  EXPECT_EQ(both.hypotheses, untextured.hypotheses);
  EXPECT_GT(both.sift_hypotheses, 0u);
  ASSERT_FALSE(poses.empty());
  EXPECT_LT((poses.front().T_cam_obj.translation() - T.translation()).norm(), 0.005);
}

}  // namespace
