// Every model of a folder in one frame (register_frame.hpp): depth in any BOP depth_scale, point-cloud
// model folders, the default cache folder, the outlines.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/overlay.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/model/surface_sampling.hpp"
#include "pose6d/registration/register_frame.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
namespace fs = std::filesystem;

model::ModelDatabase one_lmo_model(int obj_id) {
  model::ModelDatabase db;
  db.add(test::lmo_models().share(obj_id));
  return db;
}

// The same frame in 0.1 mm units (BOP's depth_scale 0.1) gives the same pose as in millimetres.
TEST(RegisterFrame, DepthInTenthsOfAMillimetreGivesTheSamePose) {
  POSE6D_REQUIRE_DATA();
  const model::ModelDatabase db = one_lmo_model(8);
  const model::ObjectModel& m = db.at(8);
  std::mt19937_64 rng(11);
  const Eigen::Isometry3d T = test::random_view(rng);
  const DepthImage mm = test::rendered_kinect(m, T, 5);
  DepthImage tenths = mm;
  for (std::uint16_t& d : tenths.data) d = static_cast<std::uint16_t>(d * 10);  // <= 6.5 m fits
  CameraIntrinsics camera = test::lmo_camera();
  const PreparedModels models = prepare_models(db, {}, {});
  const FrameRegistration a = register_frame(models, mm, camera);
  camera.depth_scale = 0.1;
  const FrameRegistration b = register_frame(models, tenths, camera);
  ASSERT_FALSE(a.found.empty());
  ASSERT_FALSE(b.found.empty());
  EXPECT_LT(evaluate::add_s_error(a.found[0].pose.T_cam_obj, T, m) / m.diameter_m, 0.1);
  EXPECT_LT((a.found[0].pose.T_cam_obj.translation() - b.found[0].pose.T_cam_obj.translation()).norm(), 1e-3);
  ASSERT_EQ(a.searches.size(), 1u);
  EXPECT_GT(a.searches[0].stats.match_ms, 0.0);
}

// A folder of the model's points with normals and no faces (a scan) finds the object too, through
// make_registration_model's point overload.
TEST(RegisterFrame, PointCloudModelFolderFindsTheObject) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(5);
  test::TempDir dir;
  PointCloud scan = model::sample_surface(m.mesh, 6000, 3);  // metres, with face normals
  io::write_ply(dir.file("obj_000005.ply"), scan);
  const model::ModelDatabase db = load_models_folder(dir.path().string(), 1.0);
  ASSERT_TRUE(db.at(5).mesh.faces.empty());
  const PreparedModels models = prepare_models(db, {}, {});
  ASSERT_EQ(models.models.size(), 1u);
  EXPECT_EQ(models.models[0].object, nullptr);  // scored by ICP's inlier fraction
  std::mt19937_64 rng(12);
  const Eigen::Isometry3d T = test::random_view(rng);
  const FrameRegistration r = register_frame(models, test::rendered_kinect(m, T, 6), test::lmo_camera());
  ASSERT_FALSE(r.found.empty());
  EXPECT_LT(evaluate::add_s_error(r.found[0].pose.T_cam_obj, T, m) / m.diameter_m, 0.1);

  // Its outline is drawn from its points.
  ColorImage image(test::lmo_camera().width, test::lmo_camera().height, 3, 0);
  draw_pose_outlines(image, test::lmo_camera(), db, r.found);
  const io::Rgb c = io::object_colour(0);
  int coloured = 0;
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u) coloured += image.at(u, v, 0) == c[0] && image.at(u, v, 1) == c[1] && image.at(u, v, 2) == c[2];
  EXPECT_GT(coloured, 100);
}

TEST(RegisterFrame, BadInputsAreClearErrors) {
  POSE6D_REQUIRE_DATA();
  test::TempDir dir;
  test::expect_contains(test::message_of<IoError>([&] { load_models_folder(dir.path().string()); }), "holds no");
  test::expect_contains(test::message_of<IoError>([&] { load_models_folder(dir.file("none")); }), "not a folder");
  const model::ModelDatabase db = one_lmo_model(8);
  test::expect_contains(test::message_of<InvalidArgument>([&] { prepare_models(db, {3}, {}); }), "3");
  const PreparedModels models = prepare_models(db, {}, {});
  test::expect_contains(test::message_of<InvalidArgument>([&] { register_frame(models, PointCloud{}); }),
                        "no valid point");
}

TEST(RegisterFrame, DefaultCacheGoesBesideTheModelsOrNowhereWhenReadOnly) {
  test::TempDir dir;
  fs::create_directories(dir.path() / "models");
  EXPECT_EQ(default_model_cache_dir(dir.path().string()), (dir.path() / "models" / "pose6d_cache").string());
  fs::create_directories(dir.path() / "ro");
  fs::permissions(dir.path() / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  // Read-only by its permissions, for root too (who could write there anyway): nothing is made.
  EXPECT_EQ(default_model_cache_dir((dir.path() / "ro").string()), "");
  EXPECT_FALSE(fs::exists(dir.path() / "ro" / "pose6d_cache"));
  fs::permissions(dir.path() / "ro", fs::perms::owner_all);
}

}  // namespace
