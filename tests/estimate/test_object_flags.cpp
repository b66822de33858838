// LocatedObject::truncated / occluded on rendered tabletop frames whose truth is known apart from
// the locator: the renderer's instance image (which pixels are each box's, whether one touches the
// border) and calc_gt_info's visib_fract (synth/gt_info.hpp: the share of each box's whole
// silhouette that is seen), on exact depth and through the D435 model, whose stereo shadow leaves a
// band without depth beside every silhouette.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/object_flags.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/synth/gt_info.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/sensor.hpp"

namespace pose6d::estimate {
namespace {

struct Box {
  double x, y, length, width, height;  // world: bottom centre on the table z = 0, metres
};

struct Scene {
  CameraIntrinsics camera;
  DepthImage depth;
  LabelImage instance;
  std::vector<io::GtInfo> info;
  std::vector<Eigen::Isometry3d> T_cam_box;
};

// A camera 0.9 m from the table's origin, 50 degrees above it, looking at it; noise-free depth, or
// the D435 model's (seeded) when d435_seed is given. The truth (visib_fract) is of the exact depth.
Scene render(const std::vector<Box>& boxes, const Eigen::Vector3d& look_at = Eigen::Vector3d::Zero(),
             std::optional<std::uint64_t> d435_seed = std::nullopt) {
  Scene s;
  const double pitch = 50.0 * M_PI / 180, distance = 0.9;
  const Eigen::Vector3d eye = look_at + distance * Eigen::Vector3d(0, -std::cos(pitch), std::sin(pitch));
  const Eigen::Vector3d z = (look_at - eye).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized(),
                        y = z.cross(x);
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear() << x, y, z;
  T_world_cam.translation() = eye;
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  std::vector<TriangleMesh> meshes;
  for (const Box& b : boxes) meshes.push_back(synth::primitive_mesh(synth::make_cuboid(b.length, b.width, b.height)));
  std::vector<synth::RenderObject> objects;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
    T_world_box.translation() = Eigen::Vector3d(boxes[k].x, boxes[k].y, boxes[k].height / 2);
    s.T_cam_box.push_back(T_cam_world * T_world_box);
    objects.push_back({&meshes[k], s.T_cam_box.back(), std::nullopt, true});
  }
  synth::SupportPlane table;
  table.normal = T_cam_world.linear() * Eigen::Vector3d::UnitZ();
  table.offset_m = -table.normal.dot(T_cam_world.translation());
  synth::RenderParams rp;
  rp.shade = false;
  synth::Renderer renderer(rp);
  synth::RenderedFrame frame;
  renderer.render(s.camera, objects, table, frame);
  s.depth = DepthImage(frame.depth.width, frame.depth.height);
  for (std::size_t i = 0; i < frame.depth.data.size(); ++i) {
    s.depth.data[i] = static_cast<std::uint16_t>(std::lround(frame.depth.data[i] / s.camera.metres_per_unit()));
  }
  s.instance = frame.instance;
  synth::GtInfoCalculator gt({}, rp);
  gt.compute(s.camera, objects, s.depth, s.info);
  if (d435_seed) {
    synth::SensorParams sp;
    sp.kind = synth::SensorKind::d435;
    synth::SensorSimulator(sp).simulate(frame.depth, s.camera, *d435_seed, s.depth);
  }
  return s;
}

// The located object nearest to box k's centre (within 3 cm), or null.
const LocatedObject* object_of(const LocateResult& r, const Scene& s, std::size_t k) {
  const LocatedObject* best = nullptr;
  double best_d = 0.03;
  for (const LocatedObject& o : r.objects) {
    const double d = (o.T_cam_obj.translation() - s.T_cam_box[k].translation()).norm();
    if (d < best_d) best = &o, best_d = d;
  }
  return best;
}

bool touches_border(const LabelImage& instance, std::uint16_t id) {
  for (int v = 0; v < instance.height; ++v) {
    for (int u = 0; u < instance.width; ++u) {
      const bool border = u == 0 || v == 0 || u == instance.width - 1 || v == instance.height - 1;
      if (border && instance.at(u, v) == id) return true;
    }
  }
  return false;
}

TEST(ObjectFlags, WholeBoxesInViewAreNeitherTruncatedNorOccluded) {
  const Scene s = render({{-0.12, 0.0, 0.10, 0.08, 0.10}, {0.12, 0.02, 0.08, 0.08, 0.06}});
  PlaneLocator locator;
  const LocateResult r = locator.locate(s.depth, s.camera);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.objects.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    ASSERT_DOUBLE_EQ(s.info[k].visib_fract, 1.0);  // the truth: wholly in view, nothing in front
    ASSERT_FALSE(touches_border(s.instance, static_cast<std::uint16_t>(k + 1)));
    const LocatedObject* o = object_of(r, s, k);
    ASSERT_NE(o, nullptr) << "box " << k;
    EXPECT_FALSE(o->truncated) << "box " << k;
    EXPECT_FALSE(o->occluded) << "box " << k;
  }
}

TEST(ObjectFlags, ABoxCutByTheImageBorderIsTruncated) {
  // The camera looks 0.33 m to the right of the first box: it stands across the left border.
  const Scene s = render({{-0.12, 0.0, 0.12, 0.08, 0.10}, {0.30, 0.0, 0.08, 0.08, 0.06}}, {0.33, 0.0, 0.0});
  ASSERT_TRUE(touches_border(s.instance, 1));
  ASSERT_LT(s.info[0].bbox_obj[0], 0);      // its whole silhouette starts left of the image
  ASSERT_GT(s.info[0].visib_fract, 0.2);    // but enough of it is seen to be located
  ASSERT_LT(s.info[0].visib_fract, 0.9);
  ASSERT_FALSE(touches_border(s.instance, 2));
  PlaneLocator locator;
  const LocateResult r = locator.locate(s.depth, s.camera);
  ASSERT_TRUE(r.ok()) << r.message;
  bool found_cut = false;
  for (const LocatedObject& o : r.objects) {
    // The cut box's located centre is not its true one (its box is a lower bound): find it by its pixels.
    std::size_t on_box = 0;
    for (std::uint32_t i : o.indices) on_box += s.instance.data[i] == 1;
    if (on_box * 2 > o.indices.size()) {
      found_cut = true;
      EXPECT_TRUE(o.truncated);
      EXPECT_LT(o.length, 0.12f);  // the lower bound the flag warns of
    }
  }
  EXPECT_TRUE(found_cut);
  const LocatedObject* whole = object_of(r, s, 1);
  ASSERT_NE(whole, nullptr);
  EXPECT_FALSE(whole->truncated);
  EXPECT_FALSE(whole->occluded);
}

TEST(ObjectFlags, ABoxPartlyBehindAnotherIsOccludedAndTheOneInFrontIsNot) {
  // A tall box 10 cm in front of a lower, wider one (as the camera sees them): it hides the back
  // box's lower middle.
  const Scene s = render({{0.0, -0.08, 0.08, 0.06, 0.16}, {0.0, 0.08, 0.20, 0.08, 0.12}});
  ASSERT_DOUBLE_EQ(s.info[0].visib_fract, 1.0);
  ASSERT_LT(s.info[1].visib_fract, 0.9);
  ASSERT_GT(s.info[1].visib_fract, 0.5);
  PlaneLocator locator;
  const LocateResult r = locator.locate(s.depth, s.camera);
  ASSERT_TRUE(r.ok()) << r.message;
  const LocatedObject* front = object_of(r, s, 0);
  ASSERT_NE(front, nullptr);
  EXPECT_FALSE(front->occluded);
  EXPECT_FALSE(front->truncated);
  // The back box may be one object or two parts (the occlusion merge joins a plane cut in two):
  // every located part of it is occluded.
  std::size_t parts = 0;
  for (const LocatedObject& o : r.objects) {
    std::size_t on_box = 0;
    for (std::uint32_t i : o.indices) on_box += s.instance.data[i] == 2;
    if (on_box * 2 <= o.indices.size()) continue;
    ++parts;
    EXPECT_TRUE(o.occluded);
    EXPECT_FALSE(o.truncated);
  }
  EXPECT_GE(parts, 1u);
}

TEST(ObjectFlags, TheSearchRegionsBorderTruncatesToo) {
  const Scene s = render({{-0.12, 0.0, 0.10, 0.08, 0.10}, {0.12, 0.02, 0.08, 0.08, 0.06}});
  // The ROI's left edge through the first box's middle column of pixels.
  int u_min = s.instance.width, u_max = 0;
  for (int v = 0; v < s.instance.height; ++v) {
    for (int u = 0; u < s.instance.width; ++u) {
      if (s.instance.at(u, v) == 1) u_min = std::min(u_min, u), u_max = std::max(u_max, u);
    }
  }
  Region region;
  const int cut = (u_min + u_max) / 2;
  region.roi = Eigen::Vector4i(cut, 0, s.instance.width - cut, s.instance.height);
  PlaneLocator locator;
  const LocateResult r = locator.locate(s.depth, s.camera, std::nullopt, region);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.objects.size(), 2u);
  std::size_t truncated = 0;
  for (const LocatedObject& o : r.objects) {
    std::size_t on_first = 0;
    for (std::uint32_t i : o.indices) on_first += s.instance.data[i] == 1;
    EXPECT_EQ(o.truncated, on_first * 2 > o.indices.size());
    truncated += o.truncated;
  }
  EXPECT_EQ(truncated, 1u);
}

// Pixels without depth that touch box k's true silhouette from outside (the stereo shadow, flying
// pixels dropped at its edge), on the rendered truth's instance image.
std::size_t missing_beside(const Scene& s, std::uint16_t id) {
  std::size_t n = 0;
  for (int v = 1; v + 1 < s.instance.height; ++v) {
    for (int u = 1; u + 1 < s.instance.width; ++u) {
      if (s.instance.at(u, v) == id || s.depth.at(u, v) != 0) continue;
      n += s.instance.at(u - 1, v) == id || s.instance.at(u + 1, v) == id || s.instance.at(u, v - 1) == id ||
           s.instance.at(u, v + 1) == id;
    }
  }
  return n;
}

// Through the D435 model: boxes with nothing in front (visib_fract 1) have the missing-depth band
// beside them, and are not occluded; counting that band as hidden (missing_depth_hides with a
// 3-pixel probe, the rule before) flags them. Five seeds of noise, two layouts.
TEST(ObjectFlags, TheD435ShadowBandIsNotAnOccluder) {
  const std::vector<std::vector<Box>> layouts = {{{-0.12, 0.0, 0.10, 0.08, 0.10}, {0.12, 0.02, 0.08, 0.08, 0.06}},
                                                 {{-0.05, -0.1, 0.06, 0.06, 0.14}, {0.1, 0.12, 0.16, 0.10, 0.08}}};
  ObjectFlagParams old_rule;
  old_rule.missing_depth_hides = true;
  old_rule.probe_px = 3;
  LocateParams with_old = LocateParams::standard();
  with_old.flags = old_rule;
  std::size_t boxes = 0, flagged_by_old_rule = 0;
  for (const std::vector<Box>& layout : layouts) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Scene s = render(layout, Eigen::Vector3d::Zero(), seed);
      PlaneLocator locator;
      const LocateResult r = locator.locate(s.depth, s.camera);
      PlaneLocator old_locator(with_old);
      const LocateResult r_old = old_locator.locate(s.depth, s.camera);
      ASSERT_TRUE(r.ok()) << r.message;
      for (std::size_t k = 0; k < layout.size(); ++k) {
        ASSERT_DOUBLE_EQ(s.info[k].visib_fract, 1.0);
        EXPECT_GT(missing_beside(s, static_cast<std::uint16_t>(k + 1)), 20u) << "box " << k << " seed " << seed;
        const LocatedObject* o = object_of(r, s, k);
        ASSERT_NE(o, nullptr) << "box " << k << " seed " << seed;
        EXPECT_FALSE(o->occluded) << "box " << k << " seed " << seed;
        EXPECT_FALSE(o->truncated) << "box " << k << " seed " << seed;
        const LocatedObject* o_old = object_of(r_old, s, k);
        flagged_by_old_rule += o_old != nullptr && o_old->occluded;
        ++boxes;
      }
    }
  }
  EXPECT_EQ(boxes, 20u);
  EXPECT_GE(flagged_by_old_rule, 10u);  // the band would flag at least half of them
}

// Through the D435 model, an occluder on either side of the box behind it (the shadow of the
// occluder falls on the back box on one side, between the two): the back box is occluded, the one
// in front is not.
TEST(ObjectFlags, UnderD435NoiseABoxBehindAnotherIsOccludedOnEitherSide) {
  for (const double side : {-0.07, 0.07}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Scene s = render({{side, -0.08, 0.08, 0.06, 0.16}, {0.0, 0.08, 0.22, 0.08, 0.12}}, Eigen::Vector3d::Zero(), seed);
      ASSERT_DOUBLE_EQ(s.info[0].visib_fract, 1.0);
      ASSERT_LT(s.info[1].visib_fract, 0.9);
      PlaneLocator locator;
      const LocateResult r = locator.locate(s.depth, s.camera);
      ASSERT_TRUE(r.ok()) << r.message;
      const LocatedObject* front = object_of(r, s, 0);
      ASSERT_NE(front, nullptr) << "side " << side << " seed " << seed;
      EXPECT_FALSE(front->occluded) << "side " << side << " seed " << seed;
      std::size_t parts = 0;
      for (const LocatedObject& o : r.objects) {
        std::size_t on_box = 0;
        for (std::uint32_t i : o.indices) on_box += s.instance.data[i] == 2;
        if (on_box * 2 <= o.indices.size()) continue;
        ++parts;
        EXPECT_TRUE(o.occluded) << "side " << side << " seed " << seed;
      }
      EXPECT_GE(parts, 1u) << "side " << side << " seed " << seed;
    }
  }
}

TEST(ObjectFlags, BadParametersAndPixelsAreErrors) {
  ObjectFlagParams p;
  p.probe_px = 0;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p = {};
  p.occluder_margin_m = -1;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p = {};
  p.min_hidden_fraction = 1.5;
  EXPECT_THROW(p.validate(), InvalidArgument);
  const std::vector<std::uint32_t> outside{100};
  const PointAt none = [](std::uint32_t, std::uint32_t, Eigen::Vector3f&) { return false; };
  EXPECT_THROW(object_flags({&outside}, 10, 10, none, segment::Plane{}, 0.01, Region{}, ObjectFlagParams{}),
               InvalidArgument);
}

}  // namespace
}  // namespace pose6d::estimate
