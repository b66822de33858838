// Determinism (DESIGN.md: "every randomised algorithm takes a seed; same seed and input
// give the same output, whatever the thread count"): each algorithm of the segment stage that is
// randomised or multi-threaded, and the plane locator built on them, run with 1 and 2 threads (and
// 3 where the work splits unevenly) on the same input and seed, compared bit for bit; a different
// seed gives a different result where the seed matters. The inputs are large enough that every
// parallel path really runs in parallel (more chunks than threads); scripts/sanitize.sh also runs
// these under ThreadSanitizer.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/filter.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "pose6d/segment/plane.hpp"
#include "pose6d/segment/sampling.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"
#include "scenes.hpp"

using namespace pose6d;
using namespace pose6d::estimate;
using namespace pose6d::segment;

namespace {

std::uint32_t bits(float v) {
  std::uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// Bit-identical planes (normal and d).
void expect_same_plane(const Plane& a, const Plane& b) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a.normal[k]), bits(b.normal[k])) << "normal[" << k << "]";
  EXPECT_EQ(bits(a.d), bits(b.d));
}

bool same_plane(const Plane& a, const Plane& b) {
  return std::memcmp(a.normal.data(), b.normal.data(), 3 * sizeof(float)) == 0 && bits(a.d) == bits(b.d);
}

void expect_same(const PlaneFitResult& a, const PlaneFitResult& b) {
  EXPECT_EQ(a.reason, b.reason);
  expect_same_plane(a.plane, b.plane);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.sample_size, b.sample_size);
  EXPECT_EQ(a.sample_inliers, b.sample_inliers);
  EXPECT_EQ(a.refit_inliers, b.refit_inliers);
  EXPECT_EQ(bits(a.rms_m), bits(b.rms_m));
}

void expect_same(const Clusters& a, const Clusters& b) {
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.clusters, b.clusters);
  EXPECT_EQ(a.noise, b.noise);
}

// Bit-identical matrices (poses): the 16 doubles compared as bytes.
bool same_matrix(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), 16 * sizeof(double)) == 0;
}

Indices valid_of(const PointCloud& c) {
  Indices idx;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.valid(i)) idx.push_back(static_cast<std::uint32_t>(i));
  return idx;
}

// Three boxes on a floor, one of them standing on another, with 1 mm depth noise: an organised
// 640 x 480 cloud (about 300,000 valid points: 10 point chunks of the plane fit, 75 of DBSCAN).
const test::Scene& boxes_scene() {
  static const test::Scene s = [] {
    test::SceneParams sp;
    sp.noise_m = 0.001;
    sp.seed = 5;
    return test::render({{Eigen::Vector3d(0, 0, 0.03), Eigen::Vector3d(0.24, 0.18, 0.06), 0.3},
                         {Eigen::Vector3d(0.01, 0.0, 0.11), Eigen::Vector3d(0.08, 0.06, 0.10), 0.9},
                         {Eigen::Vector3d(-0.25, 0.2, 0.05), Eigen::Vector3d(0.1, 0.1, 0.1), 0.2}},
                        sp);
  }();
  return s;
}


}  // namespace

TEST(Determinism, FitPlaneSameSeedAnyThreadsOtherSeedOtherHypotheses) {
  const PointCloud& cloud = boxes_scene().cloud;
  PlaneFitParams p;
  p.confidence = 1.0;       // every one of the 400 hypotheses: 25 chunks for the threads to share
  p.max_iterations = 400;
  p.refit_sample_size = 0;  // the refit on every point: 10 chunks of moments
  p.seed = 17;
  p.threads = 1;
  const PlaneFitResult one = fit_plane(cloud, p);
  ASSERT_TRUE(one.ok()) << one.message;
  for (int threads : {2, 3}) {
    p.threads = threads;
    SCOPED_TRACE(threads);
    expect_same(one, fit_plane(cloud, p));
  }
  // The indexed overload and adaptive stopping (its stop decision is taken chunk by chunk in order).
  const Indices all = valid_of(cloud);
  p.confidence = 0.999;
  p.refit_sample_size = 20000;
  p.threads = 1;
  const PlaneFitResult adaptive = fit_plane(cloud, all, p);
  p.threads = 2;
  expect_same(adaptive, fit_plane(cloud, all, p));

  // Another seed draws another subset and other hypotheses: without the refit the plane is the best
  // hypothesis itself, which is then another one.
  p.refit_rounds = 0;
  p.threads = 2;
  const PlaneFitResult a = fit_plane(cloud, p);
  p.seed = 18;
  const PlaneFitResult b = fit_plane(cloud, p);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_FALSE(same_plane(a.plane, b.plane));
}

TEST(Determinism, RemovePlaneAnyThreads) {
  const test::Scene& s = boxes_scene();
  Plane floor;
  floor.normal = s.floor_normal_cam.cast<float>();
  floor.d = static_cast<float>(s.floor_d);
  PlaneRemovalParams p;
  p.max_height_m = 0.15;  // some points dropped above, so every output is exercised
  p.threads = 1;
  const PlaneRemovalResult one = remove_plane(s.cloud, floor, p);
  ASSERT_TRUE(one.ok());
  ASSERT_GT(one.dropped, 0u);
  for (int threads : {2, 3}) {
    p.threads = threads;
    PlaneRemovalResult other;
    remove_plane(s.cloud, valid_of(s.cloud), floor, p, other);
    EXPECT_EQ(other.plane, one.plane) << threads;
    EXPECT_EQ(other.rest, one.rest) << threads;
    EXPECT_EQ(other.dropped, one.dropped) << threads;
  }
}

TEST(Determinism, RadiusFilterOrganisedAndGridAnyThreads) {
  const test::Scene& s = boxes_scene();
  const Indices above = above_floor(s);
  const PointCloud flat = test::drop_invalid(s.cloud);
  const Indices flat_all = valid_of(flat);
  for (bool organised : {true, false}) {
    SCOPED_TRACE(organised ? "organised" : "grid");
    const PointCloud& cloud = organised ? s.cloud : flat;
    const Indices& idx = organised ? above : flat_all;
    RadiusFilterParams p;
    p.min_neighbours = 6;
    p.threads = 1;
    const RadiusFilterResult one = radius_filter(cloud, idx, p);
    ASSERT_TRUE(one.ok()) << one.message;
    for (int threads : {2, 3}) {
      p.threads = threads;
      const RadiusFilterResult other = radius_filter(cloud, idx, p);
      EXPECT_EQ(other.kept, one.kept) << threads;
      EXPECT_EQ(other.removed, one.removed) << threads;
    }
  }
}

TEST(Determinism, DbscanOrganisedAndGridAnyThreads) {
  const test::Scene& s = boxes_scene();
  const Indices above = above_floor(s);
  // The grid path on the same points unorganised (the floor would join everything into one).
  PointCloud flat;
  for (std::uint32_t i : above) {
    flat.x.push_back(s.cloud.x[i]);
    flat.y.push_back(s.cloud.y[i]);
    flat.z.push_back(s.cloud.z[i]);
  }
  flat.width = static_cast<std::uint32_t>(flat.x.size());
  const Indices flat_all = valid_of(flat);
  for (bool organised : {true, false}) {
    SCOPED_TRACE(organised ? "organised" : "grid");
    const PointCloud& cloud = organised ? s.cloud : flat;
    const Indices& idx = organised ? above : flat_all;
    DbscanParams p;
    p.threads = 1;
    const Clusters one = dbscan(cloud, idx, p);
    ASSERT_TRUE(one.ok()) << one.message;
    ASSERT_GE(one.size(), 2u);
    for (int threads : {2, 3}) {
      p.threads = threads;
      Clusters other;
      dbscan(cloud, idx, p, other);
      expect_same(one, other);
    }
  }
}

TEST(Determinism, SurfaceBreaksOrganisedAndProjectedAnyThreads) {
  const test::Scene& s = boxes_scene();
  const Clusters db = dbscan(s.cloud, above_floor(s), DbscanParams{});
  ASSERT_TRUE(db.ok());
  SurfaceBreakParams p;
  p.threads = 1;
  const Clusters one = split_surface_breaks(s.cloud, db, p);
  ASSERT_GT(one.size(), db.size()) << "the stacked boxes must be split for this test to mean anything";
  for (int threads : {2, 3}) {
    p.threads = threads;
    SCOPED_TRACE(threads);
    expect_same(one, split_surface_breaks(s.cloud, db, p));
  }
  // Unorganised: through the virtual pixel grid.
  const PointCloud flat = test::drop_invalid(s.cloud);
  DbscanParams dg;
  dg.threads = 2;
  const Clusters dbf = dbscan(flat, valid_of(flat), dg);
  p.threads = 1;
  const Clusters f1 = split_surface_breaks(flat, dbf, p);
  p.threads = 2;
  expect_same(f1, split_surface_breaks(flat, dbf, p));
}

TEST(Determinism, OcclusionMergeSameSeedSameResult) {
  // The occlusion test of test_cluster.cpp: a flat box cut in two by a tall one in front of it.
  // merge_occluded_parts takes a seed (each cluster's RANSAC plane) but no threads: the same seed
  // gives the same result, run after run and after other work on the thread (scratch buffers).
  const test::Scene s = test::occluded_flat_box_scene();
  const Clusters split = split_surface_breaks(s.cloud, dbscan(s.cloud, above_floor(s), DbscanParams{}));
  OcclusionMergeParams p;
  p.seed = 99;
  Clusters a, b, c;
  merge_occluded_parts(s.cloud, split, p, a);
  ASSERT_EQ(a.size() + 1, split.size()) << "the two parts must be joined for this test to mean anything";
  (void)fit_plane(boxes_scene().cloud);  // other work in between
  merge_occluded_parts(s.cloud, split, p, b);
  expect_same(a, b);
  // The merge's decision does not hinge on the seed: another one joins the same parts.
  p.seed = 100;
  merge_occluded_parts(s.cloud, split, p, c);
  expect_same(a, c);
}

TEST(Determinism, FarthestPointSamplingAnyThreadsOtherSeedOtherStart) {
  // 100,000 points: above the 4 x 8192 points from which FPS runs its passes in parallel.
  const PointCloud flat = test::drop_invalid(boxes_scene().cloud);
  Indices idx = valid_of(flat);
  ASSERT_GT(idx.size(), 100000u);
  idx.resize(100000);
  FarthestPointParams p;
  p.count = 256;
  p.seed = 3;
  p.threads = 1;
  const FarthestPointResult one = farthest_point_sampling(flat, idx, p);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one.indices.size(), 256u);
  for (int threads : {2, 3}) {
    p.threads = threads;
    const FarthestPointResult other = farthest_point_sampling(flat, idx, p);
    EXPECT_EQ(other.indices, one.indices) << threads;
    EXPECT_EQ(bits(other.last_distance_m), bits(one.last_distance_m)) << threads;
  }
  p.seed = 4;
  const FarthestPointResult reseeded = farthest_point_sampling(flat, idx, p);
  EXPECT_NE(reseeded.indices[0], one.indices[0]);
  EXPECT_NE(reseeded.indices, one.indices);
}

TEST(Determinism, PreprocessChainAnyThreadsOtherSeedOtherPlaneSample) {
  const PointCloud& cloud = boxes_scene().cloud;
  PreprocessParams p = PreprocessParams::standard();
  p.seed = 7;
  p.threads = 1;
  const PreprocessResult one = preprocess(cloud, p);
  ASSERT_TRUE(one.ok()) << one.message;
  ASSERT_GE(one.objects.size(), 3u);
  p.threads = 2;
  PreprocessResult two;
  preprocess(cloud, p, two);
  EXPECT_EQ(two.reason, one.reason);
  EXPECT_EQ(two.clip.indices, one.clip.indices);
  expect_same(one.plane, two.plane);
  EXPECT_EQ(two.removal.plane, one.removal.plane);
  EXPECT_EQ(two.removal.rest, one.removal.rest);
  EXPECT_EQ(two.filter.kept, one.filter.kept);
  expect_same(one.dbscan, two.dbscan);
  expect_same(one.pieces, two.pieces);
  expect_same(one.objects, two.objects);

  p.seed = 8;
  const PreprocessResult reseeded = preprocess(cloud, p);
  ASSERT_TRUE(reseeded.ok());
  EXPECT_FALSE(reseeded.plane.sample_inliers == one.plane.sample_inliers &&
               reseeded.plane.iterations == one.plane.iterations && same_plane(reseeded.plane.plane, one.plane.plane));
}

TEST(Determinism, PlaneLocatorOnASyntheticD435FrameAnyThreads) {
  // A noisy D435 tabletop frame of three primitives; every threaded stage of the locator (plane
  // fit, removal, DBSCAN, surface breaks) with 1 and 2 threads: the same poses, bit for bit.
  synth::SynthParams sp;
  sp.tabletop.objects = 3;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.seed = 21;
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(21);
  synth::FrameGenerator generator(models, sp);
  synth::SynthFrame frame;
  generator.make(0, 0, frame, false);

  const auto locate_with = [&](int threads, std::uint64_t seed, LocateResult& r, bool refit = true) {
    LocateParams params;
    params.threads = threads;  // every stage of the chain
    params.segment.seed = seed;
    params.segment.workspace.refit_on_piece = refit;
    PlaneLocator locator(params);
    locator.locate(frame.depth, sp.camera, frame.T_world_cam, {}, r);
  };
  LocateResult one, two;
  locate_with(1, 5, one);
  locate_with(2, 5, two);
  ASSERT_TRUE(one.ok()) << one.message;
  ASSERT_FALSE(one.objects.empty());
  EXPECT_EQ(two.reason, one.reason);
  expect_same_plane(one.plane, two.plane);
  EXPECT_EQ(two.plane_indices, one.plane_indices);
  ASSERT_EQ(two.objects.size(), one.objects.size());
  for (std::size_t k = 0; k < one.objects.size(); ++k) {
    const LocatedObject &a = one.objects[k], &b = two.objects[k];
    EXPECT_TRUE(same_matrix(a.T_cam_obj, b.T_cam_obj)) << "object " << k;
    ASSERT_TRUE(a.T_world_obj && b.T_world_obj);
    EXPECT_TRUE(same_matrix(*a.T_world_obj, *b.T_world_obj)) << "object " << k;
    EXPECT_EQ(bits(a.length), bits(b.length));
    EXPECT_EQ(bits(a.width), bits(b.width));
    EXPECT_EQ(bits(a.height), bits(b.height));
    EXPECT_EQ(a.indices, b.indices);
  }
  // Another seed: another RANSAC subset and refit sample, so a (slightly) different plane. The
  // support's refit on its own piece (refit_support_plane) ends in a least-squares plane of the
  // piece, whatever sample found it, so the seed shows with the refit off.
  LocateResult seeded, reseeded;
  locate_with(2, 5, seeded, false);
  locate_with(2, 6, reseeded, false);
  ASSERT_TRUE(reseeded.ok());
  EXPECT_FALSE(same_plane(reseeded.plane, seeded.plane));
}
