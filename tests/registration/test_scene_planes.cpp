#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/registration/register_object.hpp"
#include "pose6d/registration/scene_planes.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
using test::expect_error;

// The driller rendered exactly (no sensor noise) 0.25 m before a wall: the wall's points leave the
// PPF scene, the driller's stay. Which point is which is told from the depth alone (the wall is the
// plane z = wall_z of the camera frame), not by the code under test.
TEST(ScenePlanes, TheWallLeavesThePpfSceneAndTheObjectStays) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(5);
  const Eigen::Isometry3d T = test::random_view(rng);
  const double wall_z = T.translation().z() + 0.25;
  const RegistrationScene scene =
      make_registration_scene(test::rendered_depth(m, T, synth::SensorKind::none, 1), test::lmo_camera());
  ASSERT_EQ(scene.planes.size(), 1u);  // the wall; the driller holds no plane of 3 % of the frame
  EXPECT_GT(std::abs(scene.planes[0].normal.z()), 0.999f);
  EXPECT_NEAR(std::abs(scene.planes[0].d), wall_z, 0.002);
  ASSERT_EQ(scene.keep.size(), scene.normals_cloud.size());
  const PointCloud& c = scene.normals_cloud;
  std::size_t wall = 0, wall_dropped = 0, object = 0, object_kept = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.valid(i) || !std::isfinite(c.nx[i])) continue;
    if (std::abs(c.z[i] - wall_z) < 0.002) {
      ++wall;
      wall_dropped += scene.keep[i] == 0;
    } else if (c.z[i] < wall_z - 0.02) {
      ++object;
      object_kept += scene.keep[i] != 0;
    }
  }
  ASSERT_GT(wall, 10000u);
  ASSERT_GT(object, 300u);
  EXPECT_GT(static_cast<double>(wall_dropped) / static_cast<double>(wall), 0.99);
  EXPECT_EQ(object_kept, object);
}

// The real LM-O frame: the table and the room's planes leave the PPF scene, the annotated objects'
// points stay. An object's points are found independently of the planes: the decimated pixels onto
// which the ground-truth pose projects the model's eval points, where the measured point is within
// 1 cm of the projected model point.
TEST(ScenePlanes, TheRealLmoTableLeavesAndItsObjectsStay) {
  POSE6D_REQUIRE_DATA();
  const std::string root = test::shared_data("lmo");
  const auto gt = io::read_scene_gt(root + "/test/000002/scene_gt.json").at(3);
  const auto info = io::read_scene_gt_info(root + "/test/000002/scene_gt_info.json").at(3);
  const RegistrationScene scene =
      make_registration_scene(io::read_depth(root + "/test/000002/depth/000003.png"), test::lmo_camera());
  ASSERT_FALSE(scene.planes.empty());
  ASSERT_EQ(scene.keep.size(), scene.normals_cloud.size());
  const PointCloud& c = scene.normals_cloud;
  std::size_t valid = 0, dropped = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.valid(i)) continue;
    ++valid;
    dropped += scene.keep[i] == 0;
  }
  // The table and the desk are about a third of the frame (measured: docs/benchmarks.md).
  EXPECT_GT(static_cast<double>(dropped) / static_cast<double>(valid), 0.3);

  const CameraIntrinsics cam = test::lmo_camera();
  const int step = SceneParams{}.normal_decimation;
  std::size_t all_on_objects = 0, all_kept = 0;
  for (std::size_t k = 0; k < gt.size(); ++k) {
    if (info[k].visib_fract < 0.5) continue;
    const model::ObjectModel& m = test::lmo_models().at(gt[k].obj_id);
    std::size_t on_object = 0, kept = 0;
    std::vector<std::uint8_t> seen(c.size(), 0);
    for (const Eigen::Vector3d& p_obj : m.eval_points) {
      const Eigen::Vector3d p = gt[k].T_cam_obj * p_obj;
      const int u = static_cast<int>(std::lround((cam.fx * p.x() / p.z() + cam.cx) / step));
      const int v = static_cast<int>(std::lround((cam.fy * p.y() / p.z() + cam.cy) / step));
      if (u < 0 || v < 0 || u >= static_cast<int>(c.width) || v >= static_cast<int>(c.height)) continue;
      const std::size_t i = static_cast<std::size_t>(v) * c.width + static_cast<std::size_t>(u);
      if (seen[i] || !c.valid(i)) continue;
      seen[i] = 1;
      if ((Eigen::Vector3d(c.x[i], c.y[i], c.z[i]) - p).norm() > 0.01) continue;
      ++on_object;
      kept += scene.keep[i] != 0;
    }
    ASSERT_GT(on_object, 30u) << "obj " << gt[k].obj_id;
    // An object's upward faces within a centimetre of the table go with it (the holepuncher's base
    // plate: 20 of its 144 points, measured); its sides and higher faces stay.
    EXPECT_GT(static_cast<double>(kept) / static_cast<double>(on_object), 0.8) << "obj " << gt[k].obj_id;
    all_on_objects += on_object;
    all_kept += kept;
  }
  // Measured: 3205 of 3240 (98.9 %).
  EXPECT_GT(static_cast<double>(all_kept) / static_cast<double>(all_on_objects), 0.97);
}

TEST(ScenePlanes, OffKeepsEveryPointAndFindsNoPlane) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(5);
  SceneParams params;
  params.planes.enabled = false;
  const RegistrationScene scene =
      make_registration_scene(test::rendered_depth(m, test::random_view(rng), synth::SensorKind::none, 1),
                              test::lmo_camera(), nullptr, params);
  EXPECT_TRUE(scene.planes.empty());
  EXPECT_TRUE(scene.keep.empty());  // "" = every point
  const ScenePlanes none = find_scene_planes(scene.normals_cloud, params.planes);
  EXPECT_TRUE(none.planes.empty());
  EXPECT_EQ(none.removed, 0u);
  EXPECT_EQ(none.on_plane.size(), scene.normals_cloud.size());
}

TEST(ScenePlanes, BadInputIsAClearError) {
  ScenePlaneParams bad;
  bad.max_planes = 0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"ScenePlaneParams.max_planes", "[1, 32]", "0"});
  bad = {};
  bad.max_normal_angle_deg = 95;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"ScenePlaneParams.max_normal_angle_deg", "(0, 90]", "95"});
  bad = {};
  bad.distance_m = 0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"ScenePlaneParams.distance_m", "(0, 0.1]"});
  SceneParams scene;
  scene.planes.min_extent_fraction = 2;
  expect_error<InvalidArgument>([&] { scene.validate(); }, {"ScenePlaneParams.min_extent_fraction", "[0, 1]"});
  PointCloud no_normals;
  no_normals.x = {0.0f};
  no_normals.y = {0.0f};
  no_normals.z = {1.0f};
  no_normals.width = 1;
  expect_error<InvalidArgument>([&] { find_scene_planes(no_normals); }, {"find_scene_planes", "no normals"});
}

}  // namespace
