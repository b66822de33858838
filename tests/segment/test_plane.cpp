// z-clip, RANSAC plane ([PlaneIso] Algorithm 1) and plane removal.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/segment/clip.hpp"
#include "pose6d/segment/plane.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::segment;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A tilted plane patch (2 mm Gaussian noise) and uniform outliers in a box around it; the first
// `inliers` points are the plane's.
struct PlaneCloud {
  PointCloud cloud;
  Eigen::Vector3f normal;  // towards the origin
  float d = 0;
  std::size_t inliers = 0;
};

PlaneCloud plane_with_outliers(std::size_t inliers, std::size_t outliers, std::uint32_t seed = 3) {
  PlaneCloud pc;
  pc.normal = Eigen::Vector3f(0.1f, -0.7f, -0.7f).normalized();
  const Eigen::Vector3f centre(0.05f, 0.1f, 0.9f);
  pc.d = -pc.normal.dot(centre);  // the origin is on the positive side: d > 0
  const Eigen::Vector3f e1 = pc.normal.unitOrthogonal(), e2 = pc.normal.cross(e1);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  for (std::size_t i = 0; i < inliers; ++i) {
    const Eigen::Vector3f p = centre + u(rng) * e1 + u(rng) * e2 + noise(rng) * pc.normal;
    pc.cloud.x.push_back(p.x());
    pc.cloud.y.push_back(p.y());
    pc.cloud.z.push_back(p.z());
  }
  for (std::size_t i = 0; i < outliers; ++i) {
    const Eigen::Vector3f p = centre + Eigen::Vector3f(u(rng), u(rng), u(rng));
    pc.cloud.x.push_back(p.x());
    pc.cloud.y.push_back(p.y());
    pc.cloud.z.push_back(p.z());
  }
  pc.cloud.width = static_cast<std::uint32_t>(pc.cloud.x.size());
  pc.inliers = inliers;
  return pc;
}

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::min(1.0f, std::fabs(a.normalized().dot(b.normalized())))) / kDeg;
}

}  // namespace

TEST(ZClip, KeepsValidPointsInRangeAndRoi) {
  PointCloud c;
  c.width = 3;
  c.height = 2;
  c.x = {0, 0, 0, 0, NAN, 0};
  c.y = {0, 0, 0, 0, 0, 0};
  c.z = {0.5f, 1.5f, 2.5f, 1.0f, 1.0f, INFINITY};
  ZClipParams p;
  p.min_z_m = 1.0;
  p.max_z_m = 2.0;
  ZClipResult r = clip_z(c, p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.indices, (Indices{1, 3}));  // NaN x (4) and infinite z (5) are invalid
  p.roi_u = 1;
  p.roi_v = 0;
  p.roi_width = 2;
  p.roi_height = 1;
  r = clip_z(c, p);
  EXPECT_EQ(r.indices, (Indices{1}));
  // Only the given points.
  p = ZClipParams{};
  clip_z(c, Indices{0, 2, 4}, p, r);
  EXPECT_EQ(r.indices, (Indices{0, 2}));
  // Nothing left is a result, not an error.
  p.min_z_m = 5.0;
  p.max_z_m = 6.0;
  r = clip_z(c, p);
  EXPECT_EQ(r.reason, Reason::nothing_found);
  EXPECT_TRUE(r.indices.empty());
}

TEST(ZClip, RejectsBadParameters) {
  PointCloud c;
  c.x = {0};
  c.y = {0};
  c.z = {1};
  c.width = 1;
  ZClipParams p;
  p.min_z_m = NAN;
  EXPECT_THROW(clip_z(c, p), InvalidArgument);
  p.min_z_m = 2.0;
  p.max_z_m = 1.0;
  EXPECT_THROW(clip_z(c, p), InvalidArgument);
  p = ZClipParams{};
  p.roi_width = 1;
  p.roi_height = 1;  // a roi on an unorganised cloud
  try {
    clip_z(c, p);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("roi"), std::string::npos) << e.what();
  }
}

TEST(FitPlane, FindsTiltedPlaneAmongThirtyPercentOutliers) {
  const PlaneCloud pc = plane_with_outliers(14000, 6000);
  const PlaneFitResult r = fit_plane(pc.cloud);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(angle_deg(r.plane.normal, pc.normal), 0.2);
  EXPECT_GT(r.plane.normal.dot(pc.normal), 0.0f) << "normal must point towards the origin";
  EXPECT_GT(r.plane.d, 0.0f);
  EXPECT_NEAR(r.plane.d, pc.d, 0.001);
  EXPECT_NEAR(r.rms_m, 0.002f, 0.0006f);
  EXPECT_LT(r.iterations, 200) << "adaptive stopping: 70 % inliers need few hypotheses";
  EXPECT_EQ(r.sample_size, 2000u);

  // The inlier set: the plane's points within 1 cm are found (2 mm noise: all but a few), and few
  // outliers lie in the 2 cm slab (the box is 80 cm tall: about 2.5 %).
  PlaneRemovalParams rp;
  rp.keep_below = true;
  const PlaneRemovalResult split = remove_plane(pc.cloud, r.plane, rp);
  std::size_t true_in = 0;
  for (std::uint32_t i : split.plane) true_in += i < pc.inliers ? 1u : 0u;
  EXPECT_GE(true_in, pc.inliers * 999 / 1000);
  EXPECT_LE(split.plane.size() - true_in, 6000u * 4 / 100);
  EXPECT_EQ(split.plane.size() + split.rest.size(), pc.cloud.size());
}

TEST(FitPlane, DeterministicForASeedWhateverTheThreadCount) {
  const PlaneCloud pc = plane_with_outliers(5000, 5000, 9);
  PlaneFitParams p;
  p.seed = 42;
  p.confidence = 1.0;  // all 1000 iterations: many chunks for the threads to share
  const PlaneFitResult one = fit_plane(pc.cloud, p);
  p.threads = 2;
  const PlaneFitResult two = fit_plane(pc.cloud, p);
  p.threads = 3;
  const PlaneFitResult three = fit_plane(pc.cloud, p);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one.iterations, 1000);
  for (const PlaneFitResult* r : {&two, &three}) {
    EXPECT_EQ(r->plane.normal, one.plane.normal);  // bit-identical
    EXPECT_EQ(r->plane.d, one.plane.d);
    EXPECT_EQ(r->iterations, one.iterations);
    EXPECT_EQ(r->sample_inliers, one.sample_inliers);
  }
  // Adaptive stopping is deterministic too.
  p.confidence = 0.999;
  p.threads = 1;
  const PlaneFitResult a1 = fit_plane(pc.cloud, p);
  p.threads = 2;
  const PlaneFitResult a2 = fit_plane(pc.cloud, p);
  EXPECT_EQ(a1.iterations, a2.iterations);
  EXPECT_EQ(a1.plane.normal, a2.plane.normal);
  // Another seed draws other hypotheses but finds the same plane.
  p.seed = 43;
  const PlaneFitResult other = fit_plane(pc.cloud, p);
  EXPECT_LT(angle_deg(other.plane.normal, pc.normal), 0.3);
}

// A plane holding 12 % of the points, as a room's later planes do: most hypotheses are dropped by
// the scoring's bail-out test, which must neither lose the plane nor depend on the thread count.
TEST(FitPlane, LowInlierRatioFoundWithTheBailOutWhateverTheThreadCount) {
  const PlaneCloud pc = plane_with_outliers(1200, 8800, 11);
  PlaneFitParams p;
  p.seed = 5;
  p.min_inlier_fraction = 0.05;
  const PlaneFitResult one = fit_plane(pc.cloud, p);
  ASSERT_TRUE(one.ok()) << one.message;
  EXPECT_LT(angle_deg(one.plane.normal, pc.normal), 0.5);
  EXPECT_NEAR(one.plane.d, pc.d, 0.002f);
  // The refit's inliers (every point within 1 cm): the plane's own 1200 and the outliers that the
  // 1 cm slab of an 0.8 m box holds (8800 * 0.02 / 0.8 = 220 on average).
  EXPECT_GE(one.refit_inliers, 1200u * 99 / 100);
  EXPECT_LE(one.refit_inliers, 1200u + 2 * 220u);
  for (int threads : {2, 3}) {
    p.threads = threads;
    const PlaneFitResult r = fit_plane(pc.cloud, p);
    EXPECT_EQ(r.plane.normal, one.plane.normal) << threads << " threads";  // bit-identical
    EXPECT_EQ(r.plane.d, one.plane.d);
    EXPECT_EQ(r.iterations, one.iterations);
    EXPECT_EQ(r.sample_inliers, one.sample_inliers);
  }
}

TEST(FitPlane, SubsetScoringAndRefitSample) {
  const PlaneCloud pc = plane_with_outliers(20000, 5000, 5);
  PlaneFitParams p;
  p.sample_size = 300;
  p.refit_sample_size = 3000;
  const PlaneFitResult r = fit_plane(pc.cloud, p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.sample_size, 300u);
  EXPECT_LT(angle_deg(r.plane.normal, pc.normal), 0.5);
  EXPECT_LE(r.refit_inliers, 3000u);
  // Scoring every point (sample_size 0) works as well.
  p.sample_size = 0;
  const PlaneFitResult all = fit_plane(pc.cloud, p);
  EXPECT_EQ(all.sample_size, pc.cloud.size());
  EXPECT_LT(angle_deg(all.plane.normal, pc.normal), 0.2);
}

TEST(FitPlane, AxisPriorSelectsTheFloorOverALargerWall) {
  // A wall (x = 1, 12000 points) and a floor (y = 0.5 in camera coordinates, 8000 points).
  PointCloud c;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < 12000; ++i) {
    c.x.push_back(1.0f);
    c.y.push_back(u(rng));
    c.z.push_back(1.5f + u(rng));
  }
  for (int i = 0; i < 8000; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(0.5f);
    c.z.push_back(1.5f + u(rng));
  }
  c.width = static_cast<std::uint32_t>(c.x.size());
  const PlaneFitResult wall = fit_plane(c);
  ASSERT_TRUE(wall.ok());
  EXPECT_LT(angle_deg(wall.plane.normal, Eigen::Vector3f::UnitX()), 0.5);
  PlaneFitParams p;
  p.axis = Eigen::Vector3f(0, -1, 0);  // "up" in a camera looking at the horizon
  p.max_axis_angle_rad = 20 * kDeg;
  const PlaneFitResult floor = fit_plane(c, p);
  ASSERT_TRUE(floor.ok());
  EXPECT_LT(angle_deg(floor.plane.normal, Eigen::Vector3f::UnitY()), 0.5);
  EXPECT_NEAR(floor.plane.signed_distance(0, 0.5f, 1.5f), 0.0f, 1e-4f);
}

TEST(FitPlane, TooFewPointsAndNoPlaneAreResults) {
  PointCloud two;
  two.x = {0, 1, NAN};
  two.y = {0, 0, 0};
  two.z = {1, 1, 1};
  two.width = 3;
  const PlaneFitResult r = fit_plane(two);
  EXPECT_EQ(r.reason, Reason::too_few_points);
  EXPECT_FALSE(r.message.empty());

  // A uniform cube has no plane holding half of its points.
  PointCloud cube;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 3000; ++i) {
    cube.x.push_back(u(rng));
    cube.y.push_back(u(rng));
    cube.z.push_back(1.0f + u(rng));
  }
  cube.width = 3000;
  PlaneFitParams p;
  p.min_inlier_fraction = 0.5;
  const PlaneFitResult none = fit_plane(cube, p);
  EXPECT_EQ(none.reason, Reason::no_plane_found);
  EXPECT_NE(none.message.find("min_inlier_fraction"), std::string::npos) << none.message;
}

TEST(FitPlane, RejectsBadParametersByName) {
  const PlaneCloud pc = plane_with_outliers(100, 0);
  const auto expect_named = [&](PlaneFitParams p, const std::string& name) {
    try {
      fit_plane(pc.cloud, p);
      ADD_FAILURE() << "expected InvalidArgument for " << name;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  PlaneFitParams p;
  p.distance_threshold_m = NAN;
  expect_named(p, "PlaneFitParams.distance_threshold_m");
  p = {};
  p.distance_threshold_m = 0.0;
  expect_named(p, "PlaneFitParams.distance_threshold_m");
  p = {};
  p.max_iterations = 0;
  expect_named(p, "PlaneFitParams.max_iterations");
  p = {};
  p.confidence = NAN;
  expect_named(p, "PlaneFitParams.confidence");
  p = {};
  p.min_inlier_fraction = 1.5;
  expect_named(p, "PlaneFitParams.min_inlier_fraction");
  p = {};
  p.threads = 0;
  expect_named(p, "PlaneFitParams.threads");
  p = {};
  p.axis = Eigen::Vector3f(NAN, 0, 0);
  expect_named(p, "PlaneFitParams.axis");
  EXPECT_THROW(fit_plane(pc.cloud, Indices{0, 1, 100000}), InvalidArgument);
}

TEST(RemovePlane, KeepsWhatStandsOnThePlaneOnly) {
  PointCloud c;
  // Plane z = 1 seen from the origin: normal (0, 0, -1), d = 1. Heights above it: 1 - z.
  c.x = {0, 0, 0, 0, 0, NAN};
  c.y = {0, 0, 0, 0, 0, 0};
  c.z = {1.0f, 0.995f, 0.9f, 1.1f, 0.4f, 0.9f};
  c.width = 6;
  Plane plane;
  plane.normal = Eigen::Vector3f(0, 0, -1);
  plane.d = 1.0f;
  PlaneRemovalParams p;
  PlaneRemovalResult r = remove_plane(c, plane, p);
  EXPECT_EQ(r.plane, (Indices{0, 1}));
  EXPECT_EQ(r.rest, (Indices{2, 4}));  // 10 cm and 60 cm above; 1.1 is below the plane
  EXPECT_EQ(r.dropped, 1u);
  p.keep_below = true;
  p.max_height_m = 0.5;
  r = remove_plane(c, plane, p);
  EXPECT_EQ(r.rest, (Indices{2, 3}));
  // Only the given points; parallel chunks give the same order.
  p = {};
  p.threads = 2;
  remove_plane(c, Indices{4, 0, 2}, plane, p, r);
  EXPECT_EQ(r.rest, (Indices{4, 2}));
  EXPECT_EQ(r.plane, (Indices{0}));
  // Nothing above: a result.
  remove_plane(c, Indices{0, 1}, plane, PlaneRemovalParams{}, r);
  EXPECT_EQ(r.reason, Reason::nothing_found);
  // Bad plane / parameters.
  Plane bad;
  bad.normal = Eigen::Vector3f(0, 0, 2);
  EXPECT_THROW(remove_plane(c, bad), InvalidArgument);
  p = {};
  p.distance_m = -1;
  EXPECT_THROW(remove_plane(c, plane, p), InvalidArgument);
}

TEST(RemovePlane, ThreadsGiveIdenticalOutput) {
  const PlaneCloud pc = plane_with_outliers(150000, 50000, 11);
  const PlaneFitResult fit = fit_plane(pc.cloud);
  ASSERT_TRUE(fit.ok());
  PlaneRemovalParams p;
  const PlaneRemovalResult one = remove_plane(pc.cloud, fit.plane, p);
  p.threads = 2;
  const PlaneRemovalResult two = remove_plane(pc.cloud, fit.plane, p);
  EXPECT_EQ(one.plane, two.plane);
  EXPECT_EQ(one.rest, two.rest);
  EXPECT_EQ(one.dropped, two.dropped);
}

TEST(FitPlaneLeastSquares, ExactPlaneAndDegenerateInput) {
  PointCloud c;
  c.x = {0, 1, 0, 1};
  c.y = {0, 0, 1, 1};
  c.z = {2, 2, 2, 2};
  c.width = 4;
  Plane p;
  ASSERT_TRUE(fit_plane_least_squares(c, Indices{0, 1, 2, 3}, p));
  EXPECT_NEAR(p.normal.z(), -1.0f, 1e-6f);
  EXPECT_NEAR(p.d, 2.0f, 1e-6f);
  EXPECT_FALSE(fit_plane_least_squares(c, Indices{0, 1}, p));
  c.x = {0, 1, 2, 3};
  c.y = {0, 0, 0, 0};
  EXPECT_FALSE(fit_plane_least_squares(c, Indices{0, 1, 2, 3}, p));  // collinear
}

// The fit on the points near a plane: the 2-rms refit of the support plane in one pass. Points on
// z = 2 with +-1 mm of alternating offset, two 5 cm outliers and a NaN point: the outliers and the
// NaN are left out, the plane is z = 2 and the rms is the offsets' 1 mm (computed here by hand).
TEST(FitPlane, LeastSquaresNearAPlaneLeavesTheFarPointsOut) {
  PointCloud c;
  for (int v = 0; v < 10; ++v) {
    for (int u = 0; u < 10; ++u) {
      c.x.push_back(0.1f * u);
      c.y.push_back(0.1f * v);
      c.z.push_back(2.0f + ((u + v) % 2 == 0 ? 0.001f : -0.001f));
    }
  }
  c.z[17] = 2.05f;
  c.z[42] = 1.95f;
  c.z[63] = std::nanf("");
  c.width = 100;
  Indices all(100);
  for (std::uint32_t i = 0; i < 100; ++i) all[i] = i;
  Plane near;
  near.normal = Eigen::Vector3f(0, 0, -1);
  near.d = 2.0f;
  Plane p;
  std::size_t used = 0;
  float rms = 0;
  ASSERT_TRUE(fit_plane_least_squares_near(c, all, near, 0.01f, p, used, rms));
  EXPECT_EQ(used, 97u);
  EXPECT_NEAR(p.normal.z(), -1.0f, 1e-4f);
  EXPECT_NEAR(p.d, 2.0f, 1e-4f);
  EXPECT_NEAR(rms, 0.001f, 1e-4f);
  // Nothing within 0.5 mm of z = 2.01: no plane, and the outputs are left alone.
  near.d = 2.01f;
  used = 7;
  EXPECT_FALSE(fit_plane_least_squares_near(c, all, near, 0.0005f, p, used, rms));
  EXPECT_EQ(used, 7u);
  test::expect_error<InvalidArgument>([&] { fit_plane_least_squares_near(c, Indices{100}, near, 0.01f, p, used, rms); },
                                      {"fit_plane_least_squares_near", "100", "out of range"});
}
