// Objects that hold smaller ones (estimate/containers.hpp): the rule on hand-made boxes, and the
// locator on rendered D435 frames of a tray (five box walls, the bowl-like container a primitive
// set allows) holding a can, beside a loose box, and of a box stacked on another. The truth is
// the renderer's instance image: which piece each located object's pixels show.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/containers.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/room_layout.hpp"
#include "rendered_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;

namespace {

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// The piece (instance id) most of an object's pixels show; 0 when none has half of them.
std::uint16_t piece_of(const LocatedObject& o, const LabelImage& instance, std::uint16_t first, std::uint16_t last) {
  std::size_t n = 0;
  for (std::uint32_t i : o.indices) n += instance.data[i] >= first && instance.data[i] <= last;
  return n * 2 > o.indices.size() ? first : 0;
}

}  // namespace

TEST(Containers, TheRuleOnKnownBoxes) {
  const ContainerParams params;
  // 0: a tray 220 x 160 x 70 mm; 1: a can 65 x 65 x 118 in it; 2: an inner wall of the tray 150 x 14
  // x 69; 3: a box 100 x 80 x 60 beside it; 4: a box 80 x 60 x 40 stacked on box 3 (its top at 100).
  std::vector<PlacedBox> boxes = {{pose(0, 0, 0.035, 0.3), 0.22, 0.16, 0.07},
                                  {pose(0.03, 0.01, 0.059, 0.0), 0.065, 0.065, 0.118},
                                  {pose(0.0, 0.06, 0.035, 0.3), 0.15, 0.014, 0.069},
                                  {pose(0.4, 0, 0.03, 0.0), 0.10, 0.08, 0.06},
                                  {pose(0.4, 0, 0.05, 0.2), 0.08, 0.06, 0.10}};
  // Each box's measured points: a grid over its footprint at its top and at its base (a box's
  // lowest visible points; the stacked box's base is box 3's top).
  const std::vector<double> base = {0.0, 0.01, 0.012, 0.0, 0.061};
  std::vector<std::size_t> asked;
  const BoxPoints points_of = [&](std::size_t k) {
    asked.push_back(k);
    std::vector<Eigen::Vector3d> points;
    const PlacedBox& b = boxes[k];
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        for (const double h : {base[k], b.height}) {
          points.push_back(b.T_cam_obj * Eigen::Vector3d((i / 10.0 - 0.5) * b.length, (j / 10.0 - 0.5) * b.width, h - b.height / 2));
        }
      }
    }
    return points;
  };
  const std::vector<ContainerRelation> r = relate_containers(boxes, points_of, params);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0].role, ContainerRole::object);
  EXPECT_EQ(r[1].role, ContainerRole::content);
  EXPECT_EQ(r[1].container, 0u);
  EXPECT_EQ(r[2].role, ContainerRole::piece);
  EXPECT_EQ(r[2].container, 0u);
  EXPECT_EQ(r[3].role, ContainerRole::object);
  EXPECT_EQ(r[4].role, ContainerRole::object);  // on box 3, not in it: its base is box 3's top
  // Only boxes centred in a larger footprint are asked for their points (the can, the wall, the
  // stacked box), each once.
  std::sort(asked.begin(), asked.end());
  EXPECT_EQ(asked, (std::vector<std::size_t>{1, 2, 4}));
  // The can moved half out of the tray (its centre still in it): its points are not, it is an object.
  boxes[1].T_cam_obj = pose(0.12, 0.0, 0.059, 0.0);
  EXPECT_EQ(relate_containers(boxes, points_of, params)[1].role, ContainerRole::object);
  boxes[1].T_cam_obj = pose(0.03, 0.01, 0.059, 0.0);
  // A box in the tray with fewer points than min_content_points (each box here has 242) is a scrap
  // of the tray's surface, a piece, whatever its top; at 242 it is the content it was.
  ContainerParams scraps = params;
  scraps.min_content_points = 243;
  EXPECT_EQ(relate_containers(boxes, points_of, scraps)[1].role, ContainerRole::piece);
  scraps.min_content_points = 242;
  EXPECT_EQ(relate_containers(boxes, points_of, scraps)[1].role, ContainerRole::content);
  // Off: every box an object.
  ContainerParams off;
  off.enabled = false;
  for (const ContainerRelation& x : relate_containers(boxes, points_of, off)) EXPECT_EQ(x.role, ContainerRole::object);
  ContainerParams bad;
  bad.rim_margin_m = -0.01;
  test::expect_error<InvalidArgument>([&] { relate_containers(boxes, points_of, bad); },
                                      {"ContainerParams.rim_margin_m", ">= 0"});
  bad = {};
  bad.base_quantile = 2;
  test::expect_error<InvalidArgument>([&] { bad.validate(); }, {"ContainerParams.base_quantile", "[0, 1]"});
}

// Eight D435 frames of a 220 x 160 x 70 mm tray (8 mm walls) holding a can (r 33 mm, 110 mm high)
// at different places, turned and seen from 50 to 85 degrees, a loose box beside it. Per the rule:
// the tray's pieces are joined and it holds the can, wherever the can is found held it is held by
// the tray; the loose box holds nothing and is held by nothing. Without the rule the split leaves
// the tray in fragments in most of these frames.
TEST(Containers, ATrayHoldingACanIsOneContainerWithItsContent) {
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  const double L = 0.22, W = 0.16, H = 0.07, t = 0.008;
  int fragmented_without_rule = 0, whole_trays = 0, cans_held = 0;
  std::size_t tray_objects_with_rule = 0, tray_objects_without_rule = 0;
  for (int seed = 1; seed <= 8; ++seed) {
    const double yaw = 0.4 * seed, pitch = (45.0 + 5.0 * seed) * M_PI / 180;
    const Eigen::Isometry3d T_tray = pose(0.02 * (seed % 3), -0.01 * seed, 0.0, yaw);
    const double cx = 0.045 * std::cos(1.7 * seed), cy = 0.025 * std::sin(1.3 * seed);
    const std::vector<test::ScenePiece> pieces = {
        {synth::box_mesh({L, W, t}), T_tray * pose(0, 0, t / 2, 0)},
        {synth::box_mesh({L, t, H}), T_tray * pose(0, W / 2 - t / 2, H / 2, 0)},
        {synth::box_mesh({L, t, H}), T_tray * pose(0, -W / 2 + t / 2, H / 2, 0)},
        {synth::box_mesh({t, W - 2 * t, H}), T_tray * pose(L / 2 - t / 2, 0, H / 2, 0)},
        {synth::box_mesh({t, W - 2 * t, H}), T_tray * pose(-L / 2 + t / 2, 0, H / 2, 0)},
        {synth::primitive_mesh(synth::make_cylinder(0.033, 0.11)), T_tray * pose(cx, cy, t + 0.055, 0)},
        {synth::box_mesh({0.08, 0.06, 0.05}), pose(0.27, 0.12, 0.025, 0.4)}};
    const Eigen::Vector3d eye = 0.9 * Eigen::Vector3d(0, -std::cos(pitch), std::sin(pitch));
    const Eigen::Isometry3d T_world_cam = test::look_at(eye, Eigen::Vector3d(0.05, 0, 0));
    const test::RenderedScene s = test::render_scene(pieces, T_world_cam, camera, synth::SensorKind::d435,
                                                     static_cast<std::uint64_t>(seed), true);
    PlaneLocator locator;
    const LocateResult r = locator.locate(s.depth, camera);
    ASSERT_TRUE(r.ok()) << "seed " << seed << ": " << r.message;
    std::vector<std::size_t> trays, cans, boxes;
    for (std::size_t k = 0; k < r.objects.size(); ++k) {
      if (piece_of(r.objects[k], s.instance, 1, 5)) trays.push_back(k);
      if (piece_of(r.objects[k], s.instance, 6, 6)) cans.push_back(k);
      if (piece_of(r.objects[k], s.instance, 7, 7)) boxes.push_back(k);
    }
    ASSERT_GE(trays.size(), 1u) << "seed " << seed;
    ASSERT_EQ(cans.size(), 1u) << "seed " << seed;
    ASSERT_EQ(boxes.size(), 1u) << "seed " << seed;
    // The can is held by the tray (its largest part when a fragment is left), and holds nothing.
    const LocatedObject& can = r.objects[cans[0]];
    const LocatedObject& tray = r.objects[trays[0]];
    EXPECT_TRUE(can.contents.empty());
    EXPECT_FALSE(tray.held_by.has_value()) << "seed " << seed;
    if (can.held_by) {
      EXPECT_EQ(*can.held_by, trays[0]) << "seed " << seed;
      EXPECT_EQ(tray.contents, std::vector<std::size_t>{cans[0]}) << "seed " << seed;
      ++cans_held;
    } else {
      EXPECT_TRUE(tray.contents.empty()) << "seed " << seed;
    }
    tray_objects_with_rule += trays.size();
    if (trays.size() == 1) {
      ++whole_trays;
      // The tray's box is the tray's, its centre where it stands.
      EXPECT_NEAR(tray.length, L, 0.015) << "seed " << seed;
      EXPECT_NEAR(tray.width, W, 0.015) << "seed " << seed;
      EXPECT_NEAR(tray.height, H, 0.01) << "seed " << seed;
      const Eigen::Vector3d centre = T_world_cam * tray.T_cam_obj.translation();
      EXPECT_LT((centre.head<2>() - T_tray.translation().head<2>()).norm(), 0.01) << "seed " << seed;
    }
    const LocatedObject& box = r.objects[boxes[0]];
    EXPECT_TRUE(box.contents.empty() && !box.held_by) << "seed " << seed;

    LocateParams no_rule = LocateParams::standard();
    no_rule.containers.enabled = false;
    PlaneLocator plain(no_rule);
    const LocateResult p = plain.locate(s.depth, camera);
    std::size_t tray_objects = 0;
    for (const LocatedObject& o : p.objects) tray_objects += piece_of(o, s.instance, 1, 5) != 0;
    tray_objects_without_rule += tray_objects;
    fragmented_without_rule += tray_objects > 1;
  }
  // Measured: the tray one object in 7 of 8 frames and 9 tray objects in all (without the rule 7
  // of 8 frames fragmented, 20 tray objects); the can held by it in 5 of 8 (where the split leaves
  // the outer walls and the inside as two parts that do not hold each other, the can's centre can
  // fall outside the part that is reported as the tray). The guards are those figures.
  EXPECT_GE(whole_trays, 7);
  EXPECT_LT(tray_objects_with_rule, tray_objects_without_rule);
  EXPECT_GE(fragmented_without_rule, 3);
  EXPECT_GE(cans_held, 5);
  std::printf("whole %d, cans held %d, tray objects %zu (without the rule %zu, fragmented frames %d)\n", whole_trays,
              cans_held, tray_objects_with_rule, tray_objects_without_rule, fragmented_without_rule);
}

// A box stacked on a larger one stands on it, not in it: two objects, neither holding the other.
TEST(Containers, AStackedBoxIsNotAContent) {
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  for (int seed = 1; seed <= 4; ++seed) {
    const double yaw = 0.5 * seed, pitch = (45.0 + 8.0 * seed) * M_PI / 180;
    const std::vector<test::ScenePiece> pieces = {
        {synth::box_mesh({0.2, 0.15, 0.08}), pose(0, 0, 0.04, yaw)},
        {synth::box_mesh({0.1, 0.08, 0.06}), pose(0.02 * std::cos(seed), 0.01, 0.11, yaw + 0.3)}};
    const Eigen::Vector3d eye = 0.9 * Eigen::Vector3d(0, -std::cos(pitch), std::sin(pitch));
    const Eigen::Isometry3d T_world_cam = test::look_at(eye, Eigen::Vector3d::Zero());
    const test::RenderedScene s = test::render_scene(pieces, T_world_cam, camera, synth::SensorKind::d435,
                                                     static_cast<std::uint64_t>(seed), true);
    PlaneLocator locator;
    const LocateResult r = locator.locate(s.depth, camera);
    ASSERT_TRUE(r.ok()) << r.message;
    std::size_t lower = 0, upper = 0;
    for (const LocatedObject& o : r.objects) {
      lower += piece_of(o, s.instance, 1, 1) != 0;
      upper += piece_of(o, s.instance, 2, 2) != 0;
      EXPECT_TRUE(o.contents.empty() && !o.held_by) << "seed " << seed;
    }
    EXPECT_GE(lower, 1u) << "seed " << seed;  // the lower box's top behind the upper one may be a part of its own
    EXPECT_EQ(upper, 1u) << "seed " << seed;
  }
}
