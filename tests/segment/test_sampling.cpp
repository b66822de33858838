// Farthest point sampling and the unit-sphere normalisation of [PointNetGrasp] eq. 3.8; the virtual grid
// of unorganised clouds. (Organised decimation moved to geometry: tests/geometry/test_decimation.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "pose6d/core/error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/segment/neighbourhood.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "pose6d/segment/sampling.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "scenes.hpp"

using namespace pose6d;
using namespace pose6d::geometry;
using namespace pose6d::segment;

namespace {

PointCloud grid_cloud(int n, float spacing) {
  PointCloud c;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      c.x.push_back(spacing * static_cast<float>(i));
      c.y.push_back(spacing * static_cast<float>(j));
      c.z.push_back(1.0f);
    }
  c.width = static_cast<std::uint32_t>(c.x.size());
  return c;
}

Indices iota(std::size_t n) {
  Indices idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  return idx;
}

float min_pairwise(const PointCloud& c, const Indices& sel) {
  float best = INFINITY;
  for (std::size_t a = 0; a < sel.size(); ++a)
    for (std::size_t b = a + 1; b < sel.size(); ++b) {
      const float dx = c.x[sel[a]] - c.x[sel[b]], dy = c.y[sel[a]] - c.y[sel[b]], dz = c.z[sel[a]] - c.z[sel[b]];
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  return best;
}

}  // namespace

TEST(FarthestPointSampling, SpreadsOverTheCloud) {
  // 100 x 100 grid, 1 cm spacing (a 99 cm square). 16 well-spread points on a square are about
  // 99 / 3 = 33 cm apart; random ones would come much closer.
  const PointCloud c = grid_cloud(100, 0.01f);
  FarthestPointParams p;
  p.count = 16;
  const FarthestPointResult r = farthest_point_sampling(c, iota(c.size()), p);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.indices.size(), 16u);
  EXPECT_EQ(std::set<std::uint32_t>(r.indices.begin(), r.indices.end()).size(), 16u);
  // FPS's two guarantees: the selection is spread (every pair at least the last selection distance
  // apart, at least half the best possible 33 cm for 16 points in a 99 cm square), and it covers
  // (every point within that distance; at most twice the optimal 17.5 cm covering radius).
  EXPECT_NEAR(min_pairwise(c, r.indices), r.last_distance_m, 1e-6f);
  EXPECT_GT(r.last_distance_m, 0.165f);
  float cover = 0;
  for (std::uint32_t i = 0; i < c.size(); ++i) {
    float nearest = INFINITY;
    for (std::uint32_t s : r.indices) nearest = std::min(nearest, std::hypot(c.x[i] - c.x[s], c.y[i] - c.y[s]));
    cover = std::max(cover, nearest);
  }
  EXPECT_LE(cover, r.last_distance_m + 1e-6f);
  EXPECT_LT(cover, 0.35f);
  // The second point is the farthest from the first.
  const auto dist = [&](std::uint32_t a, std::uint32_t b) {
    return std::hypot(c.x[a] - c.x[b], c.y[a] - c.y[b]);
  };
  float farthest = 0;
  for (std::uint32_t i = 0; i < c.size(); ++i) farthest = std::max(farthest, dist(r.indices[0], i));
  EXPECT_FLOAT_EQ(dist(r.indices[0], r.indices[1]), farthest);
}

TEST(FarthestPointSampling, DeterministicSeededAndThreadIndependent) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PointCloud c;
  for (int i = 0; i < 40000; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(1.0f + u(rng));
  }
  c.width = static_cast<std::uint32_t>(c.x.size());
  FarthestPointParams p;
  p.count = 256;
  p.seed = 5;
  const FarthestPointResult a = farthest_point_sampling(c, iota(c.size()), p);
  const FarthestPointResult b = farthest_point_sampling(c, iota(c.size()), p);
  EXPECT_EQ(a.indices, b.indices);
  p.threads = 2;
  const FarthestPointResult t2 = farthest_point_sampling(c, iota(c.size()), p);
  EXPECT_EQ(a.indices, t2.indices);
  EXPECT_EQ(a.last_distance_m, t2.last_distance_m);
  p.threads = 1;
  p.seed = 6;
  const FarthestPointResult other = farthest_point_sampling(c, iota(c.size()), p);
  EXPECT_NE(a.indices.front(), other.indices.front());
}

TEST(FarthestPointSampling, FewerInputsThanAskedAndErrors) {
  PointCloud c;
  c.x = {0, 1, NAN};
  c.y = {0, 0, 0};
  c.z = {1, 1, 1};
  c.width = 3;
  FarthestPointParams p;
  p.count = 10;
  const FarthestPointResult r = farthest_point_sampling(c, Indices{0, 1, 2}, p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.indices.size(), 2u);  // the NaN point is skipped
  EXPECT_EQ(farthest_point_sampling(c, Indices{2}, p).reason, Reason::too_few_points);
  p.count = 0;
  EXPECT_THROW(farthest_point_sampling(c, Indices{0, 1}, p), InvalidArgument);
}

TEST(UnitSphere, CentroidZeroAndRadiusOne) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 0.05f);
  PointCloud c;
  for (int i = 0; i < 5000; ++i) {
    c.x.push_back(0.3f + g(rng));
    c.y.push_back(-0.2f + 2 * g(rng));
    c.z.push_back(0.8f + g(rng));
  }
  c.x.push_back(NAN);
  c.y.push_back(0);
  c.z.push_back(0);
  c.rgba.assign(c.x.size(), pack_rgba(1, 2, 3));
  c.width = static_cast<std::uint32_t>(c.x.size());
  const UnitSphereResult r = normalise_unit_sphere(c);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.points.size(), 5000u);
  double sx = 0, sy = 0, sz = 0, rmax = 0;
  for (std::size_t i = 0; i < r.points.size(); ++i) {
    sx += r.points.x[i];
    sy += r.points.y[i];
    sz += r.points.z[i];
    rmax = std::max(rmax, std::sqrt(double(r.points.x[i]) * r.points.x[i] + double(r.points.y[i]) * r.points.y[i] +
                                    double(r.points.z[i]) * r.points.z[i]));
  }
  EXPECT_NEAR(sx / 5000, 0.0, 1e-6);
  EXPECT_NEAR(sy / 5000, 0.0, 1e-6);
  EXPECT_NEAR(sz / 5000, 0.0, 1e-6);
  EXPECT_NEAR(rmax, 1.0, 1e-6);
  EXPECT_NEAR(r.centroid.x(), 0.3f, 0.005f);
  EXPECT_GT(r.radius_m, 0.1f);
  EXPECT_EQ(r.points.rgba.size(), 5000u);
  // Undo: x = X r + centroid.
  EXPECT_NEAR(r.points.x[0] * r.radius_m + r.centroid.x(), c.x[0], 1e-6f);
}

TEST(UnitSphere, DegenerateInputsAreResults) {
  PointCloud c;
  c.x = {0.5f, 0.5f};
  c.y = {0, 0};
  c.z = {1, 1};
  c.width = 2;
  EXPECT_EQ(normalise_unit_sphere(c).reason, Reason::too_few_points);  // radius 0
  EXPECT_EQ(normalise_unit_sphere(c, Indices{}).reason, Reason::too_few_points);
}

TEST(Neighbourhood, FocalLengthFromTheCloud) {
  const synth::BoxScene scene = synth::make_box_scene();
  const PointCloud cloud = depth_to_cloud(scene.depth, CameraIntrinsics::realsense_d435());
  EXPECT_NEAR(estimate_focal_px(cloud), 617.3, 0.05);
  PointCloud flat;
  flat.x = {0};
  flat.y = {0};
  flat.z = {1};
  flat.width = 1;
  EXPECT_EQ(estimate_focal_px(flat), 0.0);
}

TEST(Neighbourhood, ProjectionRecoversTheSensorGrid) {
  // A depth frame with its NaNs dropped gets its own grid back: every point alone in its pixel and
  // 4-neighbours in the image stay 4-neighbours.
  test::SceneParams sp;
  sp.noise_m = 0.001;
  const test::Scene s = test::render({{Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.2, 0.1, 0.1), 0.3}}, sp);
  std::vector<std::uint32_t> pixel_of;
  const PointCloud flat = test::drop_invalid(s.cloud, &pixel_of);
  OrganisedProjection proj;
  organise_by_projection(flat, iota(flat.size()), ProjectionParams{}, proj);
  ASSERT_TRUE(proj.ok());
  EXPECT_NEAR(proj.focal_px, 525.0, 0.5);
  std::size_t alone = 0;
  for (std::size_t p = 0; p < flat.size(); ++p) alone += proj.source[proj.pixel_of[p]] == p ? 1u : 0u;
  EXPECT_EQ(alone, flat.size());
  // Pixel offsets are preserved: (u, v) -> (u + du0, v + dv0).
  const auto uv = [](std::uint32_t pix, std::uint32_t w) { return std::make_pair(int(pix % w), int(pix / w)); };
  const auto [u0, v0] = uv(pixel_of[0], s.cloud.width);
  const auto [w0, x0] = uv(proj.pixel_of[0], proj.cloud.width);
  for (std::size_t p = 0; p < flat.size(); p += 97) {
    const auto [u, v] = uv(pixel_of[p], s.cloud.width);
    const auto [a, b] = uv(proj.pixel_of[p], proj.cloud.width);
    EXPECT_EQ(a - w0, u - u0);
    EXPECT_EQ(b - x0, v - v0);
  }
  ProjectionParams bad;
  bad.pixel_density = 0;
  EXPECT_THROW(organise_by_projection(flat, iota(3), bad, proj), InvalidArgument);
}
