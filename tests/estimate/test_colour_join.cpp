// The colour rule of the surface-break split (segment::SurfaceBreakParams::join_same_colour, on in
// the locator): on rendered D435 frames with their colour image, a composite of one colour (a
// cylinder standing on a larger one, [PointNetGrasp] Table C.1) that the split cuts at its crease is
// one object, and a box stacked on another of a different colour stays a second object. Without the
// colour image the locator does what it did before the rule. The truth is the renderer's instance
// image (which piece each located object's pixels show) and the scene's own geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/room_layout.hpp"
#include "rendered_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;

namespace {

Eigen::Isometry3d colour_join_pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// The fraction of an object's pixels that show instance `id`.
double colour_join_share(const LocatedObject& o, const LabelImage& instance, std::uint16_t id) {
  std::size_t n = 0;
  for (std::uint32_t i : o.indices) n += instance.data[i] == id;
  return o.indices.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(o.indices.size());
}

// Objects most of whose pixels show instance `id`.
std::size_t colour_join_count(const LocateResult& r, const LabelImage& instance, std::uint16_t id) {
  std::size_t n = 0;
  for (const LocatedObject& o : r.objects) n += colour_join_share(o, instance, id) > 0.5;
  return n;
}

// A D435 at `distance_m` from the world origin, `pitch_deg` above the floor, turned by `azimuth`.
Eigen::Isometry3d colour_join_camera(double distance_m, double pitch_deg, double azimuth) {
  const double pitch = pitch_deg * M_PI / 180;
  const Eigen::Vector3d eye = distance_m * Eigen::Vector3d(std::sin(azimuth) * std::cos(pitch),
                                                           -std::cos(azimuth) * std::cos(pitch), std::sin(pitch));
  return test::look_at(eye, Eigen::Vector3d(0, 0, 0.05));
}

LocateParams colour_join_off() {
  LocateParams p = LocateParams::standard();
  p.segment.breaks.join_same_colour = false;
  return p;
}

}  // namespace

// Two cylinders of one colour, the Table C.1 row r 2 cm h 7 cm on r 4 cm h 8 cm, from 1.2-1.6 m at
// 30-40 degrees (the rooms' D435 views): with the colour image one object, whose box centre is
// within 2 cm of the composite's; without it, the split cuts it at the crease in most frames.
TEST(ColourJoin, ACompositeOfOneColourIsOneObject) {
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  const synth::PrimitiveShape shape = synth::make_two_cylinders(0.02, 0.07, 0.04, 0.08);
  const double height = shape.bbox_size_m().z();
  int split_without_colour = 0, whole_with_colour = 0, centred_with_colour = 0;
  const int frames = 6;
  for (int seed = 1; seed <= frames; ++seed) {
    const Eigen::Isometry3d T_world_obj = colour_join_pose(0.01 * seed, -0.02, height / 2, 0.4 * seed);
    const std::vector<test::ScenePiece> pieces = {{synth::primitive_mesh(shape), T_world_obj}};
    const Eigen::Isometry3d T_world_cam = colour_join_camera(1.2 + 0.08 * seed, 30.0 + 2.0 * seed, 0.3 * seed);
    const test::RenderedScene s = test::render_scene(pieces, T_world_cam, camera, synth::SensorKind::d435,
                                                     static_cast<std::uint64_t>(seed), true, {{23, 190, 207}});
    PlaneLocator with_rule;
    LocateResult coloured;
    with_rule.locate(s.depth, camera, std::nullopt, {}, &s.color, coloured);
    ASSERT_TRUE(coloured.ok()) << "seed " << seed << ": " << coloured.message;
    const LocateResult depth_only = with_rule.locate(s.depth, camera);
    ASSERT_TRUE(depth_only.ok()) << "seed " << seed << ": " << depth_only.message;
    split_without_colour += colour_join_count(depth_only, s.instance, 1) >= 2;
    const std::size_t parts = colour_join_count(coloured, s.instance, 1);
    whole_with_colour += parts == 1;
    const Eigen::Vector3d centre = (T_world_cam.inverse() * T_world_obj).translation();
    for (const LocatedObject& o : coloured.objects) {
      if (colour_join_share(o, s.instance, 1) <= 0.5) continue;
      centred_with_colour += parts == 1 && (o.T_cam_obj.translation() - centre).norm() < 0.02;
    }
    std::printf("seed %d: %zu parts with colour, %zu without\n", seed, parts, colour_join_count(depth_only, s.instance, 1));
  }
  EXPECT_GE(split_without_colour, 4);
  EXPECT_EQ(whole_with_colour, frames);
  EXPECT_EQ(centred_with_colour, frames);
}

// A blue box stacked on a red one (the frames of Containers.AStackedBoxIsNotAContent, at 0.9 m):
// with the colour image still two objects, the upper box exactly one, no object showing both; with
// both boxes red the colour rule joins them (colour is what tells them apart). Without the colour
// image every frame gives the objects the locator gives with the rule off.
TEST(ColourJoin, StackedBoxesOfTwoColoursStayTwo) {
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  int joined_when_one_colour = 0;
  for (int seed = 1; seed <= 4; ++seed) {
    const double yaw = 0.5 * seed, pitch = (45.0 + 8.0 * seed) * M_PI / 180;
    const synth::Rgb red{214, 39, 40}, blue{31, 119, 180};
    const std::vector<test::ScenePiece> pieces = {
        {synth::box_mesh({0.2, 0.15, 0.08}), colour_join_pose(0, 0, 0.04, yaw)},
        {synth::box_mesh({0.1, 0.08, 0.06}), colour_join_pose(0.02 * std::cos(seed), 0.01, 0.11, yaw + 0.3)}};
    const Eigen::Vector3d eye = 0.9 * Eigen::Vector3d(0, -std::cos(pitch), std::sin(pitch));
    const Eigen::Isometry3d T_world_cam = test::look_at(eye, Eigen::Vector3d::Zero());
    const test::RenderedScene s = test::render_scene(pieces, T_world_cam, camera, synth::SensorKind::d435,
                                                     static_cast<std::uint64_t>(seed), true, {red, blue});
    PlaneLocator locator;
    LocateResult r;
    locator.locate(s.depth, camera, std::nullopt, {}, &s.color, r);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_EQ(colour_join_count(r, s.instance, 2), 1u) << "seed " << seed;
    EXPECT_GE(colour_join_count(r, s.instance, 1), 1u) << "seed " << seed;
    for (const LocatedObject& o : r.objects) {
      EXPECT_TRUE(colour_join_share(o, s.instance, 1) > 0.9 || colour_join_share(o, s.instance, 2) > 0.9) << "seed " << seed;
    }
    // Depth only: the same objects as with the rule off.
    const LocateResult depth_only = locator.locate(s.depth, camera);
    PlaneLocator off(colour_join_off());
    LocateResult off_coloured;
    off.locate(s.depth, camera, std::nullopt, {}, &s.color, off_coloured);
    ASSERT_EQ(depth_only.objects.size(), off_coloured.objects.size()) << "seed " << seed;
    for (std::size_t k = 0; k < depth_only.objects.size(); ++k) {
      EXPECT_EQ(depth_only.objects[k].indices, off_coloured.objects[k].indices) << "seed " << seed << ", object " << k;
    }
    // One colour for both: one object shows both boxes.
    const test::RenderedScene same = test::render_scene(pieces, T_world_cam, camera, synth::SensorKind::d435,
                                                        static_cast<std::uint64_t>(seed), true, {red, red});
    LocateResult joined;
    locator.locate(same.depth, camera, std::nullopt, {}, &same.color, joined);
    ASSERT_TRUE(joined.ok()) << joined.message;
    for (const LocatedObject& o : joined.objects) {
      joined_when_one_colour += colour_join_share(o, same.instance, 1) > 0.2 && colour_join_share(o, same.instance, 2) > 0.2;
    }
    std::printf("seed %d: %zu objects with colour, %zu without, %zu with one colour\n", seed, r.objects.size(),
                depth_only.objects.size(), joined.objects.size());
  }
  EXPECT_GE(joined_when_one_colour, 3);
}

// The rule's parameters are checked where the split runs.
TEST(ColourJoin, BadParametersAreNamed) {
  segment::SurfaceBreakParams p;
  p.join_same_colour = true;
  p.join_max_colour_angle_rad = -0.1;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"SurfaceBreakParams.join_max_colour_angle_rad", "[0, pi]"});
  p = {};
  p.join_same_colour = true;
  p.join_max_brightness_ratio = 0.5;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"SurfaceBreakParams.join_max_brightness_ratio", ">= 1"});
  p = {};
  p.join_same_colour = true;
  p.join_band_px = 0;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"SurfaceBreakParams.join_band_px", "[1, 16]"});
  p.join_band_px = 3;
  p.join_hole_px = -1;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"SurfaceBreakParams.join_hole_px", "[0, 16]"});
  p.join_hole_px = 0;  // touching pieces only
  EXPECT_NO_THROW(p.validate());
  p.join_max_hole_m = 0;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"SurfaceBreakParams.join_max_hole_m", "> 0"});
  p.join_same_colour = false;  // not read when off
  EXPECT_NO_THROW(p.validate());
  LocateParams locate = LocateParams::standard();
  locate.segment.breaks.join_band_px = 17;
  test::expect_error<InvalidArgument>([&] { locate.validate(); }, {"breaks.join_band_px", "[1, 16]"});
}
