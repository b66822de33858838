#include "pose6d/io/pose_json.hpp"

#include <gtest/gtest.h>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::TempDir;
using pose6d::test::write_text;

TEST(PoseJson, RoundTripAndMatrixForm) {
  TempDir dir;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_euler_xyz({0.3, -0.2, 1.1});
  T.translation() = Eigen::Vector3d(0.1, -0.25, 1.5);
  io::write_pose_json(dir.file("T.json"), T);
  EXPECT_LT((io::read_pose_json(dir.file("T.json")).matrix() - T.matrix()).norm(), 1e-15);
  write_text(dir.file("M.json"), R"({"matrix": [[0,-1,0,0.5],[1,0,0,0],[0,0,1,2],[0,0,0,1]]})");
  const Eigen::Isometry3d M = io::read_pose_json(dir.file("M.json"));
  EXPECT_LT((M * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0.5, 1, 2)).norm(), 1e-15);
}

// A BOP scene_gt.json entry (LM-O scene 2 image 3's ape, as stored): millimetres to metres, R made
// exactly orthonormal, within 2e-4 of the file's (whose R^T R is the identity to 3e-4 only).
TEST(PoseJson, BopGroundTruthEntry) {
  TempDir dir;
  write_text(dir.file("gt.json"),
             R"({"cam_R_m2c": [0.87547542, 0.47867615, -0.06858282, 0.3746311, -0.76110463, -0.52974822, -0.30574968, )"
             R"(0.43803819, -0.84552592], "cam_t_m2c": [161.68945982, -113.74032768, 1112.83112737], "obj_id": 1})");
  const Eigen::Isometry3d T = io::read_pose_json(dir.file("gt.json"));
  EXPECT_TRUE(is_rotation(T.linear(), 1e-12));
  EXPECT_NEAR(T.linear()(0, 1), 0.47867615, 2e-4);
  EXPECT_NEAR(T.linear()(2, 2), -0.84552592, 2e-4);
  EXPECT_NEAR(T.translation().x(), 0.16168945982, 1e-12);
  EXPECT_NEAR(T.translation().z(), 1.11283112737, 1e-12);
  write_text(dir.file("bad_gt.json"), R"({"cam_R_m2c": [1,0,0,0,1,0,0,0,0.5], "cam_t_m2c": [0,0,1000]})");
  test::expect_error<FormatError>([&] { io::read_pose_json(dir.file("bad_gt.json")); }, {"bad_gt.json", "cam_R_m2c"});
  write_text(dir.file("no_t.json"), R"({"cam_R_m2c": [1,0,0,0,1,0,0,0,1]})");
  test::expect_error<FormatError>([&] { io::read_pose_json(dir.file("no_t.json")); }, {"no_t.json", "cam_t_m2c"});
}

TEST(PoseJson, NonRotationAndBadShapesAreRejected) {
  TempDir dir;
  write_text(dir.file("scaled.json"), R"({"R":[2,0,0,0,1,0,0,0,1],"t":[0,0,0]})");
  EXPECT_THROW(io::read_pose_json(dir.file("scaled.json")), FormatError);
  write_text(dir.file("short.json"), R"({"R":[1,0,0,0,1,0,0,0],"t":[0,0,0]})");
  EXPECT_THROW(io::read_pose_json(dir.file("short.json")), FormatError);
  write_text(dir.file("row.json"), R"({"matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]})");
  EXPECT_THROW(io::read_pose_json(dir.file("row.json")), FormatError);
  EXPECT_THROW(io::read_pose_json(dir.file("absent.json")), IoError);
}
