#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/sensor.hpp"
#include "refine_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::refine;
using test::expect_error;
using test::lmo_camera;

// The model rendered at T_cam_obj in front of a wall 0.25 m behind it (so that the silhouette has a
// background to be confused with), measured by the Kinect model (or exactly), as an organised cloud.
PointCloud rendered_scene(const model::ObjectModel& m, const Eigen::Isometry3d& T_cam_obj, synth::SensorKind sensor,
                          std::uint64_t seed) {
  return geometry::depth_to_cloud(test::rendered_depth(m, T_cam_obj, sensor, seed), test::lmo_camera());
}


// ICP from starts 2 cm and 5-10 degrees off the truth on Kinect-noised renderings of five LM-O
// objects: ADD < 0.1 d in every trial (the test's ADD is evaluate::add_error, which does not use
// the ICP).
TEST(Icp, ProjectiveConvergesFromPerturbedStartsOnRenderedKinectFrames) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> angle_deg(5.0, 10.0);
  int trials = 0;
  double worst_add_rel = 0.0;
  for (const int obj_id : {1, 5, 6, 8, 9, 12}) {
    const model::ObjectModel& m = test::lmo_models().at(obj_id);
    for (int view = 0; view < 3; ++view) {
      const Eigen::Isometry3d T_gt = test::random_view(rng);
      const PointCloud scene = rendered_scene(m, T_gt, synth::SensorKind::kinect, 10 * obj_id + view);
      for (int start = 0; start < 4; ++start) {
        const Eigen::Isometry3d T0 = test::perturbed(T_gt, angle_deg(rng) * M_PI / 180.0, 0.02, rng);
        const IcpResult r = icp_projective(m.surface, scene, lmo_camera(), T0);
        ASSERT_TRUE(r.ok()) << icp_status_name(r.status) << " object " << obj_id << " view " << view << " pairs "
                            << r.pairs << " of " << r.candidates << " at z " << T_gt.translation().z();
        const double add = evaluate::add_error(r.T, T_gt, m);
        EXPECT_LT(add, 0.1 * m.diameter_m) << "object " << obj_id << " view " << view << " start " << start;
        worst_add_rel = std::max(worst_add_rel, add / m.diameter_m);
        ++trials;
      }
    }
  }
  std::printf("projective ICP: %d trials, worst ADD %.4f d\n", trials, worst_add_rel);
}

TEST(Icp, KdTreeConvergesOnAnUnorganisedCloud) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(77);
  const CameraIntrinsics camera = lmo_camera();
  for (const int obj_id : {6, 8}) {
    const model::ObjectModel& m = test::lmo_models().at(obj_id);
    const Eigen::Isometry3d T_gt = test::random_view(rng);
    const PointCloud organised = rendered_scene(m, T_gt, synth::SensorKind::kinect, obj_id);
    // The valid points only, packed: no pixel grid to project into.
    PointCloud scene;
    geometry::depth_to_points(geometry::cloud_to_depth(organised, camera), camera, {}, scene);
    ASSERT_FALSE(scene.is_organised());
    const geometry::KdTree tree(scene);
    for (int start = 0; start < 3; ++start) {
      const Eigen::Isometry3d T0 = test::perturbed(T_gt, 8.0 * M_PI / 180.0, 0.02, rng);
      const IcpResult r = icp_kdtree(m.surface, scene, tree, T0);
      ASSERT_TRUE(r.ok()) << icp_status_name(r.status);
      EXPECT_LT(evaluate::add_error(r.T, T_gt, m), 0.1 * m.diameter_m) << obj_id;
      EXPECT_GT(r.inlier_fraction, 0.5);
    }
  }
}

TEST(Icp, ReportsConvergenceIterationsRmsAndInliers) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(5);
  const model::ObjectModel& m = test::lmo_models().at(8);
  const Eigen::Isometry3d T_gt = test::random_view(rng);
  const Eigen::Isometry3d T0 = test::perturbed(T_gt, 5.0 * M_PI / 180.0, 0.01, rng);
  // Exact depth (quantised to 1 mm): the final residuals are the quantisation's, RMS 1/sqrt(12) mm
  // along z at most; nearly all visible points pair up.
  const PointCloud exact = rendered_scene(m, T_gt, synth::SensorKind::none, 1);
  const IcpResult r = icp_projective(m.surface, exact, lmo_camera(), T0);
  EXPECT_EQ(r.status, IcpStatus::converged);
  EXPECT_GE(r.iterations, 3);
  EXPECT_LE(r.iterations, 20);  // the three default levels' limits
  EXPECT_LT(r.rms_m, 0.0006);
  EXPECT_GT(r.inlier_fraction, 0.9);
  EXPECT_LE(r.pairs, r.candidates);
  EXPECT_LT(evaluate::add_error(r.T, T_gt, m), 0.001);
  // Kinect noise: the RMS grows to the noise's millimetres.
  const PointCloud noisy = rendered_scene(m, T_gt, synth::SensorKind::kinect, 1);
  const IcpResult n = icp_projective(m.surface, noisy, lmo_camera(), T0);
  EXPECT_TRUE(n.ok());
  EXPECT_GT(n.rms_m, r.rms_m);
  EXPECT_LT(n.rms_m, 0.004);
  // One iteration allowed per level: it stops on the limit.
  IcpParams short_run;
  for (IcpLevel& level : short_run.levels) level.max_iterations = 1;
  const IcpResult s = icp_projective(m.surface, noisy, lmo_camera(), T0, short_run);
  EXPECT_EQ(s.status, IcpStatus::max_iterations);
  EXPECT_EQ(s.iterations, 3);
}

TEST(Icp, CovarianceIsSymmetricPositiveDefiniteAndShrinksWithMorePoints) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(8);
  const model::ObjectModel& m = test::lmo_models().at(9);
  const Eigen::Isometry3d T_gt = test::random_view(rng);
  const PointCloud scene = rendered_scene(m, T_gt, synth::SensorKind::kinect, 3);
  auto run = [&](int stride) {
    IcpParams p;
    p.levels = {{stride, 0.01, 20}};
    return icp_projective(m.surface, scene, lmo_camera(), T_gt, p);
  };
  const IcpResult sparse = run(8);
  const IcpResult dense = run(1);
  for (const IcpResult* r : {&sparse, &dense}) {
    ASSERT_TRUE(r->has_covariance);
    EXPECT_LT((r->covariance - r->covariance.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(r->covariance);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
  EXPECT_GT(dense.pairs, 4 * sparse.pairs);
  // Eight times the pairs of the same noise: every variance smaller (about 8 times).
  for (int k = 0; k < 6; ++k) EXPECT_LT(dense.covariance(k, k), 0.5 * sparse.covariance(k, k)) << k;
  // And the translation's standard deviation is of the order the noise allows: below a millimetre.
  EXPECT_LT(std::sqrt(dense.covariance.block<3, 3>(3, 3).trace()), 0.001);
}

// A model posed exactly into the scene with a quarter of its points pushed 8 mm out along their
// normals (a wrong patch): least squares is pulled off, Huber (c = 5 mm) less, Tukey (c = 5 mm)
// not at all.
TEST(Icp, RobustKernelsResistAWrongPatch) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
  T_gt.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  T_gt.translation() = Eigen::Vector3d(0.0, 0.0, 0.8);
  PointCloud scene;
  scene.resize(m.surface.size());
  std::vector<float> xs(m.surface.x);
  std::nth_element(xs.begin(), xs.begin() + static_cast<std::ptrdiff_t>(xs.size() * 3 / 4), xs.end());
  const float patch_x = xs[xs.size() * 3 / 4];
  for (std::size_t i = 0; i < m.surface.size(); ++i) {
    Eigen::Vector3d p = T_gt * Eigen::Vector3d(m.surface.x[i], m.surface.y[i], m.surface.z[i]);
    const Eigen::Vector3d n = T_gt.linear() * Eigen::Vector3d(m.surface.nx[i], m.surface.ny[i], m.surface.nz[i]);
    if (m.surface.x[i] > patch_x) p += 0.008 * n;
    scene.x[i] = static_cast<float>(p.x());
    scene.y[i] = static_cast<float>(p.y());
    scene.z[i] = static_cast<float>(p.z());
  }
  auto error_mm = [&](RobustKernel kernel) {
    IcpParams p;
    p.kernel = kernel;
    p.levels = {{1, 0.01, 30}};
    const IcpResult r = icp_kdtree(m.surface, scene, T_gt, p);
    EXPECT_TRUE(r.ok()) << robust_kernel_name(kernel);
    return 1000.0 * evaluate::add_error(r.T, T_gt, m);
  };
  const double none = error_mm(RobustKernel::none);
  const double huber = error_mm(RobustKernel::huber);
  const double tukey = error_mm(RobustKernel::tukey);
  std::printf("ADD with an 8 mm wrong patch: none %.3f mm, huber %.3f mm, tukey %.3f mm\n", none, huber, tukey);
  EXPECT_GT(none, 1.0);
  EXPECT_LT(huber, none);
  EXPECT_LT(tukey, 0.5);
}

// LM-O's holepuncher is concave (the gap under its lever): at a 4 cm pair distance the points
// hidden under the lever pair with the lever and pull the pose off the truth; the model's own
// z-buffer leaves them out (the drift halves on these views).
TEST(Icp, SelfOcclusionKeepsAConcaveObjectAtItsTruePose) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(12);
  std::mt19937_64 rng(31);
  double worst_with = 0.0, worst_without = 0.0;
  for (int view = 0; view < 8; ++view) {
    const Eigen::Isometry3d T_gt = test::random_view(rng);
    const PointCloud scene = rendered_scene(m, T_gt, synth::SensorKind::kinect, 500 + view);
    IcpParams p;
    p.levels = {{1, 0.04, 20}};
    const IcpResult with = icp_projective(m.surface, scene, lmo_camera(), T_gt, p);
    p.self_occlusion = false;
    const IcpResult without = icp_projective(m.surface, scene, lmo_camera(), T_gt, p);
    worst_with = std::max(worst_with, evaluate::add_error(with.T, T_gt, m) / m.diameter_m);
    worst_without = std::max(worst_without, evaluate::add_error(without.T, T_gt, m) / m.diameter_m);
  }
  std::printf("holepuncher from its true pose, 8 views: worst ADD %.4f d with self-occlusion, %.4f d without\n",
              worst_with, worst_without);
  EXPECT_LT(worst_with, 0.02);
  EXPECT_LT(worst_with, 0.75 * worst_without);
}

// Model points that slid past the object's silhouette project onto the wall behind it: the pixel
// alone gives them no pair, the search window pairs them with the object's edge.
TEST(Icp, ProjectiveWindowPullsPointsBackFromTheSilhouette) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(2024);
  int failures_pixel = 0, failures_window = 0, trials = 0;
  for (const int obj_id : {6, 12}) {
    const model::ObjectModel& m = test::lmo_models().at(obj_id);
    for (int view = 0; view < 6; ++view) {
      const Eigen::Isometry3d T_gt = test::random_view(rng);
      const PointCloud scene = rendered_scene(m, T_gt, synth::SensorKind::kinect, 700 + view);
      for (int start = 0; start < 3; ++start) {
        const Eigen::Isometry3d T0 = test::perturbed(T_gt, 10.0 * M_PI / 180.0, 0.02, rng);
        IcpParams p;
        const IcpResult window = icp_projective(m.surface, scene, lmo_camera(), T0, p);
        p.projective_window_px = 0;
        const IcpResult pixel = icp_projective(m.surface, scene, lmo_camera(), T0, p);
        failures_window += evaluate::add_error(window.T, T_gt, m) < 0.1 * m.diameter_m ? 0 : 1;
        failures_pixel += evaluate::add_error(pixel.T, T_gt, m) < 0.1 * m.diameter_m ? 0 : 1;
        ++trials;
      }
    }
  }
  std::printf("2 cm / 10 deg starts: %d of %d fail with the pixel alone, %d with the window\n", failures_pixel, trials,
              failures_window);
  EXPECT_EQ(failures_window, 0);
  EXPECT_GT(failures_pixel, 0);
}

TEST(Icp, ReportsTooFewPairsAndDegenerateGeometry) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 0.8);
  // No depth at all: nothing to pair with; the pose is returned unchanged.
  PointCloud empty = geometry::depth_to_cloud(DepthImage(640, 480), lmo_camera());
  const IcpResult none = icp_projective(m.surface, empty, lmo_camera(), T);
  EXPECT_EQ(none.status, IcpStatus::too_few_pairs);
  EXPECT_FALSE(none.ok());
  EXPECT_TRUE(none.T.isApprox(T));
  EXPECT_FALSE(none.has_covariance);
  // A flat model on a flat scene: sliding along the plane and turning about its normal cost
  // nothing, so the system is singular.
  PointCloud flat;
  PointCloud wall;
  for (int i = -20; i <= 20; ++i) {
    for (int j = -20; j <= 20; ++j) {
      flat.x.push_back(0.005f * i);
      flat.y.push_back(0.005f * j);
      flat.z.push_back(0.0f);
      flat.nx.push_back(0.0f);
      flat.ny.push_back(0.0f);
      flat.nz.push_back(-1.0f);
      wall.x.push_back(0.004f * i);
      wall.y.push_back(0.004f * j);
      wall.z.push_back(0.803f);
    }
  }
  flat.width = static_cast<std::uint32_t>(flat.x.size());
  wall.width = static_cast<std::uint32_t>(wall.x.size());
  const IcpResult slide = icp_kdtree(flat, wall, T);
  EXPECT_EQ(slide.status, IcpStatus::degenerate);
  EXPECT_STREQ(icp_status_name(slide.status), "degenerate");
}

TEST(Icp, BadInputIsAnErrorNamingIt) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  const CameraIntrinsics camera = lmo_camera();
  const PointCloud scene = geometry::depth_to_cloud(DepthImage(640, 480), camera);
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  PointCloud bare = m.surface;
  bare.nx.clear();
  bare.ny.clear();
  bare.nz.clear();
  expect_error<InvalidArgument>([&] { icp_projective(bare, scene, camera, T); }, {"icp_projective", "normals"});
  expect_error<InvalidArgument>([&] { icp_projective(PointCloud{}, scene, camera, T); }, {"no points"});
  PointCloud holed = m.surface;
  holed.nz[7] = NAN;
  expect_error<InvalidArgument>([&] { icp_kdtree(holed, scene, T); }, {"icp_kdtree", "model point 7"});
  PointCloud packed;
  geometry::depth_to_points(DepthImage(640, 480, 1, 800), camera, {}, packed);
  expect_error<InvalidArgument>([&] { icp_projective(m.surface, packed, camera, T); },
                                {"organised cloud of the camera's size (640 x 480)", "got 307200 x 1"});
  Eigen::Isometry3d sheared = T;
  sheared.linear()(0, 1) = 0.3;
  expect_error<InvalidArgument>([&] { icp_projective(m.surface, scene, camera, sheared); }, {"initial pose", "rigid"});
  const geometry::KdTree other(m.surface);
  expect_error<InvalidArgument>([&] { icp_kdtree(m.surface, packed, other, T); }, {"tree indexes 2048 points"});
  auto bad_param = [&](auto change, const char* field) {
    IcpParams p;
    change(p);
    expect_error<InvalidArgument>([&] { icp_projective(m.surface, scene, camera, T, p); }, {field});
  };
  bad_param([](IcpParams& p) { p.levels.clear(); }, "IcpParams.levels must hold at least one level");
  bad_param([](IcpParams& p) { p.levels[1].max_distance_m = -0.01; },
            "IcpParams.levels[1].max_distance_m must be finite and > 0, got -0.01");
  bad_param([](IcpParams& p) { p.levels[0].point_stride = 0; }, "IcpParams.levels[0].point_stride must be >= 1");
  bad_param([](IcpParams& p) { p.levels[2].max_iterations = 0; }, "IcpParams.levels[2].max_iterations");
  bad_param([](IcpParams& p) { p.kernel_scale_rel = 0.0; }, "IcpParams.kernel_scale_rel must be in (0, 10]");
  bad_param([](IcpParams& p) { p.min_pairs = 5; }, "IcpParams.min_pairs must be >= 6, got 5");
  bad_param([](IcpParams& p) { p.min_rotation_step_rad = -1; }, "IcpParams.min_rotation_step_rad");
  bad_param([](IcpParams& p) { p.kernel = static_cast<RobustKernel>(7); }, "IcpParams.kernel");
  bad_param([](IcpParams& p) { p.projective_window_px = 65; }, "IcpParams.projective_window_px must be in [0, 64]");
  bad_param([](IcpParams& p) { p.occlusion_cell_m = 0.0; }, "IcpParams.occlusion_cell_m must be finite and > 0");
  bad_param([](IcpParams& p) { p.occlusion_tolerance_m = -1e-3; }, "IcpParams.occlusion_tolerance_m");
}

}  // namespace

// IcpParams::skip_occluded: a surface 15 cm in front of the object over the image's left half
// (every pixel left of the object's origin) hides half of it. With the option the hidden model
// points are neither paired nor candidates: from starts 1 cm and 3 degrees off, the poses stay
// within 0.02 d (ADD, evaluate::add_error) and the inlier fraction counts the unhidden points only;
// without it the same poses count the hidden points as candidates.
TEST(Icp, SkipOccludedLeavesOutPointsBehindANearerSurface) {
  POSE6D_REQUIRE_DATA();
  std::mt19937_64 rng(99);
  const CameraIntrinsics& camera = lmo_camera();
  IcpParams skip;
  skip.skip_occluded = true;
  IcpParams one_step;  // the same pose without the option, one step on the final level's distance
  one_step.levels = {{1, 0.01, 1}};
  for (const int obj_id : {5, 8, 9}) {
    const model::ObjectModel& m = test::lmo_models().at(obj_id);
    const Eigen::Isometry3d T_gt = test::random_view(rng);
    DepthImage depth = test::rendered_depth(m, T_gt, synth::SensorKind::kinect, 7);
    const Eigen::Vector3d o = T_gt.translation();
    const int u0 = static_cast<int>(camera.fx * o.x() / o.z() + camera.cx);
    const auto near_mm = static_cast<std::uint16_t>(std::lround((o.z() - 0.15) * 1000.0));
    for (int v = 0; v < depth.height; ++v)
      for (int u = 0; u < u0; ++u) depth.at(u, v) = near_mm;
    const PointCloud scene = geometry::depth_to_cloud(depth, camera);
    for (int start = 0; start < 3; ++start) {
      const Eigen::Isometry3d T0 = test::perturbed(T_gt, 3.0 * M_PI / 180.0, 0.01, rng);
      const IcpResult with = icp_projective(m.surface, scene, camera, T0, skip);
      ASSERT_TRUE(with.ok()) << "object " << obj_id;
      EXPECT_LT(evaluate::add_error(with.T, T_gt, m) / m.diameter_m, 0.02) << "object " << obj_id;
      EXPECT_GT(with.inlier_fraction, 0.8) << "object " << obj_id;
      // The same pose without the option: the hidden points are candidates, so the fraction drops.
      const IcpResult plain = icp_projective(m.surface, scene, camera, with.T, one_step);
      EXPECT_GT(plain.candidates, with.candidates + with.candidates / 4) << "object " << obj_id;
      EXPECT_LT(plain.inlier_fraction, with.inlier_fraction) << "object " << obj_id;
    }
  }
}
