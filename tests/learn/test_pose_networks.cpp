// The pose networks of [PointNetGrasp] section 3.5: their targets and errors, the top view of the
// data, a tiny training run of each, model folders, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/learn/pose_regressor.hpp"
#include "pose6d/learn/primitive_samples.hpp"
#include "pose6d/learn/training.hpp"
#include "learn_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::learn;
using pose6d::learn::test::small;
using pose6d::learn::test::tiny;
using pose6d::test::expect_contains;
using pose6d::test::expect_error;
using pose6d::test::read_text;
using pose6d::test::run_cli;
using pose6d::test::TempDir;
namespace fs = std::filesystem;

namespace {

// The first sample of each class from 14 frames.
std::vector<PrimitiveSample> one_per_class(const SampleSet& set) {
  std::vector<PrimitiveSample> out;
  for (int c = 0; c < 7; ++c) {
    for (const PrimitiveSample& s : set.samples) {
      if (s.label == c) {
        out.push_back(s);
        break;
      }
    }
  }
  return out;
}

double degrees(double rad) { return rad * 180.0 / M_PI; }

// The objects and true classes of the test split's first 7 frames, at `points` points.
struct ProbeObjects {
  std::vector<ObjectPoints> in;
  std::vector<int> labels;
};
ProbeObjects probe_objects(int points) {
  ProbeObjects p;
  for (const PrimitiveSample& s : make_primitive_samples(small(points), Split::test, 7).samples) {
    p.in.push_back(s.points);
    p.labels.push_back(s.label);
  }
  return p;
}

}  // namespace

TEST(PoseData, TheTopViewSeesEachPartsTopAndTheAnglesAreTableC2s) {
  const SampleSet set = make_primitive_samples(small(), Split::train, 14);
  const std::vector<PrimitiveSample> samples = one_per_class(set);
  ASSERT_EQ(samples.size(), 7u);
  for (const PrimitiveSample& s : samples) {
    ASSERT_TRUE(s.model);
    // T_world_cam is Rx(pi): the camera looks down the world's -z.
    EXPECT_TRUE(s.T_world_cam.linear().isApprox(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), 1e-12));
    // The highest observed point, in the model frame, is within 5 mm of the model's top: the camera
    // above sees the top of the upper part (from below it saw the lower part's underside).
    double top = -1e9;
    for (std::size_t i = 0; i < s.points.count(); ++i) {
      const Eigen::Vector3d p = s.points.centroid.cast<double>() +
                                s.points.radius_m * Eigen::Vector3d(s.points.xyz[3 * i], s.points.xyz[3 * i + 1],
                                                                    s.points.xyz[3 * i + 2]);
      top = std::max(top, (s.T_cam_obj.inverse() * p).z());
    }
    const double model_top = s.model->bbox_min.z() + s.model->bbox_size.z();
    EXPECT_GT(top, model_top - 0.005) << s.model->name;
    // The targets are the Euler angles of T_world_obj, inside Table C.2's +-90 / +-45 degrees.
    const Eigen::Vector3d e = euler_target(s.T_world_obj());
    EXPECT_LE(std::abs(degrees(e.x())), 90.0 + 1e-9);
    EXPECT_LE(std::abs(degrees(e.y())), 45.0 + 1e-9);
    EXPECT_LE(std::abs(degrees(e.z())), 45.0 + 1e-9);
  }
}

TEST(PoseMetrics, RotationErrorIsModuloTheSymmetriesAndTheTargetsInvertExactly) {
  const SampleSet set = make_primitive_samples(small(), Split::train, 14);
  const std::vector<PrimitiveSample> samples = one_per_class(set);
  ASSERT_EQ(samples.size(), 7u);
  const model::ObjectModel& cuboid = *samples[1].model;
  const model::ObjectModel& cylinder = *samples[2].model;
  const Eigen::Matrix3d R = rotation_from_euler_xyz({0.2, -0.3, 0.4});
  const auto about_z = [](double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); };
  // A cylinder turned about its axis is the same cylinder; a cuboid turned by 90 degrees is not
  // (error 90 degrees), by 180 degrees it is (its three half turns).
  EXPECT_NEAR(rotation_error_rad(R * about_z(1.0), R, cylinder), 0.0, 0.011);  // 315 steps of 1.14 degrees
  EXPECT_NEAR(rotation_error_rad(R * about_z(M_PI / 2), R, cuboid), M_PI / 2, 1e-9);
  EXPECT_NEAR(rotation_error_rad(R * about_z(M_PI), R, cuboid), 0.0, 1e-6);
  EXPECT_NEAR(rotation_error_rad(R * about_z(0.1), R, cuboid), 0.1, 1e-9);
  EXPECT_TRUE(psi_sign_defined(cuboid));
  EXPECT_FALSE(psi_sign_defined(cylinder));
  // (phi, theta, |psi|) and the sign give the rotation back.
  const Eigen::Matrix3d back = rotation_from_outputs({0.2, -0.3, 0.4}, true);
  EXPECT_TRUE(back.isApprox(R, 1e-12));
  EXPECT_FALSE(rotation_from_outputs({0.2, -0.3, 0.4}, false).isApprox(R, 1e-3));
  // The translation target: t = centroid + r * target.
  const PrimitiveSample& s = samples[0];
  const Eigen::Vector3d t = translation_target(s.T_cam_obj, s.points);
  EXPECT_TRUE((s.points.centroid.cast<double>() + s.points.radius_m * t).isApprox(s.T_cam_obj.translation(), 1e-6));
  ObjectPoints flat = s.points;
  flat.radius_m = 0;
  expect_error<InvalidArgument>([&] { translation_target(s.T_cam_obj, flat); }, {"radius", "> 0"});
}

TEST(PoseNetworks, ATinyRunLowersEachLossAndTheFolderLoadsBack) {
  TempDir dir;
  // The rotation network with each head: euler (the default) into rotation_euler/, 6D into rotation/.
  const TrainSummary e = train_pose_network(PoseTask::rotation, tiny(dir.file("rotation_euler"), 5));
  EXPECT_LT(e.epochs.back().train_loss, 0.9 * e.epochs.front().train_loss);
  EXPECT_EQ(read_model_info(dir.file("rotation_euler")).regressor.rotation_head, RotationHead::euler);
  for (PoseTask task : {PoseTask::translation, PoseTask::rotation, PoseTask::sign}) {
    const std::string name = pose_task_name(task);
    TrainParams p = tiny(dir.file(name), 5);
    p.rotation_head = RotationHead::six_d;  // the translation and sign networks ignore it
    const TrainSummary s = train_pose_network(task, p);
    ASSERT_EQ(s.epochs.size(), 5u) << name;
    // The mean training loss of the last epoch at least 10 % under the first's.
    EXPECT_LT(s.epochs.back().train_loss, 0.9 * s.epochs.front().train_loss) << name;
    if (task == PoseTask::sign) {
      EXPECT_TRUE(std::isnan(s.epochs.back().validation_error));
      EXPECT_GE(s.epochs.back().validation_accuracy, 0.0);
    } else {
      EXPECT_GT(s.epochs.back().validation_error, 0.0) << name;
    }
    const ModelInfo info = read_model_info(dir.file(name));
    EXPECT_EQ(info.task, name);
    if (task == PoseTask::rotation) {
      EXPECT_EQ(info.regressor.rotation_head, RotationHead::six_d);
      expect_contains(read_text(dir.file("rotation/model.json")), "\"rotation_head\": \"6d\"");
      expect_contains(read_text(dir.file("rotation/training.json")), "\"rotation_head\": \"6d\"");
    }
    EXPECT_TRUE(fs::is_regular_file(dir.file(name + "/" + name + ".pt")));
  }
  // Save / load: the loaded network predicts what the trained one wrote, bit for bit, and the
  // translation comes back in metres near the truth's scale (the object's centroid + r * output).
  const auto [in, labels] = probe_objects(64);
  ASSERT_FALSE(in.empty());
  const PointNetRegressor a = PointNetRegressor::load(dir.file("translation"));
  const PointNetRegressor b = PointNetRegressor::load(dir.file("translation"));
  const auto pa = a.predict(in, labels), pb = b.predict(in, labels);
  ASSERT_EQ(pa.size(), in.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].translation_m, pb[i].translation_m);
    EXPECT_GT(pa[i].translation_m.z(), 0.3);
  }
  const PointNetRegressor tmp(a.config(), 7);
  tmp.save(dir.file("copy"));
  const auto pc = PointNetRegressor::load(dir.file("copy")).predict(in, labels), pt = tmp.predict(in, labels);
  for (std::size_t i = 0; i < pc.size(); ++i) EXPECT_EQ(pc[i].translation_m, pt[i].translation_m);
  const auto rot = PointNetRegressor::load(dir.file("rotation_euler")).predict(in, labels);
  for (const PoseOutput& o : rot) {
    EXPECT_GE(o.euler_rad.z(), 0.0);  // |psi|
    EXPECT_EQ(o.rotation, Eigen::Matrix3d::Identity());
  }
  // The 6D head: a rotation (orthonormal, det +1) per object, bit for bit the same after loading.
  const PointNetRegressor six = PointNetRegressor::load(dir.file("rotation"));
  EXPECT_EQ(six.config().rotation_head, RotationHead::six_d);
  six.save(dir.file("rotation_copy"));
  const auto r6 = six.predict(in, labels), r6_copy = PointNetRegressor::load(dir.file("rotation_copy")).predict(in, labels);
  ASSERT_EQ(r6.size(), in.size());
  for (std::size_t i = 0; i < r6.size(); ++i) {
    EXPECT_LT((r6[i].rotation.transpose() * r6[i].rotation - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    EXPECT_NEAR(r6[i].rotation.determinant(), 1.0, 1e-9);
    EXPECT_EQ(r6[i].rotation, r6_copy[i].rotation);
    EXPECT_EQ(r6[i].euler_rad, Eigen::Vector3d::Zero());
  }
  const auto sign = PointNetRegressor::load(dir.file("sign")).predict(in, labels);
  for (const PoseOutput& o : sign) EXPECT_TRUE(o.psi_positive > 0.0 && o.psi_positive < 1.0);
}

TEST(PoseNetworks, ThePerPointWidthIsRecordedAndOlderFoldersHaveGOver16) {
  TempDir dir;
  const auto [in, labels] = probe_objects(32);
  ASSERT_FALSE(in.empty());
  for (const PoseTask task : {PoseTask::translation, PoseTask::rotation, PoseTask::sign}) {
    const std::string name = pose_task_name(task);
    RegressorConfig c;
    c.task = task;
    c.points = 32;
    c.global_features = 64;
    c.point_features = 24;
    const PointNetRegressor wide(c, 3);
    wide.save(dir.file(name));
    nlohmann::json info = io::read_json_file(dir.file(name + "/model.json"));
    EXPECT_EQ(info["regressor"]["point_features"], 24) << name;
    const PointNetRegressor back = PointNetRegressor::load(dir.file(name));
    EXPECT_EQ(back.config().point_width(), 24) << name;
    const auto a = wide.predict(in, labels), b = back.predict(in, labels);
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].translation_m, b[i].translation_m) << name;
      EXPECT_EQ(a[i].euler_rad, b[i].euler_rad) << name;
      EXPECT_EQ(a[i].psi_positive, b[i].psi_positive) << name;
    }
    // The same weights under a model.json of version 3 (no point_features: g / 16 = 4) do not fit.
    info["version"] = 3;
    info["regressor"].erase("point_features");
    io::write_json_file(dir.file(name + "/model.json"), info);
    expect_error<FormatError>([&] { PointNetRegressor::load(dir.file(name)); }, {name + ".pt"});
    // A folder of version 3 with the default width loads as g / 16.
    c.point_features = 0;
    PointNetRegressor(c, 4).save(dir.file(name + "_v3"));
    nlohmann::json v3 = io::read_json_file(dir.file(name + "_v3/model.json"));
    v3["version"] = 3;
    v3["regressor"].erase("point_features");
    io::write_json_file(dir.file(name + "_v3/model.json"), v3);
    EXPECT_EQ(PointNetRegressor::load(dir.file(name + "_v3")).config().point_width(), 4) << name;
  }
  RegressorConfig bad;
  bad.point_features = 512;  // wider than g = 256
  expect_error<InvalidArgument>([&] { PointNetRegressor{bad}; }, {"RegressorConfig.point_features", "512"});
}

TEST(PoseNetworks, FoldersWrittenBeforeTheHeadWasRecordedLoadAsEuler) {
  TempDir dir;
  RegressorConfig c;
  c.task = PoseTask::rotation;
  c.rotation_head = RotationHead::euler;
  c.points = 32;
  c.global_features = 64;
  const PointNetRegressor net(c, 3);
  net.save(dir.file("old"));
  // What format version 2 wrote: no rotation_head.
  nlohmann::json info = io::read_json_file(dir.file("old/model.json"));
  EXPECT_EQ(info["version"], 4);
  EXPECT_EQ(info["regressor"]["rotation_head"], "euler");
  info["version"] = 2;
  info["regressor"].erase("rotation_head");
  io::write_json_file(dir.file("old/model.json"), info);
  const PointNetRegressor old = PointNetRegressor::load(dir.file("old"));
  EXPECT_EQ(old.config().rotation_head, RotationHead::euler);
  const auto [in, labels] = probe_objects(32);
  ASSERT_FALSE(in.empty());
  const auto a = net.predict(in, labels), b = old.predict(in, labels);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].euler_rad, b[i].euler_rad);
  // Version 3 must say which head; an unknown one is named.
  info["version"] = 3;
  io::write_json_file(dir.file("old/model.json"), info);
  expect_error<FormatError>([&] { PointNetRegressor::load(dir.file("old")); },
                            {"model.json", "regressor.rotation_head", "euler", "6d"});
  info["regressor"]["rotation_head"] = "quaternion";
  io::write_json_file(dir.file("old/model.json"), info);
  expect_error<FormatError>([&] { PointNetRegressor::load(dir.file("old")); },
                            {"model.json", "'quaternion'", "euler or 6d"});
  // A 6D folder's weights do not load under an euler model.json (the last layer's width differs).
  c.rotation_head = RotationHead::six_d;
  PointNetRegressor(c).save(dir.file("six"));
  info["regressor"]["rotation_head"] = "euler";
  io::write_json_file(dir.file("six/model.json"), info);
  expect_error<FormatError>([&] { PointNetRegressor::load(dir.file("six")); }, {"rotation.pt", "do not fit", "head euler"});
  expect_error<InvalidArgument>([&] { rotation_head_from_name("quat"); }, {"'quat'", "euler or 6d"});
}

TEST(PoseNetworks, AResumedRunBeforeTheHeadWasRecordedGoesOnAsEuler) {
  TempDir dir;
  TrainParams p = tiny(dir.file("r"), 1);
  p.rotation_head = RotationHead::euler;
  train_pose_network(PoseTask::rotation, p);
  // training.json as a run before the choice wrote it.
  nlohmann::json state = io::read_json_file(dir.file("r/training.json"));
  ASSERT_EQ(state["params"]["rotation_head"], "euler");
  state["params"].erase("rotation_head");
  io::write_json_file(dir.file("r/training.json"), state);
  p.epochs = 2;
  p.resume = true;
  p.rotation_head = RotationHead::six_d;
  expect_error<InvalidArgument>([&] { train_pose_network(PoseTask::rotation, p); },
                                {"--resume", "rotation_head", "\"6d\"", "\"euler\""});
  p.rotation_head = RotationHead::euler;
  const TrainSummary s = train_pose_network(PoseTask::rotation, p);
  ASSERT_EQ(s.epochs.size(), 1u);
  EXPECT_EQ(s.epochs.front().epoch, 2);
}

TEST(PoseNetworks, BadFoldersAndInputsAreRefusedNamingThem) {
  TempDir dir;
  RegressorConfig c;
  c.points = 32;
  c.global_features = 64;
  c.task = PoseTask::rotation;
  PointNetRegressor(c).save(dir.file("r"));
  fs::remove(dir.file("r/rotation.pt"));
  expect_error<IoError>([&] { PointNetRegressor::load(dir.file("r")); }, {"without rotation.pt"});
  expect_error<IoError>([&] { PointNetRegressor::load(dir.file("none")); }, {"none", "not a folder"});
  ClassifierConfig cc;
  cc.points = 32;
  cc.global_features = 64;
  PointNetClassifier(cc).save(dir.file("c"));
  expect_error<FormatError>([&] { PointNetRegressor::load(dir.file("c")); }, {"model.json", "not a pose network"});
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("r")); }, {"model.json", "not a classifier"});
  // Weights of another width under the same model.json are refused naming the weights.
  c.global_features = 128;
  PointNetRegressor(c).save(dir.file("w"));
  c.global_features = 64;
  PointNetRegressor(c).save(dir.file("r"));
  fs::copy_file(dir.file("w/rotation.pt"), dir.file("r/rotation.pt"), fs::copy_options::overwrite_existing);
  expect_error<FormatError>([&] { PointNetRegressor::load(dir.file("r")); }, {"rotation.pt", "do not fit", "global_features 64"});

  const PointNetRegressor net(c);
  std::vector<ObjectPoints> in(2);
  for (ObjectPoints& o : in) {
    o.xyz.assign(3 * 32, 0.1f);
    o.radius_m = 0.05f;
  }
  expect_error<InvalidArgument>([&] { net.predict(in, {0, 9}); }, {"object 1", "class 9", "0 to 6"});
  expect_error<InvalidArgument>([&] { net.predict(in, {0}); }, {"1 class labels for 2 objects"});
  in[1].xyz.resize(3 * 20);
  expect_error<InvalidArgument>([&] { net.predict(in, {0, 1}); }, {"object 1", "20 points"});
  c.classes = 0;
  expect_error<InvalidArgument>([&] { PointNetRegressor{c}; }, {"RegressorConfig.classes", ">= 1"});
  expect_error<InvalidArgument>([&] { pose_task_from_name("yaw"); }, {"'yaw'", "translation, rotation or sign"});
}

TEST(TrainCli, TrainsAllFourNetworks) {
  TempDir dir;
  const std::string args = " --points 32 --width 64 --train-frames 28 --val-frames 14 --test-frames 14 --variants 1 "
                           "--epochs 1 --batch 8 --seed 2 --threads 1 --quiet";
  // All four networks, the rotation and translation networks with the L2 loss, the rotation network
  // with the 6D head, fresh data each epoch.
  const auto all = run_cli("train --task all --loss l2 --rotation-head 6d --fresh-data --out " + dir.file("all") + args);
  ASSERT_EQ(all.exit_code, 0) << all.output;
  for (const char* t : {"classify", "translation", "rotation", "sign"}) {
    EXPECT_TRUE(fs::is_regular_file(dir.file(std::string("all/") + t + "/model.json"))) << t;
    expect_contains(all.output, std::string("task ") + t);
  }
  expect_contains(all.output, "confusion");
  expect_contains(all.output, "mean translation error");
  expect_contains(all.output, "mean rotation error");
  expect_contains(all.output, "fresh data every epoch");
  expect_contains(read_text(dir.file("all/rotation/training.json")), "\"loss\": \"l2\"");
  expect_contains(read_text(dir.file("all/rotation/model.json")), "\"rotation_head\": \"6d\"");
  const auto bad = run_cli("train --task rotation --loss l3 --out " + dir.file("x"));
  EXPECT_NE(bad.exit_code, 0);
  expect_contains(bad.output, "--loss");
  expect_contains(all.output, "task rotation (6d head)");
  const auto head = run_cli("train --task rotation --rotation-head quaternion --out " + dir.file("y"));
  EXPECT_NE(head.exit_code, 0);
  expect_contains(head.output, "--rotation-head");
  expect_contains(head.output, "quaternion");
  EXPECT_FALSE(fs::exists(dir.file("y")));
}
