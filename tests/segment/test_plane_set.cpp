// Several planes (sequential RANSAC) and the choice of the support among them, on a synthetic room:
// a floor much larger in view than a table (a 3 cm top on four legs), three boxes on the table and
// one box on the floor. Ground truth (which pixel is floor, table, box) comes from the ray caster
// in scenes.hpp, the planes from the scene's geometry, not from the code under test.
#include "pose6d/segment/plane_set.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pose6d/core/error.hpp"
#include "scenes.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::segment;

namespace {

constexpr double kTableTop = 0.40;  // metres above the floor
constexpr int kTableParts = 5;      // top + four legs: scene boxes 0..4, truth labels 1..5

test::Scene room(double noise_m = 0.001) {
  test::SceneParams sp;
  sp.distance_m = 1.7;
  sp.pitch_rad = 0.75;
  sp.target = Eigen::Vector3d(0, 0, kTableTop);
  sp.floor_half_m = 2.5;
  sp.noise_m = noise_m;
  std::vector<test::SceneBox> boxes = {
      {Eigen::Vector3d(0, 0, kTableTop - 0.015), Eigen::Vector3d(0.6, 0.5, 0.03), 0.0},  // the table top
  };
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      boxes.push_back({Eigen::Vector3d(sx * 0.27, sy * 0.22, (kTableTop - 0.03) / 2),
                       Eigen::Vector3d(0.04, 0.04, kTableTop - 0.03), 0.0});
  boxes.push_back({Eigen::Vector3d(-0.12, 0.05, kTableTop + 0.06), Eigen::Vector3d(0.12, 0.08, 0.12), 0.3});
  boxes.push_back({Eigen::Vector3d(0.13, -0.08, kTableTop + 0.04), Eigen::Vector3d(0.10, 0.10, 0.08), 0.0});
  boxes.push_back({Eigen::Vector3d(0.02, 0.15, kTableTop + 0.05), Eigen::Vector3d(0.15, 0.06, 0.10), -0.5});
  boxes.push_back({Eigen::Vector3d(0.75, 0.3, 0.06), Eigen::Vector3d(0.12, 0.12, 0.12), 0.2});  // on the floor
  return test::render(boxes, sp);
}

// The table top's plane in the camera frame: the floor's, kTableTop nearer the camera.
Plane table_plane(const test::Scene& s) {
  Plane p;
  p.normal = s.floor_normal_cam.cast<float>();
  p.d = static_cast<float>(s.floor_d - kTableTop);
  return p;
}

double axis_angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::min(1.0f, std::abs(a.dot(b)))) * 180.0 / M_PI;
}

std::size_t count_label(const test::Scene& s, int label) {
  std::size_t n = 0;
  for (int t : s.truth) n += t == label;
  return n;
}

}  // namespace

TEST(PlaneSet, FindsTheFloorFirstAndTheTableTopSecond) {
  const test::Scene s = room();
  ASSERT_GT(count_label(s, 0), 2 * count_label(s, 1));  // the floor is much the larger plane in view
  const PlaneSet set = fit_planes(s.cloud);
  ASSERT_TRUE(set.ok()) << set.message;
  ASSERT_GE(set.planes.size(), 2u);
  const Plane table = table_plane(s);
  EXPECT_LT(axis_angle_deg(set.planes[0].plane.normal, s.floor_normal_cam.cast<float>()), 0.2);
  EXPECT_NEAR(set.planes[0].plane.d, s.floor_d, 0.003);
  EXPECT_LT(axis_angle_deg(set.planes[1].plane.normal, table.normal), 0.3);
  EXPECT_NEAR(set.planes[1].plane.d, table.d, 0.003);
  // The table plane's inliers are the table top's pixels: precision and recall against the truth.
  std::size_t on_top = 0;
  for (std::uint32_t i : set.planes[1].inliers) on_top += s.truth[i] == 1;
  EXPECT_GT(static_cast<double>(on_top) / set.planes[1].inliers.size(), 0.97);
  // Recall over the top face only (label 1 is the whole 3 cm slab, its sides included).
  std::size_t top_face = 0;
  for (std::size_t i = 0; i < s.truth.size(); ++i) {
    if (s.truth[i] != 1) continue;
    top_face += std::abs(table.signed_distance(s.cloud.x[i], s.cloud.y[i], s.cloud.z[i])) <= 0.01f;
  }
  EXPECT_GT(static_cast<double>(on_top) / top_face, 0.95);
  // Its extent is the 0.6 x 0.5 m top (the boxes standing on it hide part, not its outline).
  EXPECT_NEAR(set.planes[1].extent.area_m2(), 0.30, 0.03);
  // The middle of the table top's pixels is deep inside the extent (the top is 0.5 m wide); floor
  // pixels more than 0.75 m from it (0.63 m along the floor; the top is 0.6 x 0.5 m) are outside.
  Eigen::Vector3f middle = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < s.truth.size(); ++i)
    if (s.truth[i] == 1) middle += Eigen::Vector3f(s.cloud.x[i], s.cloud.y[i], s.cloud.z[i]);
  middle /= static_cast<float>(count_label(s, 1));
  EXPECT_GT(set.planes[1].extent.inside_m(middle), 0.15f);
  std::size_t far_floor = 0;
  for (std::size_t i = 0; i < s.truth.size(); i += 7) {
    const Eigen::Vector3f p(s.cloud.x[i], s.cloud.y[i], s.cloud.z[i]);
    if (s.truth[i] != 0 || (p - middle).norm() < 0.75f) continue;
    ++far_floor;
    EXPECT_LT(set.planes[1].extent.inside_m(p), -0.1f);
  }
  EXPECT_GT(far_floor, 1000u);
}

TEST(PlaneSet, SupportingPicksTheTableLargestTheFloorNearestTheTable) {
  const test::Scene s = room();
  const PlaneSet set = fit_planes(s.cloud);
  ASSERT_GE(set.planes.size(), 2u);
  const Plane table = table_plane(s);
  const auto chosen = [&](PlaneChoice c) {
    WorkspaceParams w;
    w.choice = c;
    return set.planes[choose_support_plane(s.cloud, set, w, 0.01).index].plane;
  };
  EXPECT_NEAR(chosen(PlaneChoice::supporting).d, table.d, 0.003);
  EXPECT_NEAR(chosen(PlaneChoice::largest).d, s.floor_d, 0.003);
  EXPECT_NEAR(chosen(PlaneChoice::nearest).d, table.d, 0.003);
}

TEST(PlaneSet, TheWorkspaceIsWhatStandsOnTheTable) {
  const test::Scene s = room();
  const PlaneSet set = fit_planes(s.cloud);
  WorkspaceParams w;
  const SupportChoice choice = choose_support_plane(s.cloud, set, w, 0.01);
  const FoundPlane& support = set.planes[choice.index];
  const PlaneRemovalResult removal = remove_plane(s.cloud, support.plane);
  Indices kept;
  workspace_points(s.cloud, removal.rest, support, w, kept);
  // Every pixel of the three boxes on the table that stands above the 1 cm band is kept; nothing
  // of the box on the floor, the legs or the floor.
  std::size_t on_table_boxes = 0, other = 0;
  for (std::uint32_t i : kept) {
    const int t = s.truth[i];
    if (t > kTableParts && t <= kTableParts + 3) ++on_table_boxes;
    else ++other;
  }
  std::size_t expected = 0;
  for (std::uint32_t i : removal.rest) {
    const int t = s.truth[i];
    expected += t > kTableParts && t <= kTableParts + 3;
  }
  EXPECT_EQ(on_table_boxes, expected);
  EXPECT_EQ(other, 0u);
}

// The refit on the support's own piece keeps the table top (one piece, nothing beside it at its
// height): the same plane and the 0.6 x 0.5 m extent, against the scene's geometry.
TEST(PlaneSet, RefitOnTheTopsPieceKeepsTheTop) {
  const test::Scene s = room(0.002);
  PlaneSet set = fit_planes(s.cloud);
  const SupportChoice choice = choose_support_plane(s.cloud, set, WorkspaceParams{}, 0.01);
  refit_support_plane(s.cloud, WorkspaceParams{}, 0.01, 0.01, choice.index, set);
  const FoundPlane& top = set.planes[choice.index];
  const Plane table = table_plane(s);
  EXPECT_LT(axis_angle_deg(top.plane.normal, table.normal), 0.2);
  EXPECT_NEAR(top.plane.d, table.d, 0.002);
  EXPECT_NEAR(top.extent.area_m2(), 0.30, 0.03);
  std::size_t on_top = 0;
  for (std::uint32_t i : top.inliers) on_top += s.truth[i] == 1;
  EXPECT_GT(static_cast<double>(on_top) / top.inliers.size(), 0.97);
}

// The refit searches on a coarse grid (WorkspaceParams::refit_grid_width: every 4th row and column
// of this 640 x 480 cloud) and takes the last band, the extent and the final fit on every point: the
// same plane (within 0.05 degrees and 0.3 mm), the same band within 1 % and the same extent within
// 2 % as the search on every point, and both on the table top of the scene's geometry.
TEST(PlaneSet, RefitOnTheCoarseGridAgreesWithEveryPoint) {
  const test::Scene s = room(0.002);
  const PlaneSet found = fit_planes(s.cloud);
  const SupportChoice choice = choose_support_plane(s.cloud, found, WorkspaceParams{}, 0.01);
  WorkspaceParams every;
  every.refit_grid_width = 100000;  // >= the width: the search on every point
  PlaneSet coarse = found, fine = found;
  refit_support_plane(s.cloud, WorkspaceParams{}, 0.01, 0.01, choice.index, coarse);
  refit_support_plane(s.cloud, every, 0.01, 0.01, choice.index, fine);
  const FoundPlane& a = coarse.planes[choice.index];
  const FoundPlane& b = fine.planes[choice.index];
  const Plane table = table_plane(s);
  for (const FoundPlane* f : {&a, &b}) {
    EXPECT_LT(axis_angle_deg(f->plane.normal, table.normal), 0.2);
    EXPECT_NEAR(f->plane.d, table.d, 0.002);
  }
  EXPECT_LT(axis_angle_deg(a.plane.normal, b.plane.normal), 0.05);
  EXPECT_NEAR(a.plane.d, b.plane.d, 0.0003);
  EXPECT_NEAR(static_cast<double>(a.inliers.size()), static_cast<double>(b.inliers.size()), 0.01 * b.inliers.size());
  EXPECT_NEAR(a.extent.area_m2(), b.extent.area_m2(), 0.02 * b.extent.area_m2());
  EXPECT_NEAR(static_cast<double>(a.extent_points), static_cast<double>(b.extent_points), 0.01 * b.extent_points);
  WorkspaceParams bad;
  bad.refit_grid_width = 0;
  test::expect_error<InvalidArgument>([&] { bad.validate(); }, {"WorkspaceParams.refit_grid_width", ">= 1", "0"});
}

// The support choice counting on every 4th row and column of this 640 x 480 cloud
// (choice_grid_width 160, as the locator's chain counts its decimated frame): the same choice for
// each rule of the count as on every point (the table; with an up tilted 60 degrees from the
// floor's normal, all planes compete, still the table), and a sixteenth of the standing points
// within 15 %.
TEST(PlaneSet, ChoiceOnTheCoarseGridPicksTheSamePlane) {
  const test::Scene s = room();
  const PlaneSet set = fit_planes(s.cloud);
  ASSERT_GE(set.planes.size(), 2u);
  WorkspaceParams coarse;
  coarse.choice_grid_width = 160;
  const Eigen::Vector3f n = s.floor_normal_cam.cast<float>();
  for (const Eigen::Vector3f& up : {Eigen::Vector3f::Zero().eval(), n, (0.5f * n + 0.8660254f * n.unitOrthogonal()).normalized().eval()}) {
    WorkspaceParams every;
    every.up = up;
    coarse.up = up;
    const SupportChoice a = choose_support_plane(s.cloud, set, coarse, 0.01);
    const SupportChoice b = choose_support_plane(s.cloud, set, every, 0.01);
    EXPECT_EQ(a.index, b.index);
    EXPECT_NEAR(set.planes[a.index].plane.d, table_plane(s).d, 0.003);
    ASSERT_EQ(a.standing.size(), b.standing.size());
    for (std::size_t k = 0; k < a.standing.size(); ++k) {
      EXPECT_NEAR(static_cast<double>(a.standing[k]), b.standing[k] / 16.0, 0.15 * b.standing[k] / 16.0 + 2.0) << k;
    }
  }
  WorkspaceParams bad;
  bad.choice_grid_width = 0;
  test::expect_error<InvalidArgument>([&] { bad.validate(); }, {"WorkspaceParams.choice_grid_width", ">= 1", "0"});
}

TEST(PlaneSet, SamePlanesForAnyThreadCount) {
  const test::Scene s = room();
  PlaneSetParams p;
  p.seed = 7;
  const PlaneSet one = fit_planes(s.cloud, p);
  p.threads = 4;
  const PlaneSet four = fit_planes(s.cloud, p);
  ASSERT_EQ(one.planes.size(), four.planes.size());
  for (std::size_t k = 0; k < one.planes.size(); ++k) {
    EXPECT_EQ(one.planes[k].plane.normal, four.planes[k].plane.normal);
    EXPECT_EQ(one.planes[k].plane.d, four.planes[k].plane.d);
    EXPECT_EQ(one.planes[k].inliers, four.planes[k].inliers);
  }
}

TEST(PlaneSet, UpDirectionRulesOutPlanesThatDoNotFaceIt) {
  const test::Scene s = room();
  const PlaneSet set = fit_planes(s.cloud);
  WorkspaceParams w;
  // "Up" tilted 60 degrees from the floor's normal: no plane is within 30 degrees, so all compete.
  const Eigen::Vector3f n = s.floor_normal_cam.cast<float>();
  const Eigen::Vector3f side = n.unitOrthogonal();
  w.up = (0.5f * n + 0.8660254f * side).normalized();
  EXPECT_NEAR(set.planes[choose_support_plane(s.cloud, set, w, 0.01).index].plane.d, table_plane(s).d, 0.003);
  // The true up: the floor and the table both face it, the table still wins.
  w.up = n;
  EXPECT_NEAR(set.planes[choose_support_plane(s.cloud, set, w, 0.01).index].plane.d, table_plane(s).d, 0.003);
}

TEST(PlaneSet, BadParametersNameTheField) {
  PlaneSetParams p;
  p.max_planes = 0;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"PlaneSetParams.max_planes", "[1, 32]", "0"});
  p = PlaneSetParams{};
  p.min_extent_fraction = 1.5;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"PlaneSetParams.min_extent_fraction", "[0, 1]"});
  WorkspaceParams w;
  w.margin_m = -1;
  test::expect_error<InvalidArgument>([&] { w.validate(); }, {"WorkspaceParams.margin_m", ">= 0"});
  w = WorkspaceParams{};
  w.max_footprint_m = 0;
  test::expect_error<InvalidArgument>([&] { w.validate(); }, {"WorkspaceParams.max_footprint_m", "> 0"});
  w = WorkspaceParams{};
  w.max_image_up_angle_rad = 4;
  test::expect_error<InvalidArgument>([&] { w.validate(); }, {"WorkspaceParams.max_image_up_angle_rad", "[0, pi]"});
  const test::Scene s = room();
  PlaneSet set = fit_planes(s.cloud);
  test::expect_error<InvalidArgument>([&] { refit_support_plane(s.cloud, WorkspaceParams{}, 0.01, 0.01, 9, set); },
                                      {"refit_support_plane", "index 9", "outside"});
  test::expect_error<InvalidArgument>([&] { refit_support_plane(s.cloud, WorkspaceParams{}, 0.01, -1, 0, set); },
                                      {"refit_support_plane", "distance_m", "> 0"});
  test::expect_error<InvalidArgument>([] { plane_choice_from_string("floor", "locate: plane"); },
                                      {"locate: plane", "supporting, largest or nearest", "floor"});
}
