#include "pose6d/geometry/normals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/geometry/ray_table.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::geometry;

namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

// An analytic surface seen by the D435 camera: per pixel, the first hit of its ray and the true
// normal there (NaN where the ray misses). Built from the rays directly in double, so the points
// carry float rounding only (no depth quantisation).
struct Surface {
  PointCloud cloud;
  std::vector<Eigen::Vector3d> normal;
};

Surface make_surface(const std::function<bool(const Eigen::Vector3d& ray, double& t, Eigen::Vector3d& n)>& hit) {
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  Surface s;
  const std::size_t N = static_cast<std::size_t>(camera.width) * camera.height;
  s.cloud.x.assign(N, NAN);
  s.cloud.y.assign(N, NAN);
  s.cloud.z.assign(N, NAN);
  s.cloud.width = static_cast<std::uint32_t>(camera.width);
  s.cloud.height = static_cast<std::uint32_t>(camera.height);
  s.normal.assign(N, Eigen::Vector3d::Constant(NAN));
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      double t = 0.0;
      Eigen::Vector3d n;
      if (!hit(ray, t, n)) continue;
      const std::size_t i = static_cast<std::size_t>(v) * camera.width + u;
      s.cloud.x[i] = static_cast<float>(t * ray.x());
      s.cloud.y[i] = static_cast<float>(t * ray.y());
      s.cloud.z[i] = static_cast<float>(t * ray.z());
      s.normal[i] = n;
    }
  return s;
}

// A plane through (0, 0, 1) m tilted about both image axes, its normal facing the camera.
const Eigen::Vector3d kPlaneNormal = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
bool hit_plane(const Eigen::Vector3d& ray, double& t, Eigen::Vector3d& n) {
  t = kPlaneNormal.dot(Eigen::Vector3d(0, 0, 1)) / kPlaneNormal.dot(ray);
  n = kPlaneNormal;
  return t > 0.0;
}

// A sphere of radius 0.15 m 0.8 m away, optionally in front of a wall at z = 1.2 m.
const Eigen::Vector3d kCentre(0.05, -0.02, 0.8);
constexpr double kRadius = 0.15;
bool hit_sphere(const Eigen::Vector3d& ray, double& t, Eigen::Vector3d& n) {
  const Eigen::Vector3d d = ray.normalized();
  const double b = d.dot(kCentre), disc = b * b - kCentre.squaredNorm() + kRadius * kRadius;
  if (disc < 0.0) return false;
  const double along = b - std::sqrt(disc);
  t = along / ray.norm();
  n = (along * d - kCentre) / kRadius;
  return true;
}
bool hit_sphere_or_wall(const Eigen::Vector3d& ray, double& t, Eigen::Vector3d& n) {
  if (hit_sphere(ray, t, n)) return true;
  t = 1.2;
  n = Eigen::Vector3d(0, 0, -1);
  return true;
}

// Angles (degrees) between estimated and true normals over the pixels `keep` accepts; a missing
// estimate counts as 90 degrees, so that dropping hard points cannot improve the figure.
template <class Keep>
std::vector<double> angle_errors(const PointCloud& cloud, const std::vector<Eigen::Vector3d>& truth, Keep keep) {
  std::vector<double> errors;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!truth[i].allFinite() || !keep(i)) continue;
    const Eigen::Vector3d n(cloud.nx[i], cloud.ny[i], cloud.nz[i]);
    errors.push_back(n.allFinite() ? std::acos(std::clamp(n.dot(truth[i]), -1.0, 1.0)) * kDeg : 90.0);
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}
double quantile(const std::vector<double>& sorted, double q) {
  return sorted.empty() ? NAN : sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}
const auto everywhere = [](std::size_t) { return true; };

}  // namespace

TEST(Normals, PcaOnAPlaneAndASphereMatchesTheAnalyticNormals) {
  Surface plane = make_surface(hit_plane);
  estimate_normals(plane.cloud);
  const std::vector<double> plane_errors = angle_errors(plane.cloud, plane.normal, everywhere);
  ASSERT_EQ(plane_errors.size(), 640u * 480u);
  std::printf("PCA k=30: plane median %.3g deg, max %.3g deg\n", quantile(plane_errors, 0.5), plane_errors.back());
  // Measured: median 0, max 0.0148 degrees (the points' float rounding).
  EXPECT_LT(quantile(plane_errors, 0.5), 1e-3);
  EXPECT_LT(plane_errors.back(), 0.02);

  Surface sphere = make_surface(hit_sphere);
  estimate_normals(sphere.cloud);
  const std::vector<double> sphere_errors = angle_errors(sphere.cloud, sphere.normal, everywhere);
  std::printf("PCA k=30: sphere median %.3g deg, 99%% %.3g deg\n", quantile(sphere_errors, 0.5),
              quantile(sphere_errors, 0.99));
  // Measured: median 0.0423, 99 % 0.588 degrees (the 30 neighbours span a curved patch).
  EXPECT_LT(quantile(sphere_errors, 0.5), 0.05);
  EXPECT_LT(quantile(sphere_errors, 0.99), 0.7);
  // Every normal faces the camera centre.
  for (std::size_t i = 0; i < sphere.cloud.size(); ++i) {
    if (!sphere.cloud.valid(i)) continue;
    EXPECT_LE(sphere.cloud.nx[i] * sphere.cloud.x[i] + sphere.cloud.ny[i] * sphere.cloud.y[i] +
                  sphere.cloud.nz[i] * sphere.cloud.z[i],
              0.0f);
  }
}

TEST(Normals, OrganisedWindowOnAPlaneAndASphereMatchesTheAnalyticNormals) {
  Surface plane = make_surface(hit_plane);
  estimate_normals_organised(plane.cloud);
  const std::vector<double> plane_errors = angle_errors(plane.cloud, plane.normal, everywhere);
  std::printf("organised 5x5: plane median %.3g deg, max %.3g deg\n", quantile(plane_errors, 0.5), plane_errors.back());
  // Measured: median 0, max 0.0148 degrees.
  EXPECT_LT(quantile(plane_errors, 0.5), 1e-3);
  EXPECT_LT(plane_errors.back(), 0.02);

  Surface sphere = make_surface(hit_sphere);
  estimate_normals_organised(sphere.cloud);
  const std::vector<double> sphere_errors = angle_errors(sphere.cloud, sphere.normal, everywhere);
  std::printf("organised 5x5: sphere median %.3g deg, 99%% %.3g deg\n", quantile(sphere_errors, 0.5),
              quantile(sphere_errors, 0.99));
  // Measured: median 0.0228, 99 % 2.78 degrees (the rim, where the guard thins the window).
  EXPECT_LT(quantile(sphere_errors, 0.5), 0.03);
  EXPECT_LT(quantile(sphere_errors, 0.99), 3.2);
}

TEST(Normals, TheDepthJumpGuardKeepsSilhouettesSharp) {
  // A sphere in front of a wall: without the guard, the window straddles the silhouette and mixes
  // the wall into the sphere's rim normals (and the other way round).
  Surface guarded = make_surface(hit_sphere_or_wall);
  Surface smeared = guarded;
  estimate_normals_organised(guarded.cloud);
  OrganisedNormalParams off;
  off.max_depth_jump_rel = 1.0;
  estimate_normals_organised(smeared.cloud, off);
  const std::vector<double> with_guard = angle_errors(guarded.cloud, guarded.normal, everywhere);
  const std::vector<double> without = angle_errors(smeared.cloud, smeared.normal, everywhere);
  std::printf("sphere + wall: 99.5%% error %.3g deg with the guard, %.3g deg without\n", quantile(with_guard, 0.995),
              quantile(without, 0.995));
  // Measured: 1.29 degrees with the guard, 75.6 without.
  EXPECT_LT(quantile(with_guard, 0.995), 1.5);
  EXPECT_GT(quantile(without, 0.995), 60.0);
}

TEST(Normals, NoiseOnAPlaneStaysWithinItsMeasuredError) {
  Surface plane = make_surface(hit_plane);
  std::mt19937 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.001f);  // 1 mm along the ray's depth
  for (std::size_t i = 0; i < plane.cloud.size(); ++i) {
    const float scale = 1.0f + noise(rng) / plane.cloud.z[i];
    plane.cloud.x[i] *= scale, plane.cloud.y[i] *= scale, plane.cloud.z[i] *= scale;
  }
  Surface organised = plane;
  estimate_normals(plane.cloud);
  OrganisedNormalParams wide;
  wide.window_radius_px = 4;
  wide.max_depth_jump_rel = 0.05;
  estimate_normals_organised(organised.cloud, wide);
  const std::vector<double> pca = angle_errors(plane.cloud, plane.normal, everywhere);
  const std::vector<double> grid = angle_errors(organised.cloud, organised.normal, everywhere);
  std::printf("1 mm noise: median %.3g deg (PCA k=30), %.3g deg (organised 9x9)\n", quantile(pca, 0.5),
              quantile(grid, 0.5));
  // Measured: 4.49 and 1.95 degrees (the 9x9 window spans more of the plane than 30 neighbours).
  EXPECT_LT(quantile(pca, 0.5), 5.0);
  EXPECT_LT(quantile(grid, 0.5), 2.2);
}

TEST(Normals, FaceTheViewpointGiven) {
  Surface plane = make_surface(hit_plane);
  NormalParams behind;
  behind.viewpoint = Eigen::Vector3f(0.0f, 0.0f, 10.0f);  // beyond the plane
  estimate_normals(plane.cloud, behind);
  OrganisedNormalParams behind_grid;
  behind_grid.viewpoint = behind.viewpoint;
  PointCloud grid = plane.cloud;
  estimate_normals_organised(grid, behind_grid);
  for (std::size_t i = 0; i < plane.cloud.size(); i += 101) {
    for (const PointCloud* c : {&plane.cloud, &grid}) {
      const Eigen::Vector3d n(c->nx[i], c->ny[i], c->nz[i]);
      EXPECT_NEAR(n.dot(-kPlaneNormal), 1.0, 1e-6);
    }
  }
}

TEST(Normals, InvalidPointsAndTooFewNeighboursGiveNaN) {
  // Four points of a plane, two invalid ones and a far-away pair.
  PointCloud c = pose6d::test::cloud_of({{0, 0, 1}, {0.01f, 0, 1}, {0, 0.01f, 1}, {0.01f, 0.01f, 1},
                                         {NAN, 0, 1}, {0, INFINITY, 1}, {5, 5, 5}, {5.01f, 5, 5}});
  NormalParams p;
  p.k = 4;
  p.radius_m = 0.1;
  estimate_normals(c, p);
  ASSERT_EQ(c.nx.size(), c.size());
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(c.nz[i], -1.0f, 1e-6) << i;  // (0, 0, -1): the plane z = 1, facing the origin
  }
  for (std::size_t i = 4; i < 8; ++i) EXPECT_TRUE(std::isnan(c.nx[i]) && std::isnan(c.nz[i])) << i;
  // Collinear neighbours define no plane.
  PointCloud line = pose6d::test::cloud_of({{0, 0, 1}, {0.01f, 0, 1}, {0.02f, 0, 1}, {0.03f, 0, 1}});
  p.radius_m = 0.0;
  estimate_normals(line, p);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(std::isnan(line.nx[i])) << i;
  // An empty cloud gets empty normals; a cloud without a valid point gets NaN everywhere.
  PointCloud empty;
  estimate_normals(empty);
  EXPECT_TRUE(empty.nx.empty());
  PointCloud invalid = pose6d::test::cloud_of({{NAN, 0, 0}});
  estimate_normals(invalid);
  EXPECT_TRUE(std::isnan(invalid.nx[0]));
  // Organised: a pixel with no valid neighbour gets NaN, and NaN pixels never join a window.
  Surface plane = make_surface(hit_plane);
  for (std::size_t i = 0; i < plane.cloud.size(); i += 2) plane.cloud.z[i] = NAN;
  estimate_normals_organised(plane.cloud);
  const std::vector<double> errors = angle_errors(plane.cloud, plane.normal, [&](std::size_t i) { return i % 2 == 1; });
  EXPECT_LT(quantile(errors, 0.5), 1e-3);
  for (std::size_t i = 0; i < plane.cloud.size(); i += 2) EXPECT_TRUE(std::isnan(plane.cloud.nx[i]));
}

TEST(Normals, OrganisedAndPcaAgreeOnASyntheticDepthFrame) {
  // The synthetic box on a floor, deprojected from its 1 mm depth image.
  const synth::BoxScene scene = synth::make_box_scene();
  PointCloud pca = depth_to_cloud(scene.depth, CameraIntrinsics::realsense_d435());
  PointCloud grid = pca;
  estimate_normals(pca);
  estimate_normals_organised(grid);
  std::vector<double> between;
  for (std::size_t i = 0; i < pca.size(); ++i) {
    if (!pca.valid(i)) continue;
    const Eigen::Vector3d a(pca.nx[i], pca.ny[i], pca.nz[i]), b(grid.nx[i], grid.ny[i], grid.nz[i]);
    between.push_back(a.allFinite() && b.allFinite() ? std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * kDeg : 90.0);
  }
  std::sort(between.begin(), between.end());
  std::printf("box scene: PCA k=30 vs organised 5x5: median %.3g deg, 90%% %.3g deg over %zu points\n",
              quantile(between, 0.5), quantile(between, 0.9), between.size());
  // Measured: median 0.346, 90 % 1.91 degrees (the 1 mm depth steps, and the edges, where the
  // guard and the nearest neighbours choose different supports).
  EXPECT_LT(quantile(between, 0.5), 0.4);
  EXPECT_LT(quantile(between, 0.9), 2.2);
}

TEST(Normals, BadParametersAreClearErrors) {
  PointCloud c = pose6d::test::cloud_of({{0, 0, 1}});
  NormalParams p;
  p.k = 0;
  pose6d::test::expect_error<InvalidArgument>([&] { estimate_normals(c, p); }, {"NormalParams::k must be in 1..1024"});
  p = NormalParams{};
  p.radius_m = -1.0;
  pose6d::test::expect_error<InvalidArgument>([&] { estimate_normals(c, p); }, {"NormalParams::radius_m"});
  p = NormalParams{};
  p.min_neighbours = 40;
  pose6d::test::expect_error<InvalidArgument>([&] { estimate_normals(c, p); },
                                              {"NormalParams::min_neighbours must be in 3..k (k = 30)"});
  OrganisedNormalParams o;
  o.window_radius_px = 0;
  Surface plane = make_surface(hit_plane);
  pose6d::test::expect_error<InvalidArgument>([&] { estimate_normals_organised(plane.cloud, o); },
                                              {"OrganisedNormalParams::window_radius_px must be in 1..15"});
  o = OrganisedNormalParams{};
  o.max_depth_jump_rel = 0.0;
  pose6d::test::expect_error<InvalidArgument>([&] { estimate_normals_organised(plane.cloud, o); },
                                              {"OrganisedNormalParams::max_depth_jump_rel must be in (0, 1]"});
  pose6d::test::expect_error<InvalidArgument>([&] { estimate_normals_organised(c); },
                                              {"estimate_normals_organised: the cloud must be organised"});
}
