// Degenerate geometry in the segment stage (the reliability checks): fewer points than RANSAC needs, collinear or
// identical points, NaN and infinite coordinates, empty inputs and cluster sets. Each gets a Reason
// with a message (DESIGN.md: "too few points" and "no plane" are results) or a documented result,
// never a crash, a hang or a silently wrong answer. docs/reliability.md lists the messages.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/segment/segment.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::segment;
using pose6d::test::cloud_of;
using pose6d::test::expect_contains;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Indices all_of(const PointCloud& c) {
  Indices idx(c.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint32_t>(i);
  return idx;
}

// n points on a 1 m square of the plane z = 1 (a grid, 1 cm apart), in front of the origin.
std::vector<Eigen::Vector3f> square(int side) {
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) p.emplace_back(0.01f * static_cast<float>(i) - 0.5f, 0.01f * static_cast<float>(j) - 0.5f, 1.0f);
  return p;
}

std::vector<Eigen::Vector3f> identical(int n) { return std::vector<Eigen::Vector3f>(static_cast<std::size_t>(n), {0.1f, 0.2f, 1.0f}); }

std::vector<Eigen::Vector3f> collinear(int n) {
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < n; ++i) p.emplace_back(0.001f * static_cast<float>(i), 0.0005f * static_cast<float>(i), 1.0f);
  return p;
}

}  // namespace

TEST(DegenerateSegment, FitPlaneWithFewerThanThreePointsIsTooFewPoints) {
  for (int n : {0, 1, 2}) {
    const std::vector<Eigen::Vector3f> corners = square(2);
    const PlaneFitResult r = fit_plane(cloud_of(std::vector<Eigen::Vector3f>(corners.begin(), corners.begin() + n)));
    EXPECT_EQ(r.reason, Reason::too_few_points) << n;
    EXPECT_EQ(r.message, "fit_plane: " + std::to_string(n) + " valid points, a plane needs at least 3");
  }
  // Three points of which only two are valid, and the indexed overload with an empty list.
  const PointCloud c = cloud_of({{0, 0, 1}, {1, 0, 1}, {kNaN, 0, 1}, {0, kInf, 1}});
  EXPECT_EQ(fit_plane(c).reason, Reason::too_few_points);
  EXPECT_EQ(fit_plane(c).message, "fit_plane: 2 valid points, a plane needs at least 3");
  EXPECT_EQ(fit_plane(c, Indices{}).reason, Reason::too_few_points);
  // Exactly three non-collinear points: the plane through them.
  const PlaneFitResult three = fit_plane(cloud_of({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}));
  ASSERT_TRUE(three.ok()) << three.message;
  EXPECT_NEAR(std::fabs(three.plane.normal.z()), 1.0f, 1e-6f);
  EXPECT_NEAR(three.plane.d, 1.0f, 1e-6f);
}

TEST(DegenerateSegment, IdenticalOrCollinearPointsHaveNoPlane) {
  for (const auto& points : {identical(500), collinear(500)}) {
    const PlaneFitResult r = fit_plane(cloud_of(points));
    EXPECT_EQ(r.reason, Reason::no_plane_found);
    expect_contains(r.message, "fit_plane: the best of 1000 hypotheses holds 0 of 500 sampled points");
    Plane plane;
    EXPECT_FALSE(fit_plane_least_squares(cloud_of(points), all_of(cloud_of(points)), plane));
    // The plane found is left alone by the least-squares fit (documented), and stays the default.
    EXPECT_EQ(plane.normal, Eigen::Vector3f::UnitZ());
  }
  // A plane plus a few identical points: the plane is still found, the duplicates do not matter.
  std::vector<Eigen::Vector3f> mixed = square(40);
  for (const Eigen::Vector3f& p : identical(300)) mixed.push_back(p);
  const PlaneFitResult r = fit_plane(cloud_of(mixed));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(std::fabs(r.plane.normal.z()), 1.0f, 1e-5f);
}

TEST(DegenerateSegment, NanAndInfiniteCoordinatesAreInvalidPointsEverywhere) {
  // A plane of 1600 points with every third point made NaN or infinite in one coordinate.
  std::vector<Eigen::Vector3f> points = square(40);
  const float bad[] = {kNaN, kInf, -kInf};
  for (std::size_t i = 0; i < points.size(); i += 3) points[i][static_cast<int>(i % 3)] = bad[(i / 3) % 3];
  // And a box of points 5 cm in front of it, also with bad points among them.
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) points.emplace_back(0.005f * static_cast<float>(i), 0.005f * static_cast<float>(j), 0.95f);
  for (int k = 0; k < 30; ++k) points.emplace_back(kInf, kInf, kInf);
  for (int k = 0; k < 30; ++k) points.emplace_back(0.05f, 0.05f, -kInf);  // "in front of" a +z normal
  const PointCloud c = cloud_of(points);
  std::vector<char> valid(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) valid[i] = c.valid(i);
  const auto all_valid = [&](const Indices& idx) {
    for (std::uint32_t i : idx)
      if (!valid[i]) return false;
    return true;
  };

  ZClipResult clip = clip_z(c);
  EXPECT_TRUE(all_valid(clip.indices));
  EXPECT_EQ(clip.indices.size(), c.count_valid());

  const PlaneFitResult plane = fit_plane(c);
  ASSERT_TRUE(plane.ok()) << plane.message;
  EXPECT_TRUE(plane.plane.normal.allFinite());
  EXPECT_TRUE(std::isfinite(plane.plane.d));
  EXPECT_NEAR(plane.plane.normal.z(), -1.0f, 1e-4f);  // towards the origin
  EXPECT_NEAR(plane.plane.d, 1.0f, 1e-4f);

  // remove_plane: infinite points are neither on the plane nor kept, also not with keep_below and
  // max_height_m = infinity (the default), where +-inf distances once passed as "above the plane".
  for (bool keep_below : {false, true}) {
    PlaneRemovalParams rp;
    rp.keep_below = keep_below;
    for (int threads : {1, 2}) {
      rp.threads = threads;
      const PlaneRemovalResult r = remove_plane(c, plane.plane, rp);
      EXPECT_TRUE(all_valid(r.plane)) << keep_below << threads;
      EXPECT_TRUE(all_valid(r.rest)) << keep_below << threads;
      EXPECT_EQ(r.rest.size(), 400u) << keep_below << threads;
      EXPECT_EQ(r.plane.size() + r.rest.size() + r.dropped, c.count_valid());
      PlaneRemovalResult indexed;
      remove_plane(c, all_of(c), plane.plane, rp, indexed);
      EXPECT_EQ(indexed.rest, r.rest);
      EXPECT_EQ(indexed.plane, r.plane);
    }
  }

  const Indices all = all_of(c);
  const RadiusFilterResult f = radius_filter(c, all);
  EXPECT_TRUE(all_valid(f.kept));
  for (bool organised_off : {false, true}) {
    DbscanParams dp;
    dp.neighbourhood.use_organisation = !organised_off;
    const Clusters db = dbscan(c, all, dp);
    ASSERT_TRUE(db.ok()) << db.message;
    for (const Indices& cl : db.clusters) EXPECT_TRUE(all_valid(cl));
    const Clusters split = split_surface_breaks(c, db);
    for (const Indices& cl : split.clusters) EXPECT_TRUE(all_valid(cl));
  }
  FarthestPointParams fp;
  fp.count = 50;
  const FarthestPointResult s = farthest_point_sampling(c, all, fp);
  EXPECT_TRUE(all_valid(s.indices));
  EXPECT_TRUE(std::isfinite(s.last_distance_m));
  const UnitSphereResult u = normalise_unit_sphere(c, all);
  ASSERT_TRUE(u.ok());
  EXPECT_TRUE(u.centroid.allFinite());
  EXPECT_EQ(u.points.size(), c.count_valid());

  // A cloud of nothing but NaN and infinite points.
  const PointCloud none = cloud_of({{kNaN, kNaN, kNaN}, {kInf, 0, 1}, {0, -kInf, 1}, {0, 0, kNaN}});
  EXPECT_EQ(clip_z(none).reason, Reason::nothing_found);
  EXPECT_EQ(clip_z(none).message, "clip_z: no valid point within the z range");
  EXPECT_EQ(fit_plane(none).reason, Reason::too_few_points);
  EXPECT_EQ(farthest_point_sampling(none, all_of(none)).message, "farthest_point_sampling: no valid input point");
  EXPECT_EQ(normalise_unit_sphere(none).message, "normalise_unit_sphere: no valid input point");
  const PreprocessResult pre = preprocess(none);
  EXPECT_EQ(pre.reason, Reason::too_few_points);
  EXPECT_EQ(pre.message, "preprocess: clip_z: no valid point within the z range");
}

TEST(DegenerateSegment, EmptyInputsAndEmptyClusterSets) {
  const PointCloud empty;
  EXPECT_EQ(clip_z(empty).reason, Reason::nothing_found);
  EXPECT_EQ(fit_plane(empty).reason, Reason::too_few_points);
  EXPECT_EQ(fit_plane(empty).message, "fit_plane: 0 valid points, a plane needs at least 3");
  EXPECT_EQ(remove_plane(empty, Plane{}).reason, Reason::nothing_found);
  EXPECT_EQ(radius_filter(empty, Indices{}).message, "radius_filter: no input points");
  EXPECT_EQ(dbscan(empty, Indices{}).reason, Reason::too_few_points);
  EXPECT_EQ(dbscan(empty, Indices{}).message, "dbscan: no input points");
  EXPECT_EQ(farthest_point_sampling(empty, Indices{}).reason, Reason::too_few_points);
  EXPECT_EQ(preprocess(empty).reason, Reason::too_few_points);

  // An empty cluster set through the cluster operations: an empty result, no error.
  const PointCloud c = cloud_of(square(30));
  const Clusters none;
  const Clusters split = split_surface_breaks(c, none);
  EXPECT_EQ(split.size(), 0u);
  Clusters merged;
  merge_occluded_parts(c, none, OcclusionMergeParams{}, merged);
  EXPECT_EQ(merged.size(), 0u);
  // DBSCAN's own "no cluster" result passes through both with its reason and message.
  DbscanParams dp;
  dp.min_cluster_points = 100000;
  const Clusters no_cluster = dbscan(c, all_of(c), dp);
  ASSERT_EQ(no_cluster.reason, Reason::nothing_found);
  expect_contains(no_cluster.message, "dbscan: no cluster of at least 100000");
  const Clusters split2 = split_surface_breaks(c, no_cluster);
  EXPECT_EQ(split2.reason, Reason::nothing_found);
  EXPECT_EQ(split2.noise, no_cluster.noise);
  merge_occluded_parts(c, no_cluster, OcclusionMergeParams{}, merged);
  EXPECT_EQ(merged.reason, Reason::nothing_found);
  EXPECT_EQ(merged.size(), 0u);
  // Clusters that are empty vectors (a caller's own set): skipped, not a crash.
  Clusters hollow;
  hollow.clusters.resize(3);
  EXPECT_NO_THROW(split_surface_breaks(c, hollow));
  EXPECT_NO_THROW(merge_occluded_parts(c, hollow, OcclusionMergeParams{}, merged));
}

TEST(DegenerateSegment, IdenticalAndCollinearPointsThroughTheClusterStages) {
  // 2000 identical points: one DBSCAN cluster; FPS selects distinct indices at distance 0; the unit
  // sphere has radius 0 (a result, not a division by zero).
  const PointCloud same = cloud_of(identical(2000));
  const Clusters db = dbscan(same, all_of(same));
  ASSERT_EQ(db.size(), 1u);
  EXPECT_EQ(db.clusters[0].size(), 2000u);
  const Clusters split = split_surface_breaks(same, db);
  EXPECT_EQ(split.size(), 1u);
  FarthestPointParams fp;
  fp.count = 10;
  const FarthestPointResult s = farthest_point_sampling(same, all_of(same), fp);
  ASSERT_EQ(s.indices.size(), 10u);
  EXPECT_EQ(s.last_distance_m, 0.0f);
  // Ten distinct points: a selected point is never selected again, also when every remaining point
  // coincides with one (it once picked the first input position over and over).
  EXPECT_EQ(std::set<std::uint32_t>(s.indices.begin(), s.indices.end()).size(), 10u);
  // Five places, 100 copies of each: the first five selected cover the five places, then copies.
  std::vector<Eigen::Vector3f> copies;
  for (int k = 0; k < 500; ++k) copies.emplace_back(0.1f * static_cast<float>(k % 5), 0.0f, 1.0f);
  const PointCloud dup = cloud_of(copies);
  fp.count = 20;
  for (int threads : {1, 2}) {
    fp.threads = threads;
    const FarthestPointResult d = farthest_point_sampling(dup, all_of(dup), fp);
    ASSERT_EQ(d.indices.size(), 20u);
    EXPECT_EQ(std::set<std::uint32_t>(d.indices.begin(), d.indices.end()).size(), 20u);
    std::set<std::uint32_t> places;
    for (std::size_t k = 0; k < 5; ++k) places.insert(d.indices[k] % 5);
    EXPECT_EQ(places.size(), 5u);
  }
  const UnitSphereResult u = normalise_unit_sphere(same);
  EXPECT_EQ(u.reason, Reason::too_few_points);
  EXPECT_EQ(u.message, "normalise_unit_sphere: all 2000 points coincide (radius 0)");
  const RadiusFilterResult f = radius_filter(same, all_of(same));
  EXPECT_EQ(f.kept.size(), 2000u);

  // Collinear points: DBSCAN chains them into one cluster; the surface-break split (through the
  // virtual pixel grid of an unorganised cloud, where a line is a single row) keeps them.
  const PointCloud line = cloud_of(collinear(3000));
  const Clusters dl = dbscan(line, all_of(line));
  ASSERT_EQ(dl.size(), 1u);
  const Clusters sl = split_surface_breaks(line, dl);
  std::size_t total = 0;
  for (const Indices& cl : sl.clusters) total += cl.size();
  EXPECT_EQ(total + sl.noise.size(), 3000u);
}

TEST(DegenerateSegment, ProjectionOfCollinearPointsWithAFarPointStaysWithinMaxPixels) {
  // Points on one line of constant y / z (a single image row), closely spaced, and one of them far
  // out along the line: the virtual image once took its width from the spacing and skipped the
  // max_pixels limit for a single row (about 10^9 x 2 pixels here: gigabytes), and the first guess
  // of its grid cells overflowed a 64-bit integer (undefined behaviour).
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 1000; ++i) points.emplace_back(1e-6f * static_cast<float>(i), 0.0f, 1.0f);
  points.emplace_back(1000.0f, 0.0f, 1.0f);
  points.emplace_back(1.0f, 0.0f, 1e-12f);  // x / z = 1e12
  const PointCloud c = cloud_of(points);
  ProjectionParams pp;
  OrganisedProjection out;
  organise_by_projection(c, all_of(c), pp, out);
  ASSERT_TRUE(out.ok()) << out.message;
  EXPECT_LE(static_cast<std::size_t>(out.cloud.width) * out.cloud.height, pp.max_pixels);
  EXPECT_LE(out.cloud.width, 65535u);
  EXPECT_GE(out.cloud.height, 2u);
  for (std::uint32_t pix : out.pixel_of) EXPECT_TRUE(pix == OrganisedProjection::kNone || pix < out.cloud.size());
  // A focal length given by the caller that would make a huge image is reduced the same way.
  pp.focal_px = 1e12;
  organise_by_projection(c, all_of(c), pp, out);
  EXPECT_LE(static_cast<std::size_t>(out.cloud.width) * out.cloud.height, pp.max_pixels);
  // And the split of those points as one cluster runs on that bounded grid.
  Clusters one;
  one.clusters.push_back(all_of(c));
  EXPECT_NO_THROW(split_surface_breaks(c, one));
}

TEST(DegenerateSegment, OrganisedCloudOfIdenticalOrInvalidPixels) {
  // An organised 64 x 48 cloud whose valid pixels all hold the same point, and one with no valid
  // pixel: no plane (a result), and the focal length estimate falls back (0 = unknown).
  PointCloud same;
  same.width = 64;
  same.height = 48;
  same.x.assign(64 * 48, 0.1f);
  same.y.assign(64 * 48, 0.1f);
  same.z.assign(64 * 48, 1.0f);
  EXPECT_EQ(estimate_focal_px(same), 0.0);
  EXPECT_EQ(fit_plane(same).reason, Reason::no_plane_found);
  const PreprocessResult r = preprocess(same);
  EXPECT_EQ(r.reason, Reason::no_plane_found);
  expect_contains(r.message, "preprocess: fit_plane: the best of");
  const Clusters db = dbscan(same, all_of(same));
  EXPECT_EQ(db.size(), 1u);
  EXPECT_NO_THROW(split_surface_breaks(same, db));

  PointCloud invalid = same;
  invalid.x.assign(64 * 48, kNaN);
  EXPECT_EQ(estimate_focal_px(invalid), 0.0);
  EXPECT_EQ(preprocess(invalid).reason, Reason::too_few_points);
  EXPECT_EQ(dbscan(invalid, all_of(invalid)).reason, Reason::nothing_found);
}
