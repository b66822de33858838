// The BOP dataset writer: what it writes reads back with the BOP readers, agrees with itself and
// with a re-rendering from its own files, and is the same for the same seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/synth/bop_render.hpp"
#include "pose6d/synth/dataset.hpp"
#include "synth_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;
using pose6d::test::read_text;
using pose6d::test::shared_data;
using pose6d::test::TempDir;

namespace fs = std::filesystem;

namespace {

SynthParams small(SensorKind sensor, std::uint64_t seed) {
  SynthParams p;
  p.scenes = 2;
  p.images_per_scene = 2;
  p.sensor.kind = sensor;
  p.seed = seed;
  return p;
}

// Relative path -> content of every file under root.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = read_text(e.path().string());
  }
  return files;
}

int nonzero(const ColorImage& rgb_mask) {
  int n = 0;
  for (int i = 0; i < rgb_mask.width * rgb_mask.height; ++i) n += rgb_mask.data[static_cast<std::size_t>(3 * i)] != 0 ? 1 : 0;
  return n;
}

}  // namespace

TEST(Dataset, EveryFileReadsBackWithTheBopReaders) {
  TempDir dir;
  const std::string root = dir.file("ds");
  const SynthSummary summary = write_synthetic_dataset(root, test::primitive_models(1), small(SensorKind::d435, 5));
  EXPECT_EQ(summary.images, 4);
  EXPECT_EQ(summary.instances, 4 * 5);
  const io::BopDataset ds(root);

  const CameraIntrinsics camera = io::read_camera_json(ds.camera_path());
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.fx, 617.3);
  EXPECT_EQ(ds.splits(), std::vector<std::string>{"test"});
  EXPECT_EQ(ds.scene_ids("test"), (std::vector<int>{0, 1}));
  EXPECT_EQ(ds.model_ids(), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));

  const std::map<int, io::ModelInfo> models_info = io::read_models_info(ds.models_info_path());
  ASSERT_EQ(models_info.size(), 7u);
  // models_eval/ (what evaluation reads) holds the same exact models.
  EXPECT_EQ(io::read_models_info(ds.models_info_path(true)).size(), 7u);
  for (int id = 1; id <= 7; ++id)
    EXPECT_EQ(fs::file_size(ds.model_path(id, true)), fs::file_size(ds.model_path(id))) << id;
  for (const SynthObject& o : test::primitive_models(1)) {
    const model::ObjectModel& m = *o.model;
    const io::ModelInfo& info = models_info.at(m.obj_id);
    EXPECT_NEAR(info.diameter, m.diameter_m, 1e-9);
    EXPECT_EQ(info.symmetries_discrete.size(), m.symmetries.discrete.size());
    EXPECT_EQ(info.symmetries_continuous.size(), m.symmetries.continuous.size());
    // The model file is in millimetres.
    const TriangleMesh mesh = io::read_ply_mesh(ds.model_path(m.obj_id), 0.001);
    ASSERT_EQ(mesh.vertices.size(), m.mesh.vertices.size());
    EXPECT_NEAR((mesh.vertices[0] - m.mesh.vertices[0]).norm(), 0.0f, 1e-7f);
    EXPECT_TRUE(mesh.has_colors());
  }
  const nlohmann::json kinds = io::read_json_file((fs::path(ds.models_dir()) / "primitives.json").string());
  EXPECT_EQ(kinds.at("3").at("kind"), "cylinder");

  int targets_expected = 0;
  for (int scene : {0, 1}) {
    const auto cameras = io::read_scene_camera(ds.scene_camera_path("test", scene));
    const auto gt = io::read_scene_gt(ds.scene_gt_path("test", scene));
    const auto info = io::read_scene_gt_info(ds.scene_gt_info_path("test", scene));
    ASSERT_EQ(cameras.size(), 2u);
    ASSERT_EQ(gt.size(), 2u);
    std::map<int, Eigen::Isometry3d> world_pose;  // per instance: static across the scene's images
    for (int im : {0, 1}) {
      const io::SceneCamera& cam = cameras.at(im);
      ASSERT_TRUE(cam.T_cam_world.has_value());
      EXPECT_EQ(cam.camera.fx, camera.fx);
      const Eigen::Isometry3d T_world_cam = cam.T_cam_world->inverse();
      EXPECT_LT(T_world_cam.linear().col(2).z(), 0.0) << "the camera looks down at the table";
      ASSERT_EQ(gt.at(im).size(), 5u);
      ASSERT_EQ(info.at(im).size(), 5u);
      const DepthImage depth = io::read_depth(ds.image_path("test", scene, "depth", im));
      EXPECT_EQ(depth.width, 640);
      const ColorImage rgb = io::read_color(ds.image_path("test", scene, "rgb", im));
      EXPECT_EQ(rgb.height, 480);
      for (std::size_t k = 0; k < gt.at(im).size(); ++k) {
        const io::GtPose& g = gt.at(im)[k];
        const Eigen::Isometry3d T_world_obj = T_world_cam * g.T_cam_obj;
        // Resting on the table z = 0 of the world frame the camera poses are given in.
        double lowest = INFINITY;
        for (const Eigen::Vector3f& v : test::primitive_models(1)[static_cast<std::size_t>(g.obj_id - 1)].model->mesh.vertices) {
          lowest = std::min(lowest, (T_world_obj * v.cast<double>()).z());
        }
        EXPECT_NEAR(lowest, 0.0, 1e-4);
        if (im == 0) {
          world_pose[static_cast<int>(k)] = T_world_obj;
        } else {
          EXPECT_TRUE(T_world_obj.isApprox(world_pose.at(static_cast<int>(k)), 1e-6)) << "objects do not move";
        }
        // The masks: mask_visib holds px_count_visib pixels, mask the silhouette inside the image.
        const io::GtInfo& gi = info.at(im)[k];
        const int visible = nonzero(io::read_color(ds.mask_path("test", scene, im, static_cast<int>(k), true)));
        const int whole = nonzero(io::read_color(ds.mask_path("test", scene, im, static_cast<int>(k), false)));
        EXPECT_EQ(visible, gi.px_count_visib);
        EXPECT_LE(whole, gi.px_count_all);
        EXPECT_GE(whole, gi.px_count_visib);
        EXPECT_NEAR(gi.visib_fract, gi.px_count_all > 0 ? static_cast<double>(gi.px_count_visib) / gi.px_count_all : 0.0, 1e-12);
        targets_expected += gi.visib_fract >= 0.1 ? 1 : 0;
      }
    }
  }
  int targets = 0;
  for (const io::Target& t : io::read_targets(ds.targets_path())) targets += t.inst_count;
  EXPECT_EQ(targets, targets_expected);
  EXPECT_EQ(summary.targets, targets_expected);
}

TEST(Dataset, SameSeedByteIdenticalOtherSeedDifferent) {
  TempDir dir;
  write_synthetic_dataset(dir.file("a"), test::primitive_models(1), small(SensorKind::d435, 21));
  write_synthetic_dataset(dir.file("b"), test::primitive_models(1), small(SensorKind::d435, 21));
  write_synthetic_dataset(dir.file("c"), test::primitive_models(1), small(SensorKind::d435, 22));
  const auto a = snapshot(dir.file("a")), b = snapshot(dir.file("b")), c = snapshot(dir.file("c"));
  ASSERT_GT(a.size(), 40u);
  EXPECT_EQ(a, b);
  int differing = 0;
  for (const auto& [name, bytes] : a) differing += c.count(name) == 0 || c.at(name) != bytes ? 1 : 0;
  EXPECT_NE(a.at("test/000000/depth/000000.png"), c.at("test/000000/depth/000000.png"));
  EXPECT_NE(a.at("test/000000/scene_gt.json"), c.at("test/000000/scene_gt.json"));
  EXPECT_GT(differing, static_cast<int>(a.size()) / 2);
}

TEST(Dataset, ExactDepthEqualsTheGroundTruthRenderedBackFromTheFiles) {
  // Sensor none: where an object is, the stored depth is the object's, so rendering scene_gt.json
  // with the stored models (mm) and camera must give the same depth.
  TempDir dir;
  const std::string root = dir.file("ds");
  write_synthetic_dataset(root, test::primitive_models(1), small(SensorKind::none, 8));
  const io::BopDataset ds(root);
  for (int scene : {0, 1}) {
    for (int im : {0, 1}) {
      const GroundTruthRender r = render_bop_ground_truth(root, "test", scene, im);
      const DepthImage stored = io::read_depth(ds.image_path("test", scene, "depth", im));
      const DepthComparison c = compare_depth(r.depth, stored, 1.0);
      EXPECT_GT(c.pixels, 5000u);
      EXPECT_LE(c.median_abs_mm, 0.0);
      EXPECT_GT(c.within_15mm, 0.999);
    }
  }
}

TEST(Dataset, SingleLayoutShowsEachModelInTurn) {
  TempDir dir;
  SynthParams p;
  p.layout = LayoutKind::single;
  p.scenes = 1;
  p.images_per_scene = 9;
  p.seed = 3;
  p.sensor.kind = SensorKind::kinect;
  const SynthSummary s = write_synthetic_dataset(dir.file("ds"), test::primitive_models(1), p);
  EXPECT_EQ(s.instances, 9);
  const io::BopDataset ds(dir.file("ds"));
  const auto gt = io::read_scene_gt(ds.scene_gt_path("test", 0));
  const auto cameras = io::read_scene_camera(ds.scene_camera_path("test", 0));
  const auto info = io::read_scene_gt_info(ds.scene_gt_info_path("test", 0));
  for (int im = 0; im < 9; ++im) {
    ASSERT_EQ(gt.at(im).size(), 1u);
    EXPECT_EQ(gt.at(im)[0].obj_id, 1 + im % 7);
    const Eigen::Vector3d t = gt.at(im)[0].T_cam_obj.translation();
    EXPECT_TRUE(std::abs(t.x()) <= 0.5 && std::abs(t.y()) <= 0.5 && t.z() >= 0.6 && t.z() <= 1.0);
    EXPECT_TRUE(cameras.at(im).T_cam_world->isApprox(Eigen::Isometry3d::Identity()));
    EXPECT_GT(info.at(im)[0].px_count_visib, 0) << "the object is in view";
  }
}

TEST(Dataset, ModelFolderObjectsKeepTheirIdsAndSymmetries) {
  POSE6D_REQUIRE_DATA();
  const model::ModelDatabase lmo = model::load_model_directory(shared_data("lmo/models"));
  std::vector<int> ids;
  for (const model::ObjectModel& m : lmo) ids.push_back(m.obj_id);
  EXPECT_EQ(ids, (std::vector<int>{1, 5, 6, 8, 9, 10, 11, 12}));
  EXPECT_EQ(lmo.at(10).symmetries.discrete.size(), 1u);  // the eggbox
  model::ModelDatabaseParams metres;
  metres.scale = 1.0;
  const std::vector<SynthObject> ycb = make_synth_objects(model::load_model_directory(shared_data("meshes/ycb"), metres));
  ASSERT_EQ(ycb.size(), 2u);
  EXPECT_EQ(ycb[0].model->name, "004_sugar_box_textured.obj");
  EXPECT_EQ(ycb[0].obj_id(), 1);
  EXPECT_NEAR(ycb[0].model->bbox_size.z(), 0.176, 0.001);  // the sugar box is 17.6 cm tall
  // Read as millimetres the box would be 0.2 mm across: refused, with the fix in the message.
  expect_error<InvalidArgument>([] { model::load_model_directory(shared_data("meshes/ycb")); }, {"004_sugar_box", "wrong units", "scale"});
  // A tabletop dataset of real models.
  TempDir dir;
  SynthParams p;
  p.scenes = 1;
  p.images_per_scene = 1;
  p.tabletop.objects = 3;
  const SynthSummary s = write_synthetic_dataset(dir.file("ds"), ycb, p);
  EXPECT_EQ(s.instances + s.left_out, 3);
  EXPECT_TRUE(fs::is_regular_file(dir.file("ds/models/obj_000002.ply")));
  EXPECT_FALSE(fs::exists(dir.file("ds/models/primitives.json")));
}

TEST(Dataset, RefusesANonEmptyFolderAndBadParameters) {
  TempDir dir;
  pose6d::test::write_text(dir.file("keep.txt"), "user data");
  expect_error<InvalidArgument>([&] { write_synthetic_dataset(dir.path().string(), test::primitive_models(1), small(SensorKind::none, 0)); },
                                {"not empty"});
  EXPECT_TRUE(fs::is_regular_file(dir.file("keep.txt")));
  SynthParams p = small(SensorKind::none, 0);
  p.scenes = 0;
  expect_error<InvalidArgument>([&] { write_synthetic_dataset(dir.file("new"), test::primitive_models(1), p); }, {"scenes"});
  p = small(SensorKind::none, 0);
  p.split = "../x";
  expect_error<InvalidArgument>([&] { write_synthetic_dataset(dir.file("new"), test::primitive_models(1), p); }, {"split"});
  expect_error<InvalidArgument>([&] { write_synthetic_dataset(dir.file("new"), {}, small(SensorKind::none, 0)); }, {"no object models"});
  expect_error<IoError>([] { model::load_model_directory("/nonexistent/models"); }, {"/nonexistent/models"});
}
