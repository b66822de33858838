// The locator in synthetic rooms (synth/room_layout.hpp: a table on a floor, walls, furniture, five
// primitives on the top, D435 noise), the figures of bench/eval_locate_rooms on a smaller run: how
// often the chosen plane is the table top, and the precision, recall and centre error of the objects
// on it. Errors are computed here from the synthetic ground truth (the top is z = 0 of the room's
// world frame; an object counts when its box centre is within 2 cm of a true object's centre, each
// true object once), not with the evaluate stage's matching.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pose6d/core/statistics.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"

using namespace pose6d;

namespace {

struct RoomFigures {
  int frames = 0, top_found = 0, reported = 0, true_positives = 0, targets = 0, targets_found = 0;
  std::vector<double> centre_mm;
};

// With `colour`, the locator also gets the rendered colour image (as bench/eval_locate_rooms does
// by default, and a D435 gives it).
RoomFigures run_rooms(int frames, std::uint64_t seed, bool colour) {
  synth::SynthParams sp;
  sp.layout = synth::LayoutKind::room;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = colour;
  sp.write_masks = false;
  sp.seed = seed;
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(seed);
  synth::FrameGenerator generator(models, sp);
  estimate::PlaneLocator locator(estimate::LocateParams::standard());
  synth::SynthFrame frame;
  estimate::LocateResult r;
  RoomFigures fig;
  fig.frames = frames;
  for (int f = 0; f < frames; ++f) {
    generator.make(f, 0, frame, true);
    locator.locate(frame.depth, sp.camera, std::nullopt, {}, colour ? &frame.render.color : nullptr, r);
    // The top z = 0 in the camera frame: normal R^T e_z, offset the camera's height.
    const Eigen::Vector3d up = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
    const double d_true = frame.T_world_cam.translation().z();
    if (r.ok() || r.reason == segment::Reason::nothing_found) {
      const Eigen::Vector3d n = r.plane.normal.cast<double>().normalized();
      const double angle_deg = std::acos(std::clamp(n.dot(up), -1.0, 1.0)) * 180.0 / M_PI;
      fig.top_found += angle_deg < 2.0 && std::abs(r.plane.d - d_true) < 0.01;
    }
    std::vector<bool> taken(frame.gt.size(), false);
    for (std::size_t k = 0; k < frame.gt.size(); ++k) fig.targets += frame.info[k].visib_fract >= sp.target_min_visib_fract;
    for (const estimate::LocatedObject& o : r.objects) {
      ++fig.reported;
      std::size_t best = frame.gt.size();
      double best_m = 0.02;
      for (std::size_t k = 0; k < frame.gt.size(); ++k) {
        const double e = (frame.gt[k].T_cam_obj.translation() - o.T_cam_obj.translation()).norm();
        if (!taken[k] && e < best_m) best = k, best_m = e;
      }
      if (best == frame.gt.size()) continue;
      taken[best] = true;
      ++fig.true_positives;
      fig.targets_found += frame.info[best].visib_fract >= sp.target_min_visib_fract;
      fig.centre_mm.push_back(best_m * 1e3);
    }
  }
  return fig;
}

}  // namespace

namespace {
// One room frame of seed 1 through the locator: the angle (degrees) between the chosen plane's
// normal and the top's, and its offset error (metres), against the frame's exact camera pose.
struct PlaneError {
  double angle_deg = 0, offset_m = 0;
};
PlaneError support_error(int frame_id, const estimate::LocateParams& params) {
  synth::SynthParams sp;
  sp.layout = synth::LayoutKind::room;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.write_masks = false;
  sp.seed = 1;
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(1);
  synth::FrameGenerator generator(models, sp);
  synth::SynthFrame frame;
  generator.make(frame_id, 0, frame, false);
  estimate::PlaneLocator locator(params);
  const estimate::LocateResult r = locator.locate(frame.depth, sp.camera, std::nullopt, {});
  const Eigen::Vector3d up = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n = r.plane.normal.cast<double>().normalized();
  return {std::acos(std::clamp(n.dot(up), -1.0, 1.0)) * 180.0 / M_PI, std::abs(r.plane.d - frame.T_world_cam.translation().z())};
}
}  // namespace

// Seed 1, frame 1: the sequential fit's 1 cm band holds the table top and a furniture top at about
// its height, and its plane is tilted (1.7 degrees, 3.9 cm off at the camera). Refitted on the
// top's own piece (WorkspaceParams::refit_on_piece) it is the top.
TEST(Rooms, TheSupportIsRefittedOnTheTopItself) {
  estimate::LocateParams params = estimate::LocateParams::standard();
  params.segment.workspace.refit_on_piece = false;
  const PlaneError band = support_error(1, params);
  EXPECT_GT(band.angle_deg, 1.0);  // the case is there
  EXPECT_GT(band.offset_m, 0.02);
  const PlaneError piece = support_error(1, estimate::LocateParams::standard());
  EXPECT_LT(piece.angle_deg, 0.2);
  EXPECT_LT(piece.offset_m, 0.003);
}

// Seed 1, frame 22: without T_world_cam, a wall facing the camera had the most points standing in
// front of it. Planes whose normal is more than 80 degrees from the image's up do not compete.
TEST(Rooms, AWallFacingTheCameraIsNotTheSupport) {
  estimate::LocateParams params = estimate::LocateParams::standard();
  params.segment.workspace.max_image_up_angle_rad = M_PI;  // the rule off: every plane competes
  EXPECT_GT(support_error(22, params).angle_deg, 60.0);
  const PlaneError chosen = support_error(22, estimate::LocateParams::standard());
  EXPECT_LT(chosen.angle_deg, 2.0);
  EXPECT_LT(chosen.offset_m, 0.01);
}

// 30 frames of seed 2 (the defaults were set on seed 1), depth only, about 2 s. Measured: the top in 26 of 30
// frames, precision 0.574 (109 / 190), recall 0.727 (109 / 150), centre median 7.14 mm; the guard
// sits one frame, about 1.3 points and 0.55 mm below that. Before the points were smoothed along
// their rays (LocateParams::ray_smoothing_px) and the top taken as the highest surface
// (top_depth_m): 25, 0.505, 0.680, 8.74 mm. Before the refit on the top's own piece
// (refit_support_plane) and the image's up the top was found in 18, at the same precision and
// recall: the 2 cm centre criterion, not the plane, holds them back (docs/benchmarks.md).
TEST(Rooms, TheTableTopAndItsObjectsAreFound) {
  const RoomFigures fig = run_rooms(30, 2, false);
  ASSERT_GT(fig.reported, 0);
  ASSERT_GT(fig.targets, 0);
  const double precision = static_cast<double>(fig.true_positives) / fig.reported;
  const double recall = static_cast<double>(fig.targets_found) / fig.targets;
  std::printf("top %d / %d, precision %.3f (%d / %d), recall %.3f (%d / %d), centre median %.2f mm\n", fig.top_found,
              fig.frames, precision, fig.true_positives, fig.reported, recall, fig.targets_found, fig.targets,
              median(fig.centre_mm));
  EXPECT_GE(fig.top_found, 25);
  EXPECT_GE(precision, 0.56);
  EXPECT_GE(recall, 0.715);
  EXPECT_LE(median(fig.centre_mm), 7.7);
}

// The same 30 frames with their colour image: the colour join (segment::SurfaceBreakParams::
// join_same_colour) makes the composites cut at their crease one object again. Measured: the top
// in 26 of 30 (the plane does not use colour), precision 0.771 (121 / 157), recall 0.807 (121 / 150),
// centre median 7.20 mm (depth only: 0.574, 0.727, 7.14 mm); the guard sits one frame and about 3 %
// below that.
TEST(Rooms, WithColourTheCompositesAreWhole) {
  const RoomFigures fig = run_rooms(30, 2, true);
  ASSERT_GT(fig.reported, 0);
  ASSERT_GT(fig.targets, 0);
  const double precision = static_cast<double>(fig.true_positives) / fig.reported;
  const double recall = static_cast<double>(fig.targets_found) / fig.targets;
  std::printf("top %d / %d, precision %.3f (%d / %d), recall %.3f (%d / %d), centre median %.2f mm\n", fig.top_found,
              fig.frames, precision, fig.true_positives, fig.reported, recall, fig.targets_found, fig.targets,
              median(fig.centre_mm));
  EXPECT_GE(fig.top_found, 25);
  EXPECT_GE(precision, 0.75);
  EXPECT_GE(recall, 0.785);
  EXPECT_LE(median(fig.centre_mm), 7.45);
}
