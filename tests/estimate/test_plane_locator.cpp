#include "pose6d/estimate/plane_locator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/box_error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"

using namespace pose6d;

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
      EXPECT_EQ(o.points, o.indices.size());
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
  SearchRegion corner;
  corner.roi = Eigen::Vector4i(0, 0, 50, 50);  // the box is in the image centre
  EXPECT_EQ(locator.locate(scene.depth, p.camera, std::nullopt, corner).reason, segment::Reason::nothing_found);
  SearchRegion centre;
  centre.roi = Eigen::Vector4i(220, 140, 200, 200);
  EXPECT_TRUE(locator.locate(scene.depth, p.camera, std::nullopt, centre).ok());
  LabelImage small(10, 10, 1, 1);
  SearchRegion bad;
  bad.mask = &small;
  EXPECT_THROW(locator.locate(scene.depth, p.camera, std::nullopt, bad), InvalidArgument);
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
    EXPECT_GT(static_cast<double>(a.points), (1.0 - 0.05 * scale) * static_cast<double>(b.points)) << "step " << step;
    EXPECT_LE(a.points, b.points + b.points / 50) << "step " << step;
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

TEST(PlaneLocator, MeetsIssue4TargetsOnNoisyD435Boxes) {
  // Twenty synthetic D435 frames (noise, holes, flying pixels) of one box of [PointNetGrasp]'s sizes on a
  // table, cameras 0.5-1.5 m away at 30-89 degrees pitch: the medians of issue 4's targets (centre
  // <= 5 mm, yaw <= 1 degree, plane normal <= 0.5 degree), and the extents measured without a size
  // within 5 mm. bench/eval_locate_synthetic measures the same on 200 frames per preset.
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
  PlaneLocator locator;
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
    ASSERT_EQ(frame.gt.size(), 1u);
    locator.locate(frame.depth, sp.camera, frame.T_world_cam, {}, r);
    ASSERT_TRUE(r.ok()) << "frame " << f << ": " << r.message;
    const Eigen::Vector3d up = frame.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
    const RestingFootprint truth = resting_footprint(frame.gt[0].T_cam_obj, models[0].model->bbox_size, up);
    const LocatedObject& o = r.objects[0];
    centre.push_back((o.T_cam_obj.translation() - frame.gt[0].T_cam_obj.translation()).norm());
    yaw.push_back(footprint_yaw_error_deg(o.T_cam_obj.linear().col(0), truth, up));
    normal.push_back(std::acos(std::min(1.0, std::abs(up.dot(r.plane.normal.cast<double>())))) * 180 / M_PI);
    extent.push_back(std::max({std::abs(o.length - truth.length), std::abs(o.width - truth.width),
                               std::abs(o.height - truth.height)}));
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  EXPECT_LT(median(centre), 0.005);
  EXPECT_LT(median(yaw), 1.0);
  EXPECT_LT(median(normal), 0.5);
  EXPECT_LT(median(extent), 0.005);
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
  EXPECT_EQ(skipped.points, clean.points);
  EXPECT_TRUE(skipped.T_cam_obj.matrix().allFinite());
  segment::Indices outside = {static_cast<std::uint32_t>(cloud.size())};
  EXPECT_THROW(box_on_plane(cloud, outside, r.plane, params), InvalidArgument);
  segment::Plane bad = r.plane;
  bad.normal *= 2.0f;
  EXPECT_THROW(box_on_plane(cloud, r.objects[0].indices, bad, params), InvalidArgument);
}
