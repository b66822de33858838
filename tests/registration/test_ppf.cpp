#include <gtest/gtest.h>

#include <cmath>
#include <random>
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
