// The learned method "pointnet" (learn/pointnet_method.hpp): registered with the estimate stage's
// registry, it runs the plane locator's objects through the four networks; what it reports is what
// the networks give on the same points, and bad model folders and too-small objects are named.
// The networks here are fresh (untrained): these tests check the plumbing, the shipped model's own
// test (test_shipped_model.cpp) its accuracy.
#include <gtest/gtest.h>

#include <filesystem>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "pose6d/learn/object_points.hpp"
#include "pose6d/learn/pointnet_method.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/scene_layout.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::learn;
using pose6d::test::expect_error;
using pose6d::test::TempDir;
namespace fs = std::filesystem;

namespace {

// The four networks, fresh, as `pose6d train --task all` lays them out.
void write_fresh_model(const std::string& dir, int points, int sign_points = 0,
                       RotationHead head = RotationHead::six_d) {
  ClassifierConfig c;
  c.points = points;
  c.global_features = 64;
  PointNetClassifier(c, 1).save(dir + "/classify");
  for (PoseTask task : {PoseTask::translation, PoseTask::rotation, PoseTask::sign}) {
    RegressorConfig r;
    r.task = task;
    r.points = task == PoseTask::sign && sign_points > 0 ? sign_points : points;
    r.global_features = 64;
    r.rotation_head = head;
    PointNetRegressor(r, 2).save(dir + "/" + pose_task_name(task));
  }
}

estimate::Frame box_frame(double scale = 1.0) {
  synth::BoxSceneParams p;
  p.length_m *= scale;
  p.width_m *= scale;
  p.height_m *= scale;
  const synth::BoxScene scene = synth::make_box_scene(p);
  estimate::Frame f;
  f.name = "box.png";
  f.depth = scene.depth;
  f.camera = p.camera;
  f.T_world_cam = scene.T_world_cam;
  return f;
}

}  // namespace

TEST(PointNetMethod, RegisteredItReportsTheNetworksClassAndPoseOnTheLocatedObject) {
  for (RotationHead head : {RotationHead::euler, RotationHead::six_d}) {
    SCOPED_TRACE(rotation_head_name(head));
    TempDir dir;
    write_fresh_model(dir.file("m"), 128, 0, head);
    register_pointnet_method();
    register_pointnet_method();  // a second call does nothing
    const estimate::Frame f = box_frame();
    // icp off: the networks' pose itself (the refinement is refine_pose's, tests/learn/test_refine_pose.cpp).
    const std::unique_ptr<estimate::Estimator> e = estimate::make_estimator("pointnet", {{"model", dir.file("m")}, {"icp", "off"}});
    EXPECT_EQ(e->name(), "pointnet");
    const estimate::EstimateResult r = e->estimate(f);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.detections.size(), 1u);
    const estimate::Detection& d = r.detections[0];
    EXPECT_GT(r.timings.stage_ms("pointnet"), 0.0);

    // The same object through the networks directly: the located pixels, deprojected, FPS, unit sphere.
    const PointNetModel model = PointNetModel::load(dir.file("m"));
    const PointCloud cloud = geometry::depth_to_cloud(f.depth, f.camera, estimate::LocateParams{}.depth);
    const ObjectPointsResult points = object_points(cloud, d.pixels, 128, 0);
    ASSERT_TRUE(points.ok()) << points.message;
    const ClassPrediction c = model.classifier.classify({points.points}).front();
    EXPECT_EQ(d.class_name, primitive_class_names()[static_cast<std::size_t>(c.label)]);
    EXPECT_FLOAT_EQ(static_cast<float>(d.class_probability), c.probability);
    EXPECT_TRUE(d.class_note.empty());
    const PoseOutput t = model.translation.predict({points.points}, {c.label}).front();
    const PoseOutput rot = model.rotation.predict({points.points}, {c.label}).front();
    const PoseOutput s = model.sign.predict({points.points}, {c.label}).front();
    EXPECT_LT((d.T_cam_obj.translation() - t.translation_m).norm(), 1e-9);
    // Rotation: Table C.2's angles were learnt from a camera looking straight down (Rx(pi)). The 6D
    // head's rotation is used as it is (the sign network's output plays no part); the euler head's
    // takes psi's sign from the sign network.
    const Eigen::Matrix3d R_world_obj = head == RotationHead::six_d
                                            ? rot.rotation
                                            : rotation_from_outputs(rot.euler_rad, s.psi_positive >= 0.5);
    const Eigen::Matrix3d R_cam_world = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix().transpose();
    const Eigen::Matrix3d R = R_cam_world * R_world_obj;
    EXPECT_LT((d.T_cam_obj.linear() - R).norm(), 1e-9);
    if (head == RotationHead::six_d) {
      EXPECT_LT((rot.rotation.transpose() * rot.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    }
    ASSERT_TRUE(d.T_world_obj.has_value());
    EXPECT_LT(((*f.T_world_cam * d.T_cam_obj).matrix() - d.T_world_obj->matrix()).norm(), 1e-9);
    EXPECT_EQ(r.timings.stage_ms("pointnet_icp"), 0.0);  // no such stage

    // icp on (the default): the same class, the pose refined in a stage of its own, T_world_obj
    // following the refined pose.
    const estimate::EstimateResult on = estimate::make_estimator("pointnet", {{"model", dir.file("m")}})->estimate(f);
    ASSERT_TRUE(on.ok()) << on.message;
    ASSERT_EQ(on.detections.size(), 1u);
    const estimate::Detection& refined = on.detections[0];
    EXPECT_EQ(refined.class_name, d.class_name);
    EXPECT_GT(on.timings.stage_ms("pointnet_icp"), 0.0);
    EXPECT_GT((refined.T_cam_obj.matrix() - d.T_cam_obj.matrix()).norm(), 1e-6);
    ASSERT_TRUE(refined.T_world_obj.has_value());
    EXPECT_LT(((*f.T_world_cam * refined.T_cam_obj).matrix() - refined.T_world_obj->matrix()).norm(), 1e-9);
  }
}

TEST(PointNetMethod, AnObjectWithTooFewPointsKeepsTheLocatorsPoseAndSaysWhy) {
  TempDir dir;
  write_fresh_model(dir.file("m"), 8192);  // more points than the box a third the size shows
  const estimate::Frame f = box_frame(1.0 / 3.0);
  estimate::EstimateResult located = estimate::LocateEstimator().estimate(f);
  ASSERT_EQ(located.detections.size(), 1u);
  ASSERT_LT(located.detections[0].pixels.size(), 8192u);
  const Eigen::Isometry3d locator_pose = located.detections[0].T_cam_obj;
  classify_detections(PointNetModel::load(dir.file("m")), f, estimate::LocateParams{}.depth, true, 0, located);
  const estimate::Detection& d = located.detections[0];
  EXPECT_TRUE(d.class_name.empty());
  EXPECT_NE(d.class_note.find("object 1 not classified"), std::string::npos) << d.class_note;
  EXPECT_NE(d.class_note.find("the network takes 8192"), std::string::npos) << d.class_note;
  EXPECT_TRUE(d.T_cam_obj.isApprox(locator_pose));
}

TEST(PointNetMethod, BadModelFoldersAreRefusedNamingTheFileOrFolder) {
  TempDir dir;
  expect_error<IoError>([&] { PointNetModel::load(dir.file("none")); }, {"none", "not a model folder"});
  write_fresh_model(dir.file("m"), 64);
  fs::remove_all(dir.file("m/sign"));
  expect_error<IoError>([&] { PointNetModel::load(dir.file("m")); }, {"missing sign/"});
  write_fresh_model(dir.file("mixed"), 64, 128);  // a sign network of another point count
  expect_error<FormatError>([&] { PointNetModel::load(dir.file("mixed")); }, {"sign/model.json", "128 points"});
  write_fresh_model(dir.file("old"), 64);
  nlohmann::json info = io::read_json_file(dir.file("old/classify/model.json"));
  info["version"] = 1;
  io::write_json_file(dir.file("old/classify/model.json"), info);
  expect_error<FormatError>([&] { PointNetModel::load(dir.file("old")); }, {"model.json", "version"});
  expect_error<IoError>([&] { estimate::make_estimator("pointnet", {{"model", dir.file("none")}}); }, {"none"});
}
