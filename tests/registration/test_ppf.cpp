#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/registration/ppf.hpp"
#include "registration_fixtures.hpp"
#include "pose6d/registration/register_object.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
using test::expect_error;

// The same hypotheses in the same order, bit for bit (and at least one).
void expect_same_hypotheses(const std::vector<PpfHypothesis>& a, const std::vector<PpfHypothesis>& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].votes, b[i].votes);
    EXPECT_TRUE(a[i].T_cam_obj.matrix() == b[i].T_cam_obj.matrix()) << "hypothesis " << i;
  }
}

// A unit cube's six faces sampled on a grid with outward normals (no mesh needed).
PointCloud cube_points(double size, int per_side) {
  PointCloud c;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2)
      for (int i = 0; i < per_side; ++i)
        for (int j = 0; j < per_side; ++j) {
          double p[3];
          p[axis] = sign * size / 2;
          p[(axis + 1) % 3] = (i + 0.5) / per_side * size - size / 2;
          p[(axis + 2) % 3] = (j + 0.5) / per_side * size - size / 2;
          c.x.push_back(static_cast<float>(p[0]));
          c.y.push_back(static_cast<float>(p[1]));
          c.z.push_back(static_cast<float>(p[2]));
          float n[3] = {0, 0, 0};
          n[axis] = static_cast<float>(sign);
          c.nx.push_back(n[0]);
          c.ny.push_back(n[1]);
          c.nz.push_back(n[2]);
        }
  c.width = static_cast<std::uint32_t>(c.x.size());
  return c;
}

TEST(PpfModel, TableHoldsEveryOrderedPairOfTheSampledPoints) {
  const PointCloud cube = cube_points(0.1, 10);
  const PpfModel model(cube, std::sqrt(3.0) * 0.1);
  const std::size_t n = model.points().size();
  ASSERT_GT(n, 20u);
  EXPECT_EQ(model.pair_count(), n * (n - 1));
  EXPECT_EQ(model.offsets().back(), model.pair_count());
}

TEST(PpfModel, NormalAwareSamplingKeepsBothSidesOfAnEdge) {
  // Two points in one voxel with normals 90 degrees apart are both kept at a 30-degree split, one
  // at 180 (one point per voxel).
  PointCloud c;
  c.x = {0.001f, 0.002f};
  c.y = {0.0f, 0.0f};
  c.z = {0.0f, 0.0f};
  c.nx = {1.0f, 0.0f};
  c.ny = {0.0f, 1.0f};
  c.nz = {0.0f, 0.0f};
  c.width = 2;
  EXPECT_EQ(normal_aware_sample(c, 0.01, 30.0).size(), 2u);
  EXPECT_EQ(normal_aware_sample(c, 0.01, 180.0).size(), 1u);
}

TEST(PpfModel, BadInputIsAClearError) {
  PointCloud no_normals = cube_points(0.1, 4);
  no_normals.nx.clear();
  no_normals.ny.clear();
  no_normals.nz.clear();
  expect_error<InvalidArgument>([&] { PpfModel m(no_normals, 0.17); }, {"PpfModel", "no normals"});
  PointCloud two = cube_points(0.1, 1);
  two.resize(2);
  expect_error<InvalidArgument>([&] { PpfModel m(two, 0.17); }, {"too few model points", "2 given"});
  expect_error<InvalidArgument>([&] { PpfModel m(cube_points(0.1, 4), 0.0); }, {"diameter"});
  PpfModelParams bad;
  bad.alpha_step_deg = 5;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"PpfModelParams.alpha_step_deg", "[11.25, 90]", "5"});
  PpfMatchParams bad_match;
  bad_match.reference_step = 0;
  expect_error<InvalidArgument>([&] { bad_match.validate(); }, {"PpfMatchParams.reference_step", ">= 1", "0"});
}

TEST(PpfMatch, EmptySceneGivesNoHypothesis) {
  const PpfModel model(cube_points(0.1, 10), std::sqrt(3.0) * 0.1);
  PointCloud empty;
  empty.nx.clear();
  // No points at all: has_normals() is false for an empty cloud, which make_ppf_scene refuses.
  expect_error<InvalidArgument>([&] { make_ppf_scene(empty, 0.01); }, {"no normals"});
  PpfScene scene;  // no points, no tree
  EXPECT_TRUE(match_ppf(model, scene).empty());
}

TEST(PpfMatch, CubeMovedIsFoundByItsHypotheses) {
  // The cube itself, turned and moved, as the scene: the best hypothesis is within the clustering
  // thresholds of the motion, up to the cube's symmetry (compared on the corner points' set).
  const PointCloud cube = cube_points(0.1, 12);
  const PpfModel model(cube, std::sqrt(3.0) * 0.1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.05, -0.02, 0.8);
  PointCloud scene_cloud = cube;
  for (std::size_t i = 0; i < cube.size(); ++i) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(cube.x[i], cube.y[i], cube.z[i]);
    const Eigen::Vector3d n = T.linear() * Eigen::Vector3d(cube.nx[i], cube.ny[i], cube.nz[i]);
    scene_cloud.x[i] = static_cast<float>(p.x()), scene_cloud.y[i] = static_cast<float>(p.y()),
    scene_cloud.z[i] = static_cast<float>(p.z());
    scene_cloud.nx[i] = static_cast<float>(n.x()), scene_cloud.ny[i] = static_cast<float>(n.y()),
    scene_cloud.nz[i] = static_cast<float>(n.z());
  }
  const PpfScene scene = make_ppf_scene(scene_cloud, 0.06 * model.diameter_m());
  PpfMatchParams params;
  params.reference_step = 2;
  const auto hypotheses = match_ppf(model, scene, params);
  ASSERT_FALSE(hypotheses.empty());
  // The farthest any cube corner moves from its nearest true corner (symmetry-aware ADD-S on corners).
  double worst = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d corner((c & 1 ? 0.05 : -0.05), (c & 2 ? 0.05 : -0.05), (c & 4 ? 0.05 : -0.05));
    const Eigen::Vector3d est = hypotheses[0].T_cam_obj * corner;
    double nearest = 1e9;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d other((k & 1 ? 0.05 : -0.05), (k & 2 ? 0.05 : -0.05), (k & 4 ? 0.05 : -0.05));
      nearest = std::min(nearest, (T * other - est).norm());
    }
    worst = std::max(worst, nearest);
  }
  EXPECT_LT(worst, 0.1 * model.diameter_m());
}

TEST(PpfMatch, SameHypothesesForAnyThreadCount) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(11);
  const Eigen::Isometry3d T = test::random_view(rng);
  const RegistrationModel rm = make_registration_model(m);
  const RegistrationScene scene = make_registration_scene(test::rendered_kinect(m, T, 3), test::lmo_camera());
  const PpfScene ppf_scene = make_ppf_scene(scene.normals_cloud, rm.ppf->params().sampling_rel * rm.diameter_m);
  PpfMatchParams one, three;
  three.threads = 3;
  const auto a = match_ppf(*rm.ppf, ppf_scene, one);
  const auto b = match_ppf(*rm.ppf, ppf_scene, three);
  expect_same_hypotheses(a, b);
}


// The matcher's neighbour grid finds every pair a brute-force search finds: its pair count (scene
// pairs within the diameter and the table's distance bins) equals the count over all point pairs.
TEST(PpfMatch, PairsAreEveryScenePointWithinTheDiameterOfAReference) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(5);
  std::mt19937_64 rng(3);
  const RegistrationModel rm = make_registration_model(m);
  const RegistrationScene scene = make_registration_scene(test::rendered_kinect(m, test::random_view(rng), 4), test::lmo_camera());
  const PpfScene ppf_scene = make_ppf_scene(scene.normals_cloud, rm.ppf->params().sampling_rel * rm.diameter_m,
                                            scene.keep.empty() ? nullptr : &scene.keep);
  PpfMatchParams params;
  params.reference_step = 3;
  PpfMatchStats stats;
  match_ppf(*rm.ppf, ppf_scene, params, &stats);
  const PointCloud& s = ppf_scene.points;
  const double radius = rm.diameter_m;
  const double max_distance = rm.ppf->distance_bins() * rm.ppf->distance_step_m();
  std::size_t expected = 0, edge = 0, references = 0;
  for (std::size_t r = 0; r < s.size(); r += 3) {
    ++references;
    for (std::size_t j = 0; j < s.size(); ++j) {
      const double dx = double{s.x[j]} - s.x[r], dy = double{s.y[j]} - s.y[r], dz = double{s.z[j]} - s.z[r];
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      if (j == r || d <= 0.0) continue;
      // At the two edges (float against double rounding) either answer is right.
      if (std::abs(d - radius) < 1e-6 || std::abs(d - max_distance) < 1e-6) {
        ++edge;
      } else if (d <= radius && d < max_distance) {
        ++expected;
      }
    }
  }
  ASSERT_GT(references, 50u);
  EXPECT_EQ(stats.reference_points, references);
  EXPECT_EQ(stats.scene_points, s.size());
  EXPECT_GE(stats.pairs, expected);
  EXPECT_LE(stats.pairs, expected + edge);
}

// The real LM-O frame with its planes left out (the default scene): the same hypotheses, bit for
// bit, with 1 and 3 voting threads.
TEST(PpfMatch, SameHypothesesForAnyThreadCountOnTheRealFrameWithoutItsPlanes) {
  POSE6D_REQUIRE_DATA();
  const RegistrationScene scene = make_registration_scene(
      io::read_depth(test::shared_data("lmo") + "/test/000002/depth/000003.png"), test::lmo_camera());
  ASSERT_FALSE(scene.planes.empty());
  const RegistrationModel rm = make_registration_model(test::lmo_models().at(9));
  const PpfScene ppf_scene = make_ppf_scene(scene.normals_cloud, rm.ppf->params().sampling_rel * rm.diameter_m, &scene.keep);
  PpfMatchParams one, three;
  one.reference_step = three.reference_step = 20;
  three.threads = 3;
  PpfMatchStats sa, sb;
  const auto a = match_ppf(*rm.ppf, ppf_scene, one, &sa);
  const auto b = match_ppf(*rm.ppf, ppf_scene, three, &sb);
  EXPECT_EQ(sa.votes, sb.votes);
  EXPECT_EQ(sa.pairs, sb.pairs);
  expect_same_hypotheses(a, b);
}

}  // namespace

namespace {

// `cloud` moved by T (points and normals).
PointCloud moved(const PointCloud& cloud, const Eigen::Isometry3d& T) {
  PointCloud out = cloud;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    const Eigen::Vector3d n = T.linear() * Eigen::Vector3d(cloud.nx[i], cloud.ny[i], cloud.nz[i]);
    out.x[i] = static_cast<float>(p.x()), out.y[i] = static_cast<float>(p.y()), out.z[i] = static_cast<float>(p.z());
    out.nx[i] = static_cast<float>(n.x()), out.ny[i] = static_cast<float>(n.y()), out.nz[i] = static_cast<float>(n.z());
  }
  return out;
}

void append(PointCloud& to, const PointCloud& from) {
  for (std::size_t i = 0; i < from.size(); ++i) {
    to.x.push_back(from.x[i]), to.y.push_back(from.y[i]), to.z.push_back(from.z[i]);
    to.nx.push_back(from.nx[i]), to.ny.push_back(from.ny[i]), to.nz.push_back(from.nz[i]);
  }
  to.width = static_cast<std::uint32_t>(to.x.size());
  to.height = 1;
}

// Whether some hypothesis puts the cube's centre within `tolerance_m` of `centre`.
bool has_hypothesis_near(const std::vector<PpfHypothesis>& hyps, const Eigen::Vector3d& centre, double tolerance_m) {
  for (const PpfHypothesis& h : hyps)
    if ((h.T_cam_obj.translation() - centre).norm() < tolerance_m) return true;
  return false;
}

int total_poses(const std::vector<PpfHypothesis>& hyps) {
  int n = 0;
  for (const PpfHypothesis& h : hyps) n += h.poses;
  return n;
}

}  // namespace

// Each reference gives peaks_per_reference poses to the clustering when that many model points hold
// the fraction of its maximum: with a tiny fraction every reference of the moved cube (each has
// partners and votes for far more than 3 model points) gives exactly 3, the clusters' poses summing
// to 3 x the references (counted here from the scene's size and the step), against 1 x at one peak.
TEST(PpfMatch, SeveralPeaksPerReferenceEachJoinTheClustering) {
  const PointCloud cube = cube_points(0.1, 12);
  const PpfModel model(cube, std::sqrt(3.0) * 0.1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(3, -1, 2).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-0.03, 0.04, 0.7);
  const PpfScene scene = make_ppf_scene(moved(cube, T), 0.06 * model.diameter_m());
  PpfMatchParams one;
  one.reference_step = 3;
  one.max_hypotheses = 100000;
  PpfMatchParams three = one;
  three.peaks_per_reference = 3;
  three.peak_fraction = 0.01;
  const int references = static_cast<int>((scene.points.size() + 2) / 3);
  ASSERT_GT(references, 10);
  EXPECT_EQ(total_poses(match_ppf(model, scene, one)), references);
  const auto hyps = match_ppf(model, scene, three);
  EXPECT_EQ(total_poses(hyps), 3 * references);
  // The extra poses do not displace the right one from the top: the centre within 0.1 d.
  ASSERT_FALSE(hyps.empty());
  EXPECT_LT((hyps[0].T_cam_obj.translation() - T.translation()).norm(), 0.1 * model.diameter_m());
  // peak_fraction 1: only further peaks as strong as the maximum join, so never more poses than at
  // a fraction of 0.01, never fewer than at one peak.
  PpfMatchParams ties = three;
  ties.peak_fraction = 1.0;
  const int tied = total_poses(match_ppf(model, scene, ties));
  EXPECT_GE(tied, references);
  EXPECT_LE(tied, 3 * references);
}

// Two copies of the cube side by side, half a diameter apart (each copy's references pair with the
// other's points): with three peaks per reference both copies' centres are among the hypotheses.
TEST(PpfMatch, SeveralPeaksPerReferenceFindBothCopiesOfTheModel) {
  const PointCloud cube = cube_points(0.1, 12);
  const PpfModel model(cube, std::sqrt(3.0) * 0.1);
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity(), B = Eigen::Isometry3d::Identity();
  A.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  A.translation() = Eigen::Vector3d(-0.08, 0.0, 0.8);
  B.linear() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0, 1, 2).normalized()).toRotationMatrix();
  B.translation() = Eigen::Vector3d(0.08, 0.01, 0.82);
  PointCloud two;
  append(two, moved(cube, A));
  append(two, moved(cube, B));
  const PpfScene scene = make_ppf_scene(two, 0.06 * model.diameter_m());
  PpfMatchParams params;
  params.reference_step = 5;
  params.peaks_per_reference = 3;
  const auto hyps = match_ppf(model, scene, params);
  EXPECT_TRUE(has_hypothesis_near(hyps, A.translation(), 0.1 * model.diameter_m()));
  EXPECT_TRUE(has_hypothesis_near(hyps, B.translation(), 0.1 * model.diameter_m()));
}

// A small cube after a large floor patch in the scene's point order, with fewer points than the
// reference step and placed between two step-th points: every step-th point leaves it without a
// reference (no hypothesis near it: the floor is 0.5 m away, beyond the diameter), a reference
// grid gives it its references and its pose. The grid's reference count is each occupied cell once,
// counted here from the points.
TEST(PpfMatch, ReferenceGridCoversASmallObjectThatEveryKthPointMisses) {
  const PointCloud cube = cube_points(0.04, 6);
  const double diameter = std::sqrt(3.0) * 0.04;
  PpfModelParams mp;
  mp.sampling_rel = 0.1;
  const PpfModel model(cube, diameter, mp);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, -2, 1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.5, 0.0, 0.8);
  const PointCloud object = moved(cube, T);
  const int step = static_cast<int>(object.size()) + 1;
  // The floor: z = 1, normals towards the camera, step x 20 + 1 points 1 cm apart (index 0, step,
  // ..., 20 step are the floor's, the cube's points step x 20 + 1 .. are none of them).
  PpfScene scene;
  const int floor_points = step * 20 + 1;
  for (int i = 0; i < floor_points; ++i) {
    scene.points.x.push_back(-0.5f + 0.01f * static_cast<float>(i % 40));
    scene.points.y.push_back(-0.2f + 0.01f * static_cast<float>(i / 40));
    scene.points.z.push_back(1.0f);
    scene.points.nx.push_back(0.0f), scene.points.ny.push_back(0.0f), scene.points.nz.push_back(-1.0f);
  }
  scene.points.width = static_cast<std::uint32_t>(floor_points);
  scene.points.height = 1;
  append(scene.points, object);
  scene.tree = std::make_unique<geometry::KdTree>(scene.points);

  PpfMatchParams by_step;
  by_step.reference_step = step;
  by_step.max_hypotheses = 1000;
  EXPECT_FALSE(has_hypothesis_near(match_ppf(model, scene, by_step), T.translation(), 0.1 * diameter));

  PpfMatchParams by_grid = by_step;
  by_grid.reference_voxel_rel = 0.5;
  PpfMatchStats stats;
  const auto hyps = match_ppf(model, scene, by_grid, &stats);
  EXPECT_TRUE(has_hypothesis_near(hyps, T.translation(), 0.1 * diameter));
  const double cell = 0.5 * diameter;
  std::set<std::tuple<long, long, long>> cells;
  for (std::size_t i = 0; i < scene.points.size(); ++i)
    cells.emplace(std::lround(std::floor(scene.points.x[i] / cell)), std::lround(std::floor(scene.points.y[i] / cell)),
                  std::lround(std::floor(scene.points.z[i] / cell)));
  EXPECT_EQ(stats.reference_points, cells.size());
}

TEST(PpfMatch, BadPeakAndReferenceGridParametersAreClearErrors) {
  PpfMatchParams p;
  p.peaks_per_reference = 0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"PpfMatchParams.peaks_per_reference", "[1, 8]", "0"});
  p = {};
  p.peak_fraction = 0.0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"PpfMatchParams.peak_fraction", "(0, 1]"});
  p = {};
  p.reference_voxel_rel = -0.1;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"PpfMatchParams.reference_voxel_rel", "[0, 1]"});
}
