// A caller's segmentation (Region::labels, `pose6d locate --segments`) obeys the locator's workspace
// (segment::WorkspaceParams) as its own clusters do: only what stands on the chosen plane inside its
// extent, of an object's height and footprint, is reported. The scene is rendered exactly and with
// the D435 model: table A (the support), a box and a 0.75 m bar on it, and beside it a lower table
// B with a tall box on it; every piece is one label (from the renderer's instance image).
// Expected: A's box only; with the workspace off, every label standing above A's plane.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/synth/room_layout.hpp"
#include "rendered_scene.hpp"

using namespace pose6d;
using namespace pose6d::estimate;

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// pieces: 1 table A (top at 0.70 m), 2 table B (top at 0.60 m, 5 cm beside A), 3 the box on A,
// 4 a 0.2 m tall box on B (its upper half above A's plane, outside A's extent), 5 the bar on A
// (longer than max_footprint_m). (A table B higher than A would show the band of its side faces
// at A's height as a piece of A's plane, which then stretches A's extent over B.)
std::vector<test::ScenePiece> two_tables() {
  return {{synth::box_mesh({0.9, 0.7, 0.7}), at(0.0, 0.0, 0.35)},
          {synth::box_mesh({0.5, 0.5, 0.6}), at(0.75, 0.0, 0.3)},
          {synth::box_mesh({0.16, 0.12, 0.12}), at(-0.1, -0.1, 0.76)},
          {synth::box_mesh({0.08, 0.08, 0.2}), at(0.75, 0.0, 0.7)},
          {synth::box_mesh({0.75, 0.05, 0.05}), at(0.0, 0.2, 0.725)}};
}

}  // namespace

TEST(SegmentsWorkspace, OnlyTheSupportsObjectsAreReported) {
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  const Eigen::Isometry3d T_world_cam = test::look_at({0.2, -1.0, 1.45}, {0.25, 0.0, 0.72});
  const auto pieces = two_tables();
  int frames = 0;
  for (std::uint64_t seed : {0u, 1u, 2u, 3u}) {
    // Seed 0: exact depth; else the D435 model, whose flying and shifted edge pixels a label taken
    // from the exact silhouette holds too (they widen the box, so only the exact frame checks sizes).
    const synth::SensorKind sensor = seed == 0 ? synth::SensorKind::none : synth::SensorKind::d435;
    const test::RenderedScene scene = test::render_scene(pieces, T_world_cam, camera, sensor, seed, true);
    Region region;
    region.labels = test::labels_of(scene.instance, {3, 4, 5});  // box on A, box on B, the bar
    PlaneLocator locator(LocateParams::standard());
    const LocateResult r = locator.locate(scene.depth, camera, std::nullopt, region);
    // The support is table A's top (world z = 0.70): its normal the world's up, 0.75 m below the camera.
    const Eigen::Vector3d up = T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_GT(r.plane.normal.cast<double>().dot(up), std::cos(1.0 * M_PI / 180)) << "seed " << seed;
    ASSERT_NEAR(r.plane.d, 1.45 - 0.70, 0.01) << "seed " << seed;
    // Only the box on A: 160 x 120 x 120 mm, its centre where it was placed.
    ASSERT_EQ(r.objects.size(), 1u) << "seed " << seed;
    const LocatedObject& box = r.objects[0];
    if (sensor == synth::SensorKind::none) {
      EXPECT_NEAR(box.length, 0.16, 0.005);
      EXPECT_NEAR(box.width, 0.12, 0.005);
      EXPECT_NEAR(box.height, 0.12, 0.005);
    }
    const Eigen::Vector3d centre = T_world_cam * box.T_cam_obj.translation();
    EXPECT_LT((centre - Eigen::Vector3d(-0.1, -0.1, 0.76)).norm(), 0.01) << "seed " << seed;
    // Every reported pixel is the box's (label 1).
    for (std::uint32_t i : box.indices) ASSERT_EQ(region.labels->data[i], 1) << "pixel " << i;

    // The workspace off: every label above A's plane is an object (box on A, box on B's top half, bar).
    LocateParams open = LocateParams::standard();
    open.segment.workspace.restrict = false;
    PlaneLocator everywhere(open);
    const LocateResult all = everywhere.locate(scene.depth, camera, std::nullopt, region);
    ASSERT_TRUE(all.ok()) << all.message;
    EXPECT_EQ(all.objects.size(), 3u) << "seed " << seed;
    ++frames;
  }
  EXPECT_EQ(frames, 4);
}
