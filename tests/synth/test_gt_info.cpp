// BOP ground-truth info on scenes whose figures can be worked out by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/synth/gt_info.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/sensor.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;
using pose6d::test::shared_data;

namespace {

RenderObject at(const TriangleMesh& mesh, double x, double y, double z) {
  RenderObject o;
  o.mesh = &mesh;
  o.T_cam_obj.translation() = Eigen::Vector3d(x, y, z);
  return o;
}

// What the camera measures of these objects: their depth, exact, in mm.
DepthImage measure(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects) {
  RenderParams params;
  params.shade = false;
  Renderer renderer(params);
  RenderedFrame frame;
  renderer.render(camera, objects, std::nullopt, frame);
  DepthImage depth;
  quantise_depth(frame.depth, camera, depth);
  return depth;
}

int count(const Image<std::uint8_t>& mask) {
  int n = 0;
  for (std::uint8_t v : mask.data) {
    EXPECT_TRUE(v == 0 || v == 255);
    n += v != 0 ? 1 : 0;
  }
  return n;
}

}  // namespace

TEST(GtInfo, AnUnoccludedObjectIsFullyVisible) {
  const CameraIntrinsics camera;
  const TriangleMesh cube = primitive_mesh(make_cube(0.1));
  const std::vector<RenderObject> objects = {at(cube, 0.02, -0.01, 0.8)};
  const DepthImage measured = measure(camera, objects);
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  std::vector<Image<std::uint8_t>> masks, visib;
  calc.compute(camera, objects, measured, info, &masks, &visib);
  ASSERT_EQ(info.size(), 1u);
  const io::GtInfo& g = info[0];
  // A 10 cm cube face-on at 0.75 m (its front face): about (617.3 * 0.1 / 0.75)^2 = 6774 pixels.
  EXPECT_NEAR(g.px_count_all, 6774, 6774 * 0.02);
  EXPECT_EQ(g.px_count_valid, g.px_count_all);
  EXPECT_EQ(g.px_count_visib, g.px_count_all);
  EXPECT_DOUBLE_EQ(g.visib_fract, 1.0);
  EXPECT_EQ(count(masks[0]), g.px_count_all);
  EXPECT_EQ(count(visib[0]), g.px_count_all);
  // calc_2d_bbox: [x_min, y_min, x_max - x_min, y_max - y_min] of the silhouette.
  int x_min = 1 << 20, x_max = -1, y_min = 1 << 20, y_max = -1;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      if (masks[0].at(u, v) == 0) continue;
      x_min = std::min(x_min, u), x_max = std::max(x_max, u), y_min = std::min(y_min, v), y_max = std::max(y_max, v);
    }
  }
  EXPECT_EQ(g.bbox_obj, (std::array<int, 4>{x_min, y_min, x_max - x_min, y_max - y_min}));
  EXPECT_EQ(g.bbox_visib, g.bbox_obj);
  const double side_px = camera.fx * 0.1 / 0.75;
  EXPECT_NEAR(g.bbox_obj[2], side_px - 1, 1.5);
  EXPECT_NEAR(g.bbox_obj[0], camera.cx + camera.fx * (0.02 - 0.05) / 0.75, 1.0);
}

TEST(GtInfo, AnObjectHalfHiddenBehindAnotherIsAboutHalfVisible) {
  const CameraIntrinsics camera;
  // A 20 x 20 cm plate facing the camera at 1 m, centred on the optical axis, and in front of it at
  // 0.8 m a larger plate whose right edge lies on the optical axis: it hides exactly the left half.
  const TriangleMesh back = primitive_mesh(make_cuboid(0.2, 0.2, 0.01));
  const TriangleMesh front = primitive_mesh(make_cuboid(0.4, 0.4, 0.01));
  std::vector<RenderObject> objects = {at(back, 0.0, 0.0, 1.0), at(front, -0.2, 0.0, 0.8)};
  const DepthImage measured = measure(camera, objects);
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  std::vector<Image<std::uint8_t>> masks, visib;
  calc.compute(camera, objects, measured, info, &masks, &visib);
  ASSERT_EQ(info.size(), 2u);
  const io::GtInfo& g = info[0];
  // (617.3 * 0.2 / 0.995)^2 = 15,400 pixels, half of them visible.
  EXPECT_NEAR(g.px_count_all, 15400, 15400 * 0.02);
  EXPECT_NEAR(g.visib_fract, 0.5, 0.01);
  EXPECT_EQ(g.px_count_valid, g.px_count_all);  // something is measured everywhere
  EXPECT_EQ(count(visib[0]), g.px_count_visib);
  EXPECT_EQ(count(masks[0]), g.px_count_all);
  // The visible box starts at the image column of the optical axis.
  EXPECT_NEAR(g.bbox_visib[0], camera.cx, 1.0);
  EXPECT_NEAR(g.bbox_visib[2], g.bbox_obj[2] / 2.0, 1.5);
  EXPECT_EQ(g.bbox_visib[1], g.bbox_obj[1]);
  EXPECT_DOUBLE_EQ(info[1].visib_fract, 1.0);  // the front plate, cut by nothing
}

TEST(GtInfo, VisibilityToleranceIsFifteenMillimetresAndMissingDepthCountsAsVisible) {
  const CameraIntrinsics camera;
  const TriangleMesh cube = primitive_mesh(make_cube(0.1));
  const std::vector<RenderObject> objects = {at(cube, 0.0, 0.0, 0.8)};
  const DepthImage exact = measure(camera, objects);
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  auto shifted = [&](int mm) {
    DepthImage d = exact;
    for (std::uint16_t& v : d.data) v = v > 0 ? static_cast<std::uint16_t>(v + mm) : 0;
    return d;
  };
  // Something measured 10 mm in front of the object (by distance along the ray: 10 mm of depth is a
  // little more) still lets it count as visible; 20 mm in front hides it (BOP's delta = 15 mm).
  calc.compute(camera, objects, shifted(-10), info);
  EXPECT_DOUBLE_EQ(info[0].visib_fract, 1.0);
  calc.compute(camera, objects, shifted(-20), info);
  EXPECT_EQ(info[0].px_count_visib, 0);
  EXPECT_EQ(info[0].bbox_visib, (std::array<int, 4>{-1, -1, -1, -1}));
  EXPECT_EQ(info[0].bbox_obj, (std::array<int, 4>{-1, -1, -1, -1}));  // only given for visible objects
  // Measured behind the object: visible (the toolkit tests d_model - d_test <= delta only).
  calc.compute(camera, objects, shifted(+200), info);
  EXPECT_DOUBLE_EQ(info[0].visib_fract, 1.0);
  // No measurement at all: visible (visib_mode bop19), but no valid pixel.
  calc.compute(camera, objects, DepthImage(camera.width, camera.height, 1, 0), info);
  EXPECT_DOUBLE_EQ(info[0].visib_fract, 1.0);
  EXPECT_EQ(info[0].px_count_valid, 0);
}

TEST(GtInfo, TruncatedObjectsAreCountedWholeOnThePaddedCanvas) {
  const CameraIntrinsics camera;
  // A 10 x 10 x 1 cm plate facing the camera at 0.8 m, its centre on the left image border.
  const TriangleMesh plate = primitive_mesh(make_cuboid(0.1, 0.1, 0.01));
  const double x = (0.0 - camera.cx) * 0.795 / camera.fx;
  const std::vector<RenderObject> objects = {at(plate, x, 0.0, 0.8)};
  const DepthImage measured = measure(camera, objects);
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  std::vector<Image<std::uint8_t>> masks;
  calc.compute(camera, objects, measured, info, &masks);
  const io::GtInfo& g = info[0];
  const double side_px = camera.fx * 0.1 / 0.795;  // 77.6 pixels: 6,030 in all, plus a sliver of side face
  EXPECT_NEAR(g.px_count_all, side_px * side_px, 0.06 * side_px * side_px);
  const int in_image = count(masks[0]);
  EXPECT_NEAR(static_cast<double>(in_image) / g.px_count_all, 0.5, 0.05);
  EXPECT_EQ(g.px_count_visib, in_image);
  EXPECT_DOUBLE_EQ(g.visib_fract, static_cast<double>(in_image) / g.px_count_all);
  EXPECT_NEAR(g.bbox_obj[0], -side_px / 2, 2.0);  // the box of the whole silhouette starts left of the image
  EXPECT_EQ(g.bbox_visib[0], 0);
  // An object entirely out of view: nothing visible.
  const std::vector<RenderObject> away = {at(plate, 2.0, 0.0, 0.8)};
  calc.compute(camera, away, measure(camera, away), info);
  EXPECT_EQ(info[0].px_count_visib, 0);
  EXPECT_DOUBLE_EQ(info[0].visib_fract, 0.0);
  EXPECT_EQ(info[0].bbox_obj[0], -1);
}

TEST(GtInfo, BadInputIsANamedInvalidArgument) {
  GtInfoParams p;
  p.delta_mm = -1;
  expect_error<InvalidArgument>([&p] { GtInfoCalculator c(p); }, {"delta_mm"});
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  expect_error<InvalidArgument>([&] { calc.compute(CameraIntrinsics{}, {}, DepthImage(320, 240, 1, 0), info); },
                                {"320x240", "640x480"});
}

TEST(GtInfo, ReproducesTheBopToolkitsFiguresOnLmoScene2Image3) {
  POSE6D_REQUIRE_DATA();
  // The toolkit's own scene_gt_info.json for this image was computed from the same models, poses,
  // camera and depth with its OpenGL renderer: our figures must agree up to rasterisation details.
  CameraIntrinsics camera = io::read_scene_camera(shared_data("lmo/test/000002/scene_camera.json")).at(3).camera;
  const CameraIntrinsics base = io::read_camera_json(shared_data("lmo/camera.json"));
  camera.width = base.width;
  camera.height = base.height;
  const std::vector<io::GtPose> gt = io::read_scene_gt(shared_data("lmo/test/000002/scene_gt.json")).at(3);
  const std::vector<io::GtInfo> bop = io::read_scene_gt_info(shared_data("lmo/test/000002/scene_gt_info.json")).at(3);
  const DepthImage measured = io::read_depth(shared_data("lmo/test/000002/depth/000003.png"));
  std::map<int, TriangleMesh> meshes;
  std::vector<RenderObject> objects;
  for (const io::GtPose& g : gt) {
    char name[64];
    std::snprintf(name, sizeof name, "lmo/models/obj_%06d.ply", g.obj_id);
    if (meshes.count(g.obj_id) == 0) meshes[g.obj_id] = io::read_ply_mesh(shared_data(name), 0.001);
  }
  for (const io::GtPose& g : gt) {
    RenderObject o;
    o.mesh = &meshes.at(g.obj_id);
    o.T_cam_obj = g.T_cam_obj;
    objects.push_back(o);
  }
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  calc.compute(camera, objects, measured, info);
  ASSERT_EQ(info.size(), bop.size());
  for (std::size_t k = 0; k < info.size(); ++k) {
    const io::GtInfo& ours = info[k];
    const io::GtInfo& ref = bop[k];
    SCOPED_TRACE("instance " + std::to_string(k) + " (obj " + std::to_string(gt[k].obj_id) + ")");
    EXPECT_NEAR(ours.px_count_all, ref.px_count_all, 0.02 * ref.px_count_all + 20);
    EXPECT_NEAR(ours.px_count_valid, ref.px_count_valid, 0.02 * ref.px_count_valid + 20);
    EXPECT_NEAR(ours.px_count_visib, ref.px_count_visib, 0.03 * ref.px_count_visib + 20);
    EXPECT_NEAR(ours.visib_fract, ref.visib_fract, 0.02);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(ours.bbox_obj[static_cast<std::size_t>(i)], ref.bbox_obj[static_cast<std::size_t>(i)], 2) << "bbox_obj " << i;
    }
    std::printf("[ figures  ] LM-O 2/3 obj %2d: visib_fract %.3f (BOP %.3f), px_count_all %d (BOP %d)\n", gt[k].obj_id,
                ours.visib_fract, ref.visib_fract, ours.px_count_all, ref.px_count_all);
  }
}

TEST(GtInfo, ANonFinitePoseIsANamedError) {
  const CameraIntrinsics camera;
  const TriangleMesh cube = primitive_mesh(make_cube(0.1));
  std::vector<RenderObject> objects = {at(cube, 0.02, -0.01, 0.8)};
  const DepthImage measured = measure(camera, objects);
  objects[0].T_cam_obj.translation().x() = std::nan("");
  GtInfoCalculator calc;
  std::vector<io::GtInfo> info;
  try {
    calc.compute(camera, objects, measured, info, nullptr, nullptr);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("T_cam_obj holds NaN"), std::string::npos) << e.what();
  }
}
