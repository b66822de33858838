// Every synth parameter struct's validate(): the defaults pass, and a bad field is reported with the
// struct's and the field's name, the allowed range and the value, by validate() and by the function
// that uses the struct.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "pose6d/core/error.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/gt_info.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/scene_layout.hpp"
#include "pose6d/synth/sensor.hpp"
#include "pose6d/synth/stable_poses.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

TEST(SynthParams, DefaultsAreValid) {
  EXPECT_NO_THROW(D435Params().validate());
  EXPECT_NO_THROW(KinectParams().validate());
  EXPECT_NO_THROW(SensorParams().validate());
  EXPECT_NO_THROW(StablePoseParams().validate());
  EXPECT_NO_THROW(PrimitiveMeshParams().validate());
  EXPECT_NO_THROW(TabletopParams().validate());
  EXPECT_NO_THROW(SingleParams().validate());
  EXPECT_NO_THROW(SynthParams().validate());
  EXPECT_NO_THROW(RenderParams().validate());
  EXPECT_NO_THROW(GtInfoParams().validate());
  EXPECT_NO_THROW(BoxSceneParams().validate());
}

TEST(SynthParams, SensorFieldsAreNamed) {
  D435Params d;
  d.baseline_m = -0.05;
  expect_error<InvalidArgument>([&] { d.validate(); }, {"D435Params.baseline_m must be finite and > 0, got -0.05"});
  d = D435Params();
  d.grazing_start_rad = 1.5;  // beyond grazing_full_rad = 1.4835
  expect_error<InvalidArgument>([&] { d.validate(); }, {"D435Params.grazing_start_rad", "grazing_full_rad", "got 1.5"});
  d = D435Params();
  d.max_depth_m = 0.1;
  expect_error<InvalidArgument>([&] { d.validate(); }, {"D435Params.max_depth_m", "> min_depth_m = 0.28", "got 0.1"});
  KinectParams k;
  k.lateral_sigma_px = 2.0;
  expect_error<InvalidArgument>([&] { k.validate(); }, {"KinectParams.lateral_sigma_px must be in [0, 1], got 2"});
  SensorParams s;
  s.kind = static_cast<SensorKind>(7);
  expect_error<InvalidArgument>([&] { s.validate(); }, {"SensorParams.kind must be none, d435 or kinect, got 7"});
  // The user of the struct checks it: the simulator, also for the model not chosen.
  s = SensorParams();
  s.kinect.edge_jump_rel = kNaN;
  expect_error<InvalidArgument>([&] { SensorSimulator sim(s); }, {"KinectParams.edge_jump_rel", "got nan"});
}

TEST(SynthParams, StablePoseAndPrimitiveMeshFieldsAreNamed) {
  StablePoseParams p;
  p.facet_merge_angle_rad = 2.0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"StablePoseParams.facet_merge_angle_rad must be in [0, 1.5), got 2"});
  expect_error<InvalidArgument>([&] { stable_poses(primitive_mesh(make_cube(0.05)), p); }, {"StablePoseParams.facet_merge_angle_rad"});
  PrimitiveMeshParams m;
  m.cylinder_segments = 30;
  expect_error<InvalidArgument>([&] { m.validate(); },
                                {"PrimitiveMeshParams.cylinder_segments must be a multiple of 4 and >= 8, got 30"});
}

TEST(SynthParams, LayoutFieldsAreNamed) {
  TabletopParams t;
  t.distance_max_m = 0.5;  // below distance_min_m = 0.6
  expect_error<InvalidArgument>([&] { t.validate(); }, {"TabletopParams.distance_max_m", ">= distance_min_m = 0.6", "got 0.5"});
  t = TabletopParams();
  t.objects = 0;
  expect_error<InvalidArgument>([&] { t.validate(); }, {"TabletopParams.objects must be >= 1, got 0"});
  SingleParams s;
  s.z_min_m = -1.0;
  expect_error<InvalidArgument>([&] { s.validate(); }, {"SingleParams.z_min_m must be finite and > 0, got -1"});
  s = SingleParams();
  s.max_tries = 0;
  expect_error<InvalidArgument>([&] { s.validate(); }, {"SingleParams.max_tries must be >= 1, got 0"});
}

TEST(SynthParams, DatasetFieldsAreNamed) {
  SynthParams p;
  p.images_per_scene = 0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"SynthParams.images_per_scene must be >= 1, got 0"});
  p = SynthParams();
  p.split = "../test";
  expect_error<InvalidArgument>([&] { p.validate(); }, {"SynthParams.split must be a plain folder name, got '../test'"});
  p = SynthParams();
  p.target_min_visib_fract = 1.5;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"SynthParams.target_min_visib_fract must be in [0, 1], got 1.5"});
  p = SynthParams();
  p.camera.width = 0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"SynthParams.camera.width must be > 0"});
  // Nested structs are checked too, by their own names.
  p = SynthParams();
  p.tabletop.min_gap_m = -0.01;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"TabletopParams.min_gap_m must be finite and >= 0, got -0.01"});
  const std::vector<SynthObject> models = make_primitive_objects(1);
  p = SynthParams();
  p.gt_info.delta_mm = -1.0;
  expect_error<InvalidArgument>([&] { FrameGenerator generator(models, p); }, {"GtInfoParams.delta_mm must be finite and >= 0, got -1"});
}

TEST(SynthParams, RenderGtInfoAndBoxSceneFieldsAreNamed) {
  RenderParams r;
  r.far_m = 0.005;  // nearer than near_m = 0.01
  expect_error<InvalidArgument>([&] { r.validate(); }, {"RenderParams.far_m must be > near_m = 0.01, got 0.005"});
  expect_error<InvalidArgument>([&] { Renderer renderer(r); }, {"RenderParams.far_m"});
  r = RenderParams();
  r.ambient = -0.1;
  expect_error<InvalidArgument>([&] { GtInfoCalculator calculator(GtInfoParams(), r); }, {"RenderParams.ambient must be in [0, 1], got -0.1"});
  GtInfoParams g;
  g.delta_mm = kNaN;
  expect_error<InvalidArgument>([&] { g.validate(); }, {"GtInfoParams.delta_mm", "got nan"});
  BoxSceneParams b;
  b.camera_pitch_rad = 2.0;
  expect_error<InvalidArgument>([&] { make_box_scene(b); }, {"BoxSceneParams.camera_pitch_rad must be in (0, pi/2], got 2"});
  b = BoxSceneParams();
  b.width_m = 0.0;
  expect_error<InvalidArgument>([&] { b.validate(); }, {"BoxSceneParams.width_m must be finite and > 0, got 0"});
}

TEST(SynthParams, PrimitiveSetFieldsAreNamed) {
  PrimitiveSetParams p;
  EXPECT_NO_THROW(p.validate());
  p.variants = 0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"PrimitiveSetParams.variants must be >= 1, got 0"});
  expect_error<InvalidArgument>([&] { make_primitive_objects(1, p); }, {"PrimitiveSetParams.variants"});
}
