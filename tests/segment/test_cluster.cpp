// Radius outlier filter ([PointNetGrasp] Algorithm 2), DBSCAN (its Algorithm 3), the surface-break
// split and the occlusion merge, on synthetic clouds with known answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/filter.hpp"
#include "pose6d/segment/plane.hpp"
#include "scenes.hpp"

using namespace pose6d;
using namespace pose6d::segment;

namespace {

Indices all_indices(const PointCloud& c) {
  Indices idx;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) idx.push_back(static_cast<std::uint32_t>(i));
  return idx;
}

// Gaussian blobs (sigma 1 cm) of `n` points around each centre, then `specks` isolated points far
// from everything.
PointCloud blobs(const std::vector<Eigen::Vector3f>& centres, int n, int specks, std::uint32_t seed = 4) {
  PointCloud c;
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, 0.01f);
  for (const auto& m : centres) {
    for (int i = 0; i < n; ++i) {
      c.x.push_back(m.x() + g(rng));
      c.y.push_back(m.y() + g(rng));
      c.z.push_back(m.z() + g(rng));
    }
  }
  for (int i = 0; i < specks; ++i) {
    c.x.push_back(2.0f + 0.3f * static_cast<float>(i));
    c.y.push_back(-1.0f);
    c.z.push_back(3.0f);
  }
  c.width = static_cast<std::uint32_t>(c.x.size());
  return c;
}

// Plain O(n^2) DBSCAN with the same border rule (nearest core point), for checking the grid one.
std::vector<int> reference_dbscan(const PointCloud& c, float eps, int min_points) {
  const std::size_t n = c.size();
  std::vector<std::vector<std::uint32_t>> nb(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const float dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j], dz = c.z[i] - c.z[j];
      if (dx * dx + dy * dy + dz * dz <= eps * eps) nb[i].push_back(static_cast<std::uint32_t>(j));
    }
  std::vector<int> label(n, -1);
  std::vector<char> core(n);
  for (std::size_t i = 0; i < n; ++i) core[i] = static_cast<int>(nb[i].size()) >= min_points;
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!core[i] || label[i] >= 0) continue;
    std::vector<std::uint32_t> stack{static_cast<std::uint32_t>(i)};
    label[i] = next;
    while (!stack.empty()) {
      const std::uint32_t p = stack.back();
      stack.pop_back();
      for (std::uint32_t q : nb[p])
        if (core[q] && label[q] < 0) {
          label[q] = next;
          stack.push_back(q);
        }
    }
    ++next;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (core[i]) continue;
    float best = INFINITY;
    for (std::uint32_t q : nb[i]) {
      if (!core[q]) continue;
      const float dx = c.x[i] - c.x[q], dy = c.y[i] - c.y[q], dz = c.z[i] - c.z[q];
      const float d = dx * dx + dy * dy + dz * dz;
      if (d < best) {
        best = d;
        label[i] = label[q];
      }
    }
  }
  return label;
}

// Every point's cluster id in `cl` (-1 = noise).
std::vector<int> labels_of(const Clusters& cl, std::size_t n) {
  std::vector<int> l(n, -1);
  for (std::size_t k = 0; k < cl.clusters.size(); ++k)
    for (std::uint32_t i : cl.clusters[k]) l[i] = static_cast<int>(k);
  return l;
}

// True when two labelings are the same partition (up to renumbering).
bool same_partition(const std::vector<int>& a, const std::vector<int>& b) {
  std::map<int, int> ab, ba;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if ((a[i] < 0) != (b[i] < 0)) return false;
    if (a[i] < 0) continue;
    if (!ab.count(a[i])) ab[a[i]] = b[i];
    if (!ba.count(b[i])) ba[b[i]] = a[i];
    if (ab[a[i]] != b[i] || ba[b[i]] != a[i]) return false;
  }
  return true;
}

// Ground-truth pixel lists of a scene: label -> ascending indices.
std::map<int, Indices> truth_sets(const test::Scene& s) {
  std::map<int, Indices> t;
  for (std::size_t i = 0; i < s.truth.size(); ++i)
    if (s.truth[i] >= 0) t[s.truth[i]].push_back(static_cast<std::uint32_t>(i));
  return t;
}

// What stands on the floor of a scene: the points more than 1 cm above the true floor.
double best_iou(const Clusters& cl, const Indices& truth) {
  double best = 0;
  for (const Indices& c : cl.clusters) best = std::max(best, test::iou(c, truth));
  return best;
}

}  // namespace

// ---- radius filter ------------------------------------------------------------------------------

TEST(RadiusFilter, RemovesIsolatedPointsKeepsDenseOnes) {
  const PointCloud c = blobs({{0, 0, 1}, {0.3f, 0, 1}}, 500, 5);
  RadiusFilterParams p;
  p.radius_m = 0.01;
  p.min_neighbours = 3;
  const RadiusFilterResult r = radius_filter(c, all_indices(c), p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.kept.size() + r.removed.size(), c.size());
  // The five specks are 30 cm apart: all removed.
  for (std::uint32_t i = 1000; i < 1005; ++i) {
    EXPECT_TRUE(std::binary_search(r.removed.begin(), r.removed.end(), i)) << i;
  }
  // The blobs' cores (within 1.5 sigma of the centre) are all kept.
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const float dx = c.x[i] - (i < 500 ? 0.0f : 0.3f), dy = c.y[i], dz = c.z[i] - 1.0f;
    if (dx * dx + dy * dy + dz * dz < 0.015f * 0.015f) {
      EXPECT_TRUE(std::binary_search(r.kept.begin(), r.kept.end(), i)) << i;
    }
  }
  // min_neighbours = 0 keeps everything; threads give the same output.
  p.min_neighbours = 0;
  EXPECT_EQ(radius_filter(c, all_indices(c), p).kept.size(), c.size());
  p.min_neighbours = 3;
  p.threads = 2;
  const RadiusFilterResult r2 = radius_filter(c, all_indices(c), p);
  EXPECT_EQ(r2.kept, r.kept);
}

TEST(RadiusFilter, OrganisedWindowMatchesTheGridOnADepthFrame) {
  // A box on a floor with flying pixels added: the organised search and the 3D grid agree on the
  // floor and box (the 5 x 5 window covers a 1 cm ball at this range), and both drop the specks.
  test::Scene s = test::render({{Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.2, 0.12, 0.1), 0.4}});
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> pick(0, s.cloud.size() - 1);
  std::vector<std::uint32_t> flying;
  for (int k = 0; k < 200; ++k) {
    const std::size_t i = pick(rng);
    if (!s.cloud.valid(i)) continue;
    s.cloud.z[i] *= 0.8f;  // pulled 20 % towards the camera, away from every surface
    s.cloud.x[i] *= 0.8f;
    s.cloud.y[i] *= 0.8f;
    flying.push_back(static_cast<std::uint32_t>(i));
  }
  const Indices idx = all_indices(s.cloud);
  RadiusFilterParams p;
  const RadiusFilterResult org = radius_filter(s.cloud, idx, p);
  p.neighbourhood.use_organisation = false;
  const RadiusFilterResult grid = radius_filter(s.cloud, idx, p);
  for (std::uint32_t i : flying) {
    EXPECT_TRUE(std::binary_search(org.removed.begin(), org.removed.end(), i));
    EXPECT_TRUE(std::binary_search(grid.removed.begin(), grid.removed.end(), i));
  }
  // On the surfaces they differ by a handful of points at most (the window is a subset of the ball).
  const double agree = test::iou(org.kept, grid.kept);
  EXPECT_GT(agree, 0.999) << org.kept.size() << " vs " << grid.kept.size();
}

TEST(RadiusFilter, ResultsAndErrors) {
  PointCloud c;
  c.x = {0};
  c.y = {0};
  c.z = {1};
  c.width = 1;
  EXPECT_EQ(radius_filter(c, Indices{}).reason, Reason::too_few_points);
  EXPECT_EQ(radius_filter(c, Indices{0}).reason, Reason::nothing_found);
  RadiusFilterParams p;
  p.radius_m = 0;
  EXPECT_THROW(radius_filter(c, Indices{0}, p), InvalidArgument);
  p = {};
  p.radius_m = NAN;
  EXPECT_THROW(radius_filter(c, Indices{0}, p), InvalidArgument);
  p = {};
  p.min_neighbours = -1;
  EXPECT_THROW(radius_filter(c, Indices{0}, p), InvalidArgument);
  p = {};
  p.neighbourhood.max_window_px = 0;
  EXPECT_THROW(radius_filter(c, Indices{0}, p), InvalidArgument);
}

// ---- DBSCAN ---------------------------------------------------------------------------------------

TEST(Dbscan, TwoSeparatedBlobsAreTwoClustersAndSpecksAreNoise) {
  const PointCloud c = blobs({{0, 0, 1}, {0.3f, 0, 1}}, 800, 4);
  DbscanParams p;
  p.eps_m = 0.02;
  p.min_points = 10;
  const Clusters cl = dbscan(c, all_indices(c), p);
  ASSERT_TRUE(cl.ok()) << cl.message;
  ASSERT_EQ(cl.size(), 2u);
  // Each cluster lies in one blob and holds nearly all of it.
  for (const Indices& k : cl.clusters) {
    const bool first = k.front() < 800;
    for (std::uint32_t i : k) EXPECT_EQ(i < 800, first);
    EXPECT_GT(k.size(), 760u);
    EXPECT_TRUE(std::is_sorted(k.begin(), k.end()));
  }
  EXPECT_GE(cl.clusters[0].size(), cl.clusters[1].size());
  for (std::uint32_t i = 1600; i < 1604; ++i) {
    EXPECT_TRUE(std::binary_search(cl.noise.begin(), cl.noise.end(), i));
  }
}

TEST(Dbscan, GridDbscanIsExactDbscan) {
  // Against the O(n^2) definition on a cloud with blobs touching at their fringes and scattered noise.
  PointCloud c = blobs({{0, 0, 1}, {0.05f, 0, 1}, {0.2f, 0.1f, 1.0f}}, 300, 0, 8);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> u(-0.1f, 0.3f);
  for (int i = 0; i < 150; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(1.0f + 0.5f * u(rng));
  }
  c.width = static_cast<std::uint32_t>(c.x.size());
  for (float eps : {0.008f, 0.015f, 0.03f}) {
    for (int min_points : {1, 4, 12}) {
      DbscanParams p;
      p.eps_m = eps;
      p.min_points = min_points;
      const Clusters cl = dbscan(c, all_indices(c), p);
      const std::vector<int> ref = reference_dbscan(c, eps, min_points);
      EXPECT_TRUE(same_partition(labels_of(cl, c.size()), ref)) << "eps " << eps << " min_points " << min_points;
    }
  }
}

TEST(Dbscan, DeterministicWhateverTheThreadCount) {
  const PointCloud c = blobs({{0, 0, 1}, {0.3f, 0, 1}, {0, 0.3f, 1}}, 6000, 10, 6);
  DbscanParams p;
  const Clusters one = dbscan(c, all_indices(c), p);
  p.threads = 2;
  const Clusters two = dbscan(c, all_indices(c), p);
  EXPECT_EQ(one.clusters, two.clusters);
  EXPECT_EQ(one.noise, two.noise);

  test::Scene s = test::render({{Eigen::Vector3d(0, 0, 0.05), Eigen::Vector3d(0.2, 0.12, 0.1), 0.4}},
                               {640, 480, 525, 525, 319.5, 239.5, 0.9, 0.8, {0, 0, 0.05}, 0.6, 0.001, 3});
  const Indices above = above_floor(s);
  p.threads = 1;
  const Clusters o1 = dbscan(s.cloud, above, p);
  p.threads = 2;
  const Clusters o2 = dbscan(s.cloud, above, p);
  EXPECT_EQ(o1.clusters, o2.clusters);
}

TEST(Dbscan, OrganisedCloudTwoBoxesTwoClusters) {
  test::Scene s = test::render({{Eigen::Vector3d(-0.15, 0, 0.05), Eigen::Vector3d(0.1, 0.1, 0.1), 0.0},
                                {Eigen::Vector3d(0.15, 0.05, 0.04), Eigen::Vector3d(0.12, 0.08, 0.08), 0.7}});
  const Indices above = above_floor(s);
  const Clusters cl = dbscan(s.cloud, above, DbscanParams{});
  ASSERT_EQ(cl.size(), 2u);
  const auto truth = truth_sets(s);
  // Each box is one cluster; only its bottom centimetre (removed with the floor) is missing.
  EXPECT_GT(best_iou(cl, truth.at(1)), 0.85);
  EXPECT_GT(best_iou(cl, truth.at(2)), 0.85);
  // The same through the grid path.
  DbscanParams g;
  g.neighbourhood.use_organisation = false;
  const Clusters cg = dbscan(s.cloud, above, g);
  ASSERT_EQ(cg.size(), 2u);
  EXPECT_GT(test::iou(cg.clusters[0], cl.clusters[0]), 0.99);
}

TEST(Dbscan, ResultsAndErrors) {
  const PointCloud c = blobs({{0, 0, 1}}, 20, 0);
  EXPECT_EQ(dbscan(c, Indices{}).reason, Reason::too_few_points);
  DbscanParams p;
  p.min_cluster_points = 1000;
  const Clusters none = dbscan(c, all_indices(c), p);
  EXPECT_EQ(none.reason, Reason::nothing_found);
  EXPECT_EQ(none.noise.size(), c.size());
  for (double eps : {0.0, -1.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    DbscanParams bad;
    bad.eps_m = eps;
    try {
      dbscan(c, all_indices(c), bad);
      ADD_FAILURE() << "eps " << eps;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("DbscanParams.eps_m"), std::string::npos) << e.what();
    }
  }
  p = {};
  p.min_points = 0;
  EXPECT_THROW(dbscan(c, all_indices(c), p), InvalidArgument);
  p = {};
  p.neighbourhood.focal_px = NAN;
  EXPECT_THROW(dbscan(c, all_indices(c), p), InvalidArgument);
  EXPECT_THROW(dbscan(c, Indices{1000}), InvalidArgument);
}

// ---- surface breaks -----------------------------------------------------------------------------

namespace {

// A small box standing on a larger one, both on the floor; DBSCAN sees one object.
test::Scene stacked(double noise = 0.001) {
  test::SceneParams sp;
  sp.noise_m = noise;
  return test::render({{Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d(0.24, 0.18, 0.06), 0.3},
                       {Eigen::Vector3d(0.01, 0.0, 0.11), Eigen::Vector3d(0.08, 0.06, 0.10), 0.9}},
                      sp);
}

}  // namespace

TEST(SurfaceBreaks, SplitsStackedBoxesAtTheConcaveCrease) {
  const test::Scene s = stacked();
  const Indices above = above_floor(s);
  const Clusters db = dbscan(s.cloud, above, DbscanParams{});
  ASSERT_EQ(db.size(), 1u) << "the stacked boxes touch: DBSCAN alone cannot split them";
  const Clusters sp = split_surface_breaks(s.cloud, db);
  ASSERT_EQ(sp.size(), 2u);
  const auto truth = truth_sets(s);
  EXPECT_GT(best_iou(sp, truth.at(1)), 0.9);
  EXPECT_GT(best_iou(sp, truth.at(2)), 0.9);
  // Every point is kept.
  std::size_t total = 0;
  for (const Indices& c : sp.clusters) total += c.size();
  EXPECT_EQ(total, db.clusters[0].size());

  // Threads give the same pieces.
  SurfaceBreakParams p;
  p.threads = 2;
  EXPECT_EQ(split_surface_breaks(s.cloud, db, p).clusters, sp.clusters);

  // The unorganised cloud of the same frame (NaNs dropped) splits the same way through the virtual grid.
  std::vector<std::uint32_t> pixel_of;
  const PointCloud flat = test::drop_invalid(s.cloud, &pixel_of);
  std::vector<std::uint32_t> flat_of_pixel(s.cloud.size(), 0xFFFFFFFFu);
  for (std::size_t k = 0; k < pixel_of.size(); ++k) flat_of_pixel[pixel_of[k]] = static_cast<std::uint32_t>(k);
  Clusters dbf;
  dbf.clusters.emplace_back();
  for (std::uint32_t i : db.clusters[0]) dbf.clusters[0].push_back(flat_of_pixel[i]);
  std::sort(dbf.clusters[0].begin(), dbf.clusters[0].end());
  const Clusters spf = split_surface_breaks(flat, dbf);
  ASSERT_EQ(spf.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    Indices back;
    for (std::uint32_t i : spf.clusters[k]) back.push_back(pixel_of[i]);
    EXPECT_GT(test::iou(back, sp.clusters[k]), 0.98);
  }
}

TEST(SurfaceBreaks, ConvexObjectsStayWhole) {
  // One box: convex edges only, no cut.
  const test::Scene s = test::render({{Eigen::Vector3d(0, 0, 0.06), Eigen::Vector3d(0.16, 0.1, 0.12), 0.5}},
                                     {640, 480, 525, 525, 319.5, 239.5, 0.8, 0.7, {0, 0, 0.05}, 0.6, 0.0015, 9});
  const Clusters db = dbscan(s.cloud, above_floor(s), DbscanParams{});
  ASSERT_EQ(db.size(), 1u);
  const Clusters sp = split_surface_breaks(s.cloud, db);
  EXPECT_EQ(sp.size(), 1u);
  EXPECT_EQ(sp.clusters[0], db.clusters[0]);
}

TEST(SurfaceBreaks, Errors) {
  const test::Scene s = stacked(0.0);
  const Clusters db = dbscan(s.cloud, above_floor(s), DbscanParams{});
  SurfaceBreakParams p;
  p.concave_angle_rad = 0;
  EXPECT_THROW(split_surface_breaks(s.cloud, db, p), InvalidArgument);
  p = {};
  p.normal_radius_m = NAN;
  EXPECT_THROW(split_surface_breaks(s.cloud, db, p), InvalidArgument);
  p = {};
  p.max_gap_m = -1;
  EXPECT_THROW(split_surface_breaks(s.cloud, db, p), InvalidArgument);
  // Empty input: nothing to split, no error.
  EXPECT_EQ(split_surface_breaks(s.cloud, Clusters{}).size(), 0u);
}

// ---- occlusion merge ----------------------------------------------------------------------------

TEST(OcclusionMerge, JoinsAFlatBoxSeenOnBothSidesOfAnOccluder) {
  // DBSCAN sees the long flat box as two parts, left and right of the tall box in front of it.
  const test::Scene s = test::occluded_flat_box_scene();
  const Clusters db = dbscan(s.cloud, above_floor(s), DbscanParams{});
  const Clusters split = split_surface_breaks(s.cloud, db);
  const auto truth = truth_sets(s);
  ASSERT_LT(best_iou(split, truth.at(1)), 0.8) << "the occluder must cut the flat box in two for this test";
  Clusters merged;
  merge_occluded_parts(s.cloud, split, OcclusionMergeParams{}, merged);
  EXPECT_GT(best_iou(merged, truth.at(1)), 0.85);
  EXPECT_GT(best_iou(merged, truth.at(2)), 0.85);
  EXPECT_EQ(merged.size() + 1, split.size());
}

TEST(OcclusionMerge, DoesNotJoinSeparateBoxesWithAGapBetween) {
  // Two flat boxes of the same height side by side with floor visible between them: the floor
  // behind the plane between them keeps them apart.
  const test::Scene s = test::render({{Eigen::Vector3d(-0.12, 0, 0.03), Eigen::Vector3d(0.12, 0.1, 0.06), 0.0},
                                      {Eigen::Vector3d(0.12, 0, 0.03), Eigen::Vector3d(0.12, 0.1, 0.06), 0.0}});
  const Indices above = above_floor(s);
  const Clusters db = dbscan(s.cloud, above, DbscanParams{});
  ASSERT_EQ(db.size(), 2u);
  Clusters merged;
  merge_occluded_parts(s.cloud, db, OcclusionMergeParams{}, merged);
  EXPECT_EQ(merged.size(), 2u);
}
