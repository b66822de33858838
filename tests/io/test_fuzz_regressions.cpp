// Every input with which a fuzz target (tests/fuzz/) crashed or made a sanitizer report,
// as it was found, with the error it must get now. Each test names the target that found it, or
// says that the bug was found by reading the parser and then reproduced through the fuzz target.
#include <gtest/gtest.h>

#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/io/pose_json.hpp"
#include "test_support.hpp"

namespace pose6d::io {
namespace {

using test::expect_error;
using test::TempDir;
using test::write_text;

// fuzz_camera_json, fuzz_pose_json and every BOP JSON target, within seconds: a number literal
// beyond the double range made nlohmann::json throw its out_of_range (error 406), which no reader
// caught, so the CLI reported an internal error and a library caller got a non-pose6d exception.
TEST(FuzzRegressions, JsonNumberBeyondTheDoubleRange) {
  // fuzz_camera_json's input: a scene_camera entry with "573.571e99942" in cam_K.
  const std::string camera =
      R"({"cam_K":[572.4114,0.0,325.2611,0.0,573.571e99942.04899,0.0,0.0,1.0],"cam_R_w2c":[0.9585267399023484,)"
      R"(-0.23056279077409292,0.16753294721527912,0.24332379388106262,0.9680974922325757,-0.059839592782071335,)"
      R"(-0.14839144255482456,0.0981226021029805,0.9840487461162879],+cam_t_w2c":[100.0,-200.0,900.0"axis"th_scale":)"
      R"(1.0,"view_leve05,0})"
      "\n";
  expect_error<FormatError>([&] { read_camera_json_from_memory(camera, "camera.json"); },
                            {"camera.json: JSON number beyond the double range",
                             "number overflow parsing '573.571e99942'"});
  // fuzz_pose_json's input.
  const std::string pose = "{\"matrix\": [[0, -1, 0, 0.1],1e9990,(0, 0.2], [0, 0, 5, 0.3], [0, 0, 0, 1]]}\n";
  expect_error<FormatError>([&] { read_pose_json_from_memory(pose, "pose.json"); },
                            {"pose.json: JSON number beyond the double range", "'1e9990'"});
  // fuzz_targets' input, through the file reader and each BOP reader.
  TempDir dir;
  const std::string path = dir.file("test_targets_bop19.json");
  write_text(path, "1e999\"im_id\":3,\"");
  expect_error<FormatError>([&] { read_targets(path); }, {path, "JSON number beyond the double range", "'1e999'"});
  const std::string gt = R"({"3": [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, -1e400], "obj_id": 1}]})";
  expect_error<FormatError>([&] { read_scene_gt_from_memory(gt, "scene_gt.json"); },
                            {"scene_gt.json: JSON number beyond the double range", "'-1e400'"});
  expect_error<FormatError>([&] { read_models_info_from_memory(R"({"1": {"diameter": 1e999}})", "models_info.json"); },
                            {"models_info.json: JSON number beyond the double range"});
}

// Found by review, reproduced with fuzz_pcd (AddressSanitizer: allocator is out of memory trying to
// allocate 0xee6b28030 bytes, in read_ascii_body): with POINTS 0 the ascii size check passes for any
// COUNT, and the token buffer was reserved for COUNT values (4 * 10^9 string_views, 64 GB).
TEST(FuzzRegressions, PcdAsciiCountOfFourBillionWithNoPoints) {
  const std::string pcd =
      "FIELDS x y z a\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 4000000000\nWIDTH 0\nPOINTS 0\nDATA ascii\n";
  const PointCloud cloud = read_pcd_from_memory(pcd, "count.pcd");
  EXPECT_EQ(cloud.size(), 0u);
  // With a point line the value count is checked as before.
  expect_error<FormatError>([&] { read_pcd_from_memory(pcd + "1 2 3 4\n", "count.pcd"); },
                            {"count.pcd: line 8: more points in the ascii body than POINTS = 0"});
}

// Found by review, reproduced with fuzz_ply (UndefinedBehaviorSanitizer: 5e+09 is outside the range
// of representable values of type 'unsigned int', in read_faces): a face element before the vertex
// element, whose claimed 10^10 vertices had not been checked against the file yet, let a double
// index of 5 * 10^9 through to its conversion to 32 bits.
TEST(FuzzRegressions, PlyFaceIndexBeyondThirtyTwoBitsBeforeTheVertices) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uchar double vertex_indices\n"
      "element vertex 10000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  ply += '\x03';
  for (const double index : {5e9, 1.0, 2.0}) ply.append(reinterpret_cast<const char*>(&index), sizeof index);
  expect_error<FormatError>([&] { read_ply_mesh_from_memory(ply, "faces.ply"); },
                            {"faces.ply: face 0: vertex index 5000000000 out of range"});
}

// fuzz_ply, after 450,000 executions: a header whose end_header line is the last of the file, with
// no line end, put the body one byte past the end and substr threw std::out_of_range.
TEST(FuzzRegressions, PlyEndHeaderWithoutALineEndAtTheEndOfTheFile) {
  const std::string found(
      "ply\nformat binary_little_endian 1.0\ncomment written by pose5d\nelement vertex 00\nproperty float x\n"
      "property float y\nproperty float z\nelement fac\\ 31\nproperty list uchar int veptex_iintndices\n"
      "end_header\r\xedplyfo2 0.9985\x00\x00",
      216);
  expect_error<FormatError>([&] { read_ply_mesh_from_memory(found, "found.ply"); },
                            {"found.ply: element fac\\ claims 31 records of at least 1 bytes, but only 0 bytes of data remain"});
  // The smallest such file: no vertices, and nothing after end_header.
  const std::string empty = "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                            "property float z\nend_header";
  EXPECT_TRUE(read_ply_mesh_from_memory(empty, "empty.ply").vertices.empty());
  EXPECT_EQ(read_ply_cloud_from_memory(empty, "empty.ply").size(), 0u);
}

}  // namespace
}  // namespace pose6d::io
