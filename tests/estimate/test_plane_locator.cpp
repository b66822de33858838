#include "pose6d/estimate/plane_locator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/transform.hpp"
#include "pose6d/evaluate/box_error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;
using namespace pose6d::evaluate;
using namespace pose6d::geometry;

namespace {

// Angle between the estimated and true box x axes, modulo the box's half turn, degrees.
double yaw_error_deg(const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt) {
  const double c = std::abs(est.linear().col(0).dot(gt.linear().col(0)));
  return std::acos(std::min(1.0, c)) * 180.0 / M_PI;
}

Eigen::Vector3d gt_centre(const synth::BoxScene& scene, const synth::BoxSceneParams& p) {
  return scene.T_cam_box * Eigen::Vector3d(0, 0, p.height_m / 2);  // the box frame sits at its bottom
}

}  // namespace

TEST(PlaneLocator, FindsTheDemoBoxWithAndWithoutItsSize) {
  for (double yaw : {0.1, 0.5, 1.3, 2.4}) {
    synth::BoxSceneParams p;
    p.box_yaw_rad = yaw;
    const synth::BoxScene scene = synth::make_box_scene(p);
    for (bool with_size : {true, false}) {
      LocateParams params;
      if (with_size) params.size_m = Eigen::Vector2f(0.20f, 0.12f);
      PlaneLocator locator(params);
      const LocateResult r = locator.locate(scene.depth, p.camera, scene.T_world_cam);
      ASSERT_TRUE(r.ok()) << r.message;
      ASSERT_EQ(r.objects.size(), 1u);
      const LocatedObject& o = r.objects[0];
      // Plane normal: the world z axis seen from the camera.
      const Eigen::Vector3d up_cam = scene.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
      EXPECT_LT(std::acos(std::min(1.0, up_cam.dot(r.plane.normal.cast<double>()))) * 180 / M_PI, 0.1);
      EXPECT_LT(yaw_error_deg(o.T_cam_obj, scene.T_cam_box), 1.0) << "yaw " << yaw << " size " << with_size;
      EXPECT_LT((o.T_cam_obj.translation() - gt_centre(scene, p)).norm(), 0.005) << "yaw " << yaw;
      EXPECT_NEAR(o.height, p.height_m, 0.004);
      if (!with_size) {
        EXPECT_NEAR(o.length, p.length_m, 0.006);
        EXPECT_NEAR(o.width, p.width_m, 0.006);
      }
      ASSERT_TRUE(o.T_world_obj.has_value());
      EXPECT_NEAR(o.T_world_obj->translation().z(), p.height_m / 2, 0.004);  // the box centre above the floor
      EXPECT_EQ(o.point_count, o.indices.size());
    }
  }
}

TEST(PlaneLocator, NothingOnThePlaneAndNoPlaneAreResults) {
  synth::BoxSceneParams p;
  p.height_m = 0.004;  // a 4 mm slab: within the plane's 1 cm band, so nothing stands on the floor
  const synth::BoxScene floor_only = synth::make_box_scene(p);
  PlaneLocator locator;
  const LocateResult r = locator.locate(floor_only.depth, p.camera);
  EXPECT_EQ(r.reason, segment::Reason::nothing_found) << r.message;
  EXPECT_TRUE(r.objects.empty());
  const LocateResult empty = locator.locate(DepthImage(640, 480, 1, 0), p.camera);
  EXPECT_FALSE(empty.ok());
  EXPECT_NE(empty.reason, segment::Reason::nothing_found);
}

TEST(PlaneLocator, RoiRestrictsTheSearch) {
  synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  PlaneLocator locator;
  Region corner;
  corner.roi = Eigen::Vector4i(0, 0, 50, 50);  // the box is in the image centre
  EXPECT_EQ(locator.locate(scene.depth, p.camera, std::nullopt, corner).reason, segment::Reason::nothing_found);
  Region centre;
  centre.roi = Eigen::Vector4i(220, 140, 200, 200);
  EXPECT_TRUE(locator.locate(scene.depth, p.camera, std::nullopt, centre).ok());
  LabelImage small(10, 10, 1, 1);
  Region bad;
  bad.mask = small;
  test::expect_error<InvalidArgument>([&] { locator.locate(scene.depth, p.camera, std::nullopt, bad); },
                                      {"mask", "10x10", "640x480"});
}

TEST(PlaneLocator, GivenLabelsReplaceTheClustering) {
  // A caller's segmentation (Region::labels): each label's pixels standing on the plane are one
  // object. Labelling the pixels DBSCAN found gives the same box; a label holding only floor
  // pixels stands on nothing and is not reported; a second label splits nothing else off.
  synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  PlaneLocator locator;
  const LocateResult found = locator.locate(scene.depth, p.camera);
  ASSERT_TRUE(found.ok()) << found.message;
  ASSERT_EQ(found.objects.size(), 1u);
  Region given;
  given.labels = LabelImage(scene.depth.width, scene.depth.height, 1, 0);
  for (std::uint32_t i : found.objects[0].indices) given.labels->data[i] = 7;
  for (int u = 0; u < 40; ++u) given.labels->data[static_cast<std::size_t>(5 * scene.depth.width + u)] = 3;  // floor only
  const LocateResult labelled = locator.locate(scene.depth, p.camera, std::nullopt, given);
  ASSERT_TRUE(labelled.ok()) << labelled.message;
  ASSERT_EQ(labelled.objects.size(), 1u);
  // The same pixels (gathered in pixel order rather than cluster order), so the same box up to the
  // yaw sweep's point subsampling, which follows the order.
  segment::Indices a = labelled.objects[0].indices, b = found.objects[0].indices;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  EXPECT_LT(translation_distance(labelled.objects[0].T_cam_obj, found.objects[0].T_cam_obj), 1e-3);
  EXPECT_LT(rotation_distance(labelled.objects[0].T_cam_obj, found.objects[0].T_cam_obj), 0.2 * M_PI / 180);
  // Labels on the floor alone: nothing stands on the plane.
  Region floor;
  floor.labels = LabelImage(scene.depth.width, scene.depth.height, 1, 0);
  for (int u = 0; u < 40; ++u) floor.labels->data[static_cast<std::size_t>(5 * scene.depth.width + u)] = 3;
  const LocateResult none = locator.locate(scene.depth, p.camera, std::nullopt, floor);
  EXPECT_EQ(none.reason, segment::Reason::nothing_found);
  test::expect_contains(none.message, "no label of at least 50 points");
}

TEST(PlaneLocator, DecimationKeepsThePoseAndTheFullResolutionPixels) {
  // Segmenting every 2nd pixel and taking the pose from the clusters' full-resolution pixels gives
  // the pose of the full-resolution run to within a millimetre and a tenth of a degree, and the
  // object's pixels are those of the full frame (pixel indices of the 640 x 480 image) less the
  // blocks on the silhouette whose own decimated pixel is background: a band up to step - 1 pixels
  // wide. Every 4th pixel (the fast preset) loses 7 % of them here and moves the centre 1.2 mm.
  synth::BoxSceneParams p;
  p.box_yaw_rad = 0.7;
  const synth::BoxScene scene = synth::make_box_scene(p);
  LocateParams full_params;
  full_params.decimation = 1;
  const LocateResult full = PlaneLocator(full_params).locate(scene.depth, p.camera);
  ASSERT_TRUE(full.ok()) << full.message;
  for (int step : {2, 4}) {
    LocateParams params;
    params.decimation = step;
    const LocateResult r = PlaneLocator(params).locate(scene.depth, p.camera);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.objects.size(), 1u);
    const LocatedObject& a = r.objects[0];
    const LocatedObject& b = full.objects[0];
    const double scale = step == 2 ? 1.0 : 2.0;
    EXPECT_LT((a.T_cam_obj.translation() - b.T_cam_obj.translation()).norm(), 0.001 * scale) << "step " << step;
    EXPECT_LT(yaw_error_deg(a.T_cam_obj, b.T_cam_obj), 0.1 * scale) << "step " << step;
    EXPECT_GT(static_cast<double>(a.point_count), (1.0 - 0.05 * scale) * static_cast<double>(b.point_count)) << "step " << step;
    EXPECT_LE(a.point_count, b.point_count + b.point_count / 50) << "step " << step;
    EXPECT_EQ(*std::max_element(a.indices.begin(), a.indices.end()) < 640u * 480u, true);
    // The plane's points are reported at full resolution too.
    EXPECT_NEAR(static_cast<double>(r.plane_indices.size()), static_cast<double>(full.plane_indices.size()),
                0.01 * static_cast<double>(full.plane_indices.size()));
  }
}

TEST(PlaneLocator, DepthAndOrganisedCloudAndReusedResultAgree) {
  synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  PlaneLocator locator;
  const LocateResult from_depth = locator.locate(scene.depth, p.camera);
  const LocateResult from_cloud = locator.locate(depth_to_cloud(scene.depth, p.camera));
  LocateResult reused;
  locator.locate(scene.depth, p.camera, std::nullopt, {}, reused);
  locator.locate(scene.depth, p.camera, std::nullopt, {}, reused);  // a second frame into the same result
  for (const LocateResult* r : {&from_cloud, static_cast<const LocateResult*>(&reused)}) {
    ASSERT_TRUE(r->ok()) << r->message;
    ASSERT_EQ(r->objects.size(), from_depth.objects.size());
    EXPECT_TRUE(r->objects[0].T_cam_obj.isApprox(from_depth.objects[0].T_cam_obj, 1e-5));
    EXPECT_EQ(r->objects[0].indices, from_depth.objects[0].indices);
    EXPECT_EQ(r->plane_indices, from_depth.plane_indices);
  }
  LocateParams no_plane_points;
  no_plane_points.report_plane_points = false;
  const LocateResult lean = PlaneLocator(no_plane_points).locate(scene.depth, p.camera);
  EXPECT_TRUE(lean.plane_indices.empty());
  EXPECT_TRUE(lean.objects[0].T_cam_obj.isApprox(from_depth.objects[0].T_cam_obj, 1e-9));
}

TEST(PlaneLocator, BadParametersAreErrors) {
  for (int step : {0, -1, 17}) {
    LocateParams p;
    p.decimation = step;
    EXPECT_THROW(PlaneLocator{p}, InvalidArgument) << step;
  }
  LocateParams p;
  p.top_window_m = 0;
  EXPECT_THROW(PlaneLocator{p}, InvalidArgument);
  LocateParams no_threads;
  no_threads.threads = 0;
  EXPECT_THROW(PlaneLocator{no_threads}, InvalidArgument);
  for (const LocateParams& preset : {LocateParams::fast(), LocateParams::standard(), LocateParams::accurate()})
    EXPECT_NO_THROW(PlaneLocator{preset});
}

namespace {

// Medians over the twenty frames below: centre (m), yaw (deg), plane normal (deg), worst extent (m).
struct NoisyBoxMedians {
  double centre_m = 0, yaw_deg = 0, normal_deg = 0, extent_m = 0;
};

// Twenty synthetic D435 frames (noise, holes, flying pixels) of one box of [PointNetGrasp]'s Table
// C.1 sizes on a table, cameras 0.5-1.5 m away at 30-89 degrees pitch, located without the size.
// The errors are against the renderer's exact ground truth: the centre, the yaw modulo the
// footprint's symmetry (evaluate/box_error.hpp, unit-tested in tests/evaluate/test_box_error.cpp),
// the table's normal. bench/eval_locate_synthetic measures the same on 200 other frames per preset
// (docs/benchmarks.md).
NoisyBoxMedians locate_noisy_d435_boxes(const LocateParams& params) {
  synth::SynthParams sp;
  sp.tabletop.objects = 1;
  sp.tabletop.distance_min_m = 0.5;
  sp.tabletop.distance_max_m = 1.5;
  sp.tabletop.pitch_min_rad = 30.0 * M_PI / 180;
  sp.tabletop.pitch_max_rad = 89.0 * M_PI / 180;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.seed = 11;
  std::vector<double> centre, yaw, normal, extent;
  PlaneLocator locator(params);
  LocateResult r;
  for (int f = 0; f < 20; ++f) {
    const auto kind = f % 2 ? synth::PrimitiveKind::cube : synth::PrimitiveKind::cuboid;
    const synth::PrimitiveShape shape = synth::sample_primitive(kind, 500 + static_cast<std::uint64_t>(f));
    std::vector<synth::SynthObject> models;
    models.push_back(synth::make_synth_object(
        model::make_object_model(1, "box", synth::primitive_mesh(shape), synth::primitive_symmetries(shape))));
    synth::FrameGenerator generator(models, sp);
    synth::SynthFrame frame;
    generator.make(f, 0, frame, false);
    EXPECT_EQ(frame.gt.size(), 1u);
    locator.locate(frame.depth, sp.camera, frame.T_world_cam, {}, r);
    EXPECT_TRUE(r.ok()) << "frame " << f << ": " << r.message;
    if (frame.gt.size() != 1 || !r.ok()) return {1e9, 1e9, 1e9, 1e9};
    const Eigen::Vector3d up = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
    const RestingFootprint truth = resting_footprint(frame.gt[0].T_cam_obj, models[0].model->bbox_size, up);
    const LocatedObject& o = r.objects[0];
    centre.push_back((o.T_cam_obj.translation() - frame.gt[0].T_cam_obj.translation()).norm());
    yaw.push_back(footprint_yaw_error_deg(o.T_cam_obj.linear().col(0), truth, up));
    // The angle from atan2 of the cross and dot products: acos of the dot product of a float normal
    // reads its rounding (|n| = 1 +- 6e-8) as up to 0.02 degrees, the size of the error measured.
    const Eigen::Vector3d n = r.plane.normal.cast<double>();
    normal.push_back(std::atan2(n.cross(up).norm(), std::abs(n.dot(up))) * 180 / M_PI);
    extent.push_back(std::max({std::abs(o.length - truth.length), std::abs(o.width - truth.width),
                               std::abs(o.height - truth.height)}));
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  const NoisyBoxMedians m{median(centre), median(yaw), median(normal), median(extent)};
  std::printf("[ locate   ] 20 noisy D435 boxes: centre %.3f mm, yaw %.3f deg, normal %.4f deg, extent %.3f mm (medians)\n",
              m.centre_m * 1e3, m.yaw_deg, m.normal_deg, m.extent_m * 1e3);
  return m;
}

}  // namespace

// Each preset's medians are guarded at what these twenty frames measure plus a small margin, not at
// the accuracy targets (centre 5 mm, yaw 1 degree, normal 0.5 degree: all met with room to spare),
// so that a regression of more than about 10 % fails here. The frames and the RANSAC are seeded:
// the figures are exact for this code; the ~10 % margins leave room for changes of floating-point
// order (a rewrite that must give the same results), not for a worse estimator.
TEST(PlaneLocator, StandardPresetOnNoisyD435BoxesKeepsItsMeasuredAccuracy) {
  const NoisyBoxMedians m = locate_noisy_d435_boxes(LocateParams::standard());
  // Measured, medians of the 20 frames: centre 1.435 mm, yaw 0.619 deg, normal 0.0078 deg, extent
  // 1.400 mm with the extents and height measured on the points smoothed along their rays
  // (LocateParams::ray_smoothing_px 2; the yaw stays on the measured points); before, 1.859 mm,
  // 0.619 deg, 0.0078 deg, 2.153 mm.
  EXPECT_LT(m.centre_m, 0.0016);
  EXPECT_LT(m.yaw_deg, 0.66);
  EXPECT_LT(m.normal_deg, 0.0086);
  EXPECT_LT(m.extent_m, 0.00155);
}

TEST(PlaneLocator, FastPresetOnNoisyD435BoxesKeepsItsMeasuredAccuracy) {
  const NoisyBoxMedians m = locate_noisy_d435_boxes(LocateParams::fast());
  // Measured, medians of the 20 frames: centre 2.392 mm, yaw 0.580 deg, normal 0.0097 deg, extent
  // 2.349 mm (before the smoothing along the rays: 2.863 mm, 0.580 deg, 0.0097 deg, 2.738 mm).
  EXPECT_LT(m.centre_m, 0.0027);
  EXPECT_LT(m.yaw_deg, 0.65);
  EXPECT_LT(m.normal_deg, 0.017);
  EXPECT_LT(m.extent_m, 0.0026);
}

TEST(PlaneLocator, AccuratePresetOnNoisyD435BoxesKeepsItsMeasuredAccuracy) {
  const NoisyBoxMedians m = locate_noisy_d435_boxes(LocateParams::accurate());
  // Measured, medians of the 20 frames: centre 0.834 mm, yaw 0.391 deg, normal 0.0060 deg, extent
  // 1.167 mm (before the smoothing along the rays: 1.412 mm, 0.391 deg, 0.0060 deg, 2.582 mm).
  EXPECT_LT(m.centre_m, 0.00095);
  EXPECT_LT(m.yaw_deg, 0.43);
  EXPECT_LT(m.normal_deg, 0.0078);
  EXPECT_LT(m.extent_m, 0.00127);
}

TEST(PlaneLocator, BitIdenticalWithOneAndTwoThreads) {
  // Same frame, same seed: the same plane, objects, poses and pixels with 1 and 2 threads, for
  // every preset (the accurate one runs at full resolution, where the threads do the most work).
  synth::BoxSceneParams p;
  p.box_yaw_rad = 1.1;
  const synth::BoxScene scene = synth::make_box_scene(p);
  for (LocateParams params : {LocateParams::fast(), LocateParams::standard(), LocateParams::accurate()}) {
    params.threads = 1;
    const LocateResult one = PlaneLocator(params).locate(scene.depth, p.camera);
    params.threads = 2;
    const LocateResult two = PlaneLocator(params).locate(scene.depth, p.camera);
    ASSERT_TRUE(one.ok()) << one.message;
    ASSERT_EQ(one.objects.size(), two.objects.size());
    EXPECT_EQ(one.plane.normal, two.plane.normal);
    EXPECT_EQ(one.plane.d, two.plane.d);
    EXPECT_EQ(one.plane_indices, two.plane_indices);
    for (std::size_t k = 0; k < one.objects.size(); ++k) {
      EXPECT_EQ(one.objects[k].T_cam_obj.matrix(), two.objects[k].T_cam_obj.matrix());
      EXPECT_EQ(one.objects[k].indices, two.objects[k].indices);
    }
  }
}

TEST(PlaneLocator, BoxOnPlaneSkipsInvalidPointsAndRefusesBadIndices) {
  synth::BoxSceneParams p;
  const synth::BoxScene scene = synth::make_box_scene(p);
  LocateParams params;
  params.decimation = 1;
  const LocateResult r = PlaneLocator(params).locate(scene.depth, p.camera);
  ASSERT_TRUE(r.ok()) << r.message;
  PointCloud cloud = depth_to_cloud(scene.depth, p.camera);
  const LocatedObject clean = box_on_plane(cloud, r.objects[0].indices, r.plane, params);
  EXPECT_TRUE(clean.T_cam_obj.isApprox(r.objects[0].T_cam_obj, 1e-6));
  // A NaN point among the indices is skipped, not averaged in.
  segment::Indices with_nan = r.objects[0].indices;
  with_nan.push_back(0);
  cloud.x[0] = std::nanf("");
  const LocatedObject skipped = box_on_plane(cloud, with_nan, r.plane, params);
  EXPECT_EQ(skipped.point_count, clean.point_count);
  EXPECT_TRUE(skipped.T_cam_obj.matrix().allFinite());
  segment::Indices outside = {static_cast<std::uint32_t>(cloud.size())};
  EXPECT_THROW(box_on_plane(cloud, outside, r.plane, params), InvalidArgument);
  segment::Plane bad = r.plane;
  bad.normal *= 2.0f;
  EXPECT_THROW(box_on_plane(cloud, r.objects[0].indices, bad, params), InvalidArgument);
}

TEST(PlaneLocator, PosePointCapKeepsTheBoxAndCountsEveryPoint) {
  // The demo box fills ~13k full-resolution pixels: capped at 8000 (the default) and at 2000 the
  // strided subset gives the pose of all points to a fraction of the accuracy targets, and
  // point_count still counts every pixel.
  synth::BoxSceneParams p;
  p.box_yaw_rad = 0.5;
  const synth::BoxScene scene = synth::make_box_scene(p);
  LocateParams all;
  all.max_pose_points = 0;
  const LocateResult ref = PlaneLocator(all).locate(scene.depth, p.camera);
  ASSERT_TRUE(ref.ok()) << ref.message;
  ASSERT_EQ(ref.objects.size(), 1u);
  ASSERT_GT(ref.objects[0].point_count, 10000u);
  for (std::size_t cap : {std::size_t{8000}, std::size_t{2000}}) {
    LocateParams capped;
    capped.max_pose_points = cap;
    const LocateResult r = PlaneLocator(capped).locate(scene.depth, p.camera);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.objects.size(), 1u);
    const LocatedObject& o = r.objects[0];
    EXPECT_EQ(o.point_count, ref.objects[0].point_count) << cap;
    EXPECT_EQ(o.indices, ref.objects[0].indices) << cap;
    EXPECT_LT((o.T_cam_obj.translation() - ref.objects[0].T_cam_obj.translation()).norm(), 0.001) << cap;
    EXPECT_LT(yaw_error_deg(o.T_cam_obj, ref.objects[0].T_cam_obj), 0.25) << cap;
    EXPECT_NEAR(o.length, ref.objects[0].length, 0.001) << cap;
    EXPECT_NEAR(o.width, ref.objects[0].width, 0.001) << cap;
    EXPECT_NEAR(o.height, ref.objects[0].height, 0.001) << cap;
    EXPECT_LT(yaw_error_deg(o.T_cam_obj, scene.T_cam_box), 1.0) << cap;
    EXPECT_LT((o.T_cam_obj.translation() - gt_centre(scene, p)).norm(), 0.005) << cap;
  }
}
