// Determinism of the synth stage (the reliability checks): every random choice (primitive sizes, tabletop layout,
// camera, single-object pose, sensor noise) comes from a stream keyed by (seed, purpose, scene,
// image), so the same seed gives the same bits, whatever was made before, and another seed gives
// something else. None of the synth stage is multi-threaded. (Also tested elsewhere: the sizes of
// one primitive in test_primitives, the arrangement in test_scene_layout, the sensor in
// test_sensor, whole datasets byte for byte in test_dataset.)
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/scene_layout.hpp"
#include "synth_fixtures.hpp"

using namespace pose6d;
using namespace pose6d::synth;

namespace {

bool same_bits(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), 16 * sizeof(double)) == 0;
}

SynthParams d435_tabletop(std::uint64_t seed) {
  SynthParams p;
  p.tabletop.objects = 4;
  p.sensor.kind = SensorKind::d435;
  p.seed = seed;
  return p;
}

}  // namespace

TEST(DeterminismSynth, PrimitiveModelsSameSeedSameMeshesOtherSeedOtherSizes) {
  PrimitiveSetParams params;
  params.variants = 2;
  const std::vector<SynthObject> a = make_primitive_objects(41, params), b = make_primitive_objects(41, params);
  const std::vector<SynthObject> c = make_primitive_objects(42, params);
  ASSERT_EQ(a.size(), 14u);
  ASSERT_EQ(b.size(), a.size());
  int differing = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].model->mesh.vertices, b[k].model->mesh.vertices) << k;
    EXPECT_EQ(a[k].model->mesh.faces, b[k].model->mesh.faces) << k;
    EXPECT_EQ(a[k].model->diameter_m, b[k].model->diameter_m) << k;
    differing += a[k].model->mesh.vertices != c[k].model->mesh.vertices ? 1 : 0;
  }
  EXPECT_GE(differing, 10);  // the fixed-size rows of Table C.1 may coincide; most sizes do not
}

TEST(DeterminismSynth, TabletopCameraAndSinglePoseSameSeedSameBitsOtherSeedOther) {
  const TabletopParams params;
  const TabletopScene scene = make_tabletop_scene(test::primitive_models(3), params, 5, 2);
  const Eigen::Isometry3d a = sample_tabletop_camera(scene, params, 5, 2, 7);
  EXPECT_TRUE(same_bits(a, sample_tabletop_camera(scene, params, 5, 2, 7)));
  EXPECT_FALSE(same_bits(a, sample_tabletop_camera(scene, params, 6, 2, 7)));
  EXPECT_FALSE(same_bits(a, sample_tabletop_camera(scene, params, 5, 2, 8)));

  const SingleParams single;
  const CameraIntrinsics camera;
  const Eigen::Isometry3d s = sample_single_pose(test::primitive_models(3)[1], camera, single, 9, 0, 3);
  EXPECT_TRUE(same_bits(s, sample_single_pose(test::primitive_models(3)[1], camera, single, 9, 0, 3)));
  EXPECT_FALSE(same_bits(s, sample_single_pose(test::primitive_models(3)[1], camera, single, 10, 0, 3)));
}

TEST(DeterminismSynth, AFrameIsTheSameWhateverWasMadeBeforeAndAnotherSeedDiffers) {
  // Frame (1, 2) from a fresh generator and from one that made other frames (of another scene too)
  // first: the same layout, camera, exact depth and noisy depth, bit for bit.
  FrameGenerator fresh(test::primitive_models(3), d435_tabletop(8));
  FrameGenerator used(test::primitive_models(3), d435_tabletop(8));
  SynthFrame a, b, scratch;
  used.make(0, 0, scratch, false);
  used.make(1, 5, scratch, true);
  fresh.make(1, 2, a, true);
  used.make(1, 2, b, true);
  ASSERT_FALSE(a.gt.empty());
  EXPECT_TRUE(same_bits(a.T_world_cam, b.T_world_cam));
  ASSERT_EQ(a.gt.size(), b.gt.size());
  for (std::size_t k = 0; k < a.gt.size(); ++k) {
    EXPECT_EQ(a.gt[k].obj_id, b.gt[k].obj_id);
    EXPECT_TRUE(same_bits(a.gt[k].T_cam_obj, b.gt[k].T_cam_obj)) << k;
  }
  EXPECT_EQ(a.render.depth.data, b.render.depth.data);
  EXPECT_EQ(a.depth.data, b.depth.data);
  ASSERT_EQ(a.info.size(), b.info.size());
  for (std::size_t k = 0; k < a.info.size(); ++k) EXPECT_EQ(a.info[k].px_count_visib, b.info[k].px_count_visib) << k;

  FrameGenerator other(test::primitive_models(3), d435_tabletop(9));
  SynthFrame c;
  other.make(1, 2, c, false);
  EXPECT_FALSE(same_bits(a.T_world_cam, c.T_world_cam));
  EXPECT_NE(a.depth.data, c.depth.data);
}
