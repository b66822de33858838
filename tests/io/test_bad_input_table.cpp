// docs/reliability.md, "Bad inputs tried and what each gets": every row of that table reproduced,
// in the table's order, asserting the exception's type and the message's content (the input's name
// and the problem). Rows whose inputs are large to build (the JSON caps, the image headers over the
// pixel cap) and the fuzz regressions keep their tests in test_bounds.cpp and
// test_fuzz_regressions.cpp; the table's last column names the test of each row.
//
// Files cut from the real ones in ../shared/data are cut here, into a temporary folder, by the test
// itself: nothing of the data is copied into the repository.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/obj.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/io/pose_json.hpp"
#include "test_support.hpp"

namespace pose6d::io {
namespace {

using test::expect_error;
using test::shared_data;
using test::TempDir;
using test::write_text;

// The first `bytes` bytes of a file under ../shared/data, written to dir/name; returns its path.
std::string cut_copy(const TempDir& dir, const std::string& relative, std::size_t bytes, const std::string& name) {
  std::ifstream in(shared_data(relative), std::ios::binary);
  std::string head(bytes, '\0');
  in.read(&head[0], static_cast<std::streamsize>(bytes));
  EXPECT_EQ(static_cast<std::size_t>(in.gcount()), bytes) << relative << " is shorter than " << bytes << " bytes";
  const std::string path = dir.file(name);
  std::ofstream(path, std::ios::binary) << head;
  return path;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

template <class T>
void append_raw(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

const char* const kXyz = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

// ---------------------------------------------------------------------------------------------
// PCD

TEST(BadInputTable, PcdAsciiClaimingTenToTheTwelvePoints) {
  const std::string pcd = std::string(kXyz) + "WIDTH 1000000\nHEIGHT 1000000\nPOINTS 1000000000000\nDATA ascii\n1 2 3\n";
  expect_error<FormatError>([&] { read_pcd_from_memory(pcd, "big.pcd"); },
                            {"big.pcd: POINTS = 1000000000000 needs at least 6 bytes per point but the ascii body has 6 bytes"});
}

TEST(BadInputTable, PcdCompressedTenToTheEightPointsFromAFourByteLzfStream) {
  std::string pcd = std::string(kXyz) + "WIDTH 100000000\nHEIGHT 1\nPOINTS 100000000\nDATA binary_compressed\n";
  append_raw<std::uint32_t>(pcd, 4);                  // compressed size
  append_raw<std::uint32_t>(pcd, 1200000000u);        // uncompressed: 10^8 records of 12 bytes
  pcd += std::string("\x03" "abcd", 4);               // never decoded: refused from the sizes
  expect_error<FormatError>([&] { read_pcd_from_memory(pcd, "big.pcd"); },
                            {"big.pcd: LZF stream of 4 bytes cannot expand to 1200000000 bytes (at most 88 times its size)"});
}

TEST(BadInputTable, PcdWidthTimesHeightDiffersFromPoints) {
  const std::string pcd = std::string(kXyz) + "WIDTH 10\nHEIGHT 2\nPOINTS 21\nDATA ascii\n";
  expect_error<FormatError>([&] { read_pcd_from_memory(pcd, "x.pcd"); },
                            {"x.pcd: WIDTH * HEIGHT = 10 * 2 = 20 differs from POINTS = 21"});
}

TEST(BadInputTable, PcdTruncatedRealFiles) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string test0 = cut_copy(dir, "mosd/test/test0.pcd", 2048, "test0_cut.pcd");  // binary_compressed
  expect_error<FormatError>([&] { read_pcd(test0); },
                            {test0 + ": compressed size 2016609 is larger than the 1833 bytes that follow the size prefix"});
  const std::string bun0 = cut_copy(dir, "pcl/bun0.pcd", 2048, "bun0_cut.pcd");  // ascii
  expect_error<FormatError>([&] { read_pcd(bun0); },
                            {bun0 + ": POINTS = 397 needs at least 14 bytes per point but the ascii body has 1820 bytes"});
}

TEST(BadInputTable, PcdWrongMagicEmptyAndCorruptLzf) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string png = dir.file("depth.pcd");
  write_text(png, file_bytes(shared_data("lmo/test/000002/depth/000003.png")));
  expect_error<FormatError>([&] { read_pcd(png); }, {png + ": line 1: unknown header keyword '\\x89PNG' (before any DATA line)"});
  const std::string empty = dir.file("empty.pcd");
  write_text(empty, "");
  expect_error<FormatError>([&] { read_pcd(empty); }, {empty + ": empty file (no PCD header)"});
  std::string lzf = std::string(kXyz) + "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary_compressed\n";
  append_raw<std::uint32_t>(lzf, 3);
  append_raw<std::uint32_t>(lzf, 12);
  lzf += std::string("\x20\x05\x00", 3);  // a back-reference as the very first token
  expect_error<FormatError>([&] { read_pcd_from_memory(lzf, "lzf.pcd"); },
                            {"lzf.pcd: corrupt LZF stream: token at byte 0 of 3: back-reference 6 bytes back, only 0 bytes decoded"});
}

// ---------------------------------------------------------------------------------------------
// PLY

TEST(BadInputTable, PlyAsciiClaimingTenToTheTwelveVertices) {
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
                          "property float z\nend_header\n1 2 3\n";
  expect_error<FormatError>([&] { read_ply_mesh_from_memory(ply, "big.ply"); },
                            {"big.ply: element vertex claims 1000000000000 records of at least 6 bytes, but only 6 bytes of data remain"});
}

TEST(BadInputTable, PlyBinaryFaceCountOfTwoToTheThirtyTwoAfterThreeVertices) {
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 4294967295\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) append_raw<float>(ply, static_cast<float>(i));
  ply += std::string(4, '\0');
  expect_error<FormatError>([&] { read_ply_mesh_from_memory(ply, "faces.ply"); },
                            {"faces.ply: element face claims 4294967295 records of at least 1 bytes, but only 4 bytes of data remain"});
}

TEST(BadInputTable, PlyTruncatedRealFiles) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string obj1 = cut_copy(dir, "lmo/models/obj_000001.ply", 2048, "obj1_cut.ply");  // ascii
  expect_error<FormatError>([&] { read_ply_mesh(obj1); },
                            {obj1 + ": element vertex claims 5841 records of at least 20 bytes, but only 1727 bytes of data remain"});
  const std::string obj5 = cut_copy(dir, "lmo/models_eval/obj_000005.ply", 2048, "obj5_cut.ply");  // binary
  expect_error<FormatError>([&] { read_ply_mesh(obj5); },
                            {obj5 + ": truncated data: element vertex claims 9342 records of 12 bytes, but only 1847 bytes of "
                                    "data remain: the data ends in record 153"});
}

TEST(BadInputTable, PlyWrongMagicAndFaceIndexOutOfRange) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string bunny = dir.file("bunny.ply");
  write_text(bunny, file_bytes(shared_data("meshes/pybullet/bunny.obj")));
  expect_error<FormatError>([&] { read_ply_mesh(bunny); }, {bunny + ": not a PLY file: the first line is not 'ply'"});
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  expect_error<FormatError>([&] { read_ply_mesh_from_memory(ply, "f.ply"); },
                            {"f.ply: face 0: vertex index 7 out of range (element vertex has 3 vertices)"});
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST(BadInputTable, ObjTruncatedMidLineFaceBeyondTheVerticesAndWrongMagic) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string duck = cut_copy(dir, "meshes/pybullet/duck.obj", 4000, "duck_cut.obj");
  expect_error<FormatError>([&] { read_obj(duck); },
                            {duck + ": line 132: 'v' takes 3, 4 or 6 numbers (x y z [w] or x y z r g b), found 2"});
  expect_error<FormatError>([&] { read_obj_from_memory("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "f.obj"); },
                            {"f.obj: line 4: vertex index 4 out of range: 3 defined so far"});
  const std::string ply = dir.file("m.obj");
  write_text(ply, file_bytes(shared_data("lmo/models/obj_000001.ply")).substr(0, 4096));
  expect_error<FormatError>([&] { read_obj(ply); }, {ply + ": line 1: unknown statement 'ply'"});
}

// ---------------------------------------------------------------------------------------------
// Images

TEST(BadInputTable, ImageTruncatedRealPngTextAsPngColourAsDepthAndMissing) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string cut = cut_copy(dir, "lmo/test/000002/depth/000003.png", 1024, "depth_cut.png");
  expect_error<FormatError>([&] { read_depth(cut); }, {cut + ": cannot decode image (corrupt or truncated PNG/JPEG/TIFF)"});
  const std::string text = dir.file("text.png");
  write_text(text, "this is not an image\n");
  expect_error<FormatError>([&] { read_depth(text); },
                            {text + ": not a PNG, JPEG or TIFF image (the file starts with bytes 74 68 69 73)"});
  const std::string rgb = shared_data("lmo/test/000002/rgb/000003.png");
  expect_error<FormatError>([&] { read_depth(rgb); },
                            {rgb + ": depth must be a single-channel 16-bit image, found 8-bit with 3 channel(s)"});
  const std::string missing = dir.file("missing.png");
  expect_error<IoError>([&] { read_depth(missing); }, {missing + ": no such file"});
}

// ---------------------------------------------------------------------------------------------
// JSON

TEST(BadInputTable, JsonTruncatedRealFileAPngAndAnEmptyFile) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string gt = cut_copy(dir, "lmo/test/000002/scene_gt.json", 100, "scene_gt_cut.json");
  expect_error<FormatError>([&] { read_scene_gt(gt); },
                            {gt + ": malformed JSON: ", "parse error at line 2, column 99",
                             "invalid number; expected digit after '-'; last read: '-'"});
  const std::string png = dir.file("camera_png.json");
  write_text(png, file_bytes(shared_data("lmo/test/000002/depth/000003.png")));
  expect_error<FormatError>([&] { read_camera_json(png); },
                            {png + ": malformed JSON: ", "parse error at line 1, column 1", "invalid literal; last read: '\\x89'"});
  const std::string empty = dir.file("scene_camera.json");
  write_text(empty, "");
  expect_error<FormatError>([&] { read_scene_camera(empty); },
                            {empty + ": malformed JSON: ", "parse error at line 1, column 1",
                             "unexpected end of input; expected '[', '{', or a literal"});
}

TEST(BadInputTable, SceneGtNaNNullAndAScaledRotation) {
  const std::string tail = R"(, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 1000], "obj_id": 1}]})";
  // NaN is not JSON: the parser stops at it.
  expect_error<FormatError>([&] { read_scene_gt_from_memory(R"({"3": [{"cam_R_m2c": [NaN)" + tail, "scene_gt.json"); },
                            {"scene_gt.json: malformed JSON: ", "parse error at line 1, column 23",
                             "invalid literal; last read: '\"cam_R_m2c\": [N'"});
  expect_error<FormatError>([&] { read_scene_gt_from_memory(R"({"3": [{"cam_R_m2c": [null)" + tail, "scene_gt.json"); },
                            {"scene_gt.json: image 3, instance 0: \"cam_R_m2c\" value must be a number, found null"});
  const std::string scaled =
      R"({"3": [{"cam_R_m2c": [1.1, 0, 0, 0, 1.1, 0, 0, 0, 1.1], "cam_t_m2c": [0, 0, 1000], "obj_id": 1}]})";
  expect_error<FormatError>([&] { read_scene_gt_from_memory(scaled, "scene_gt.json"); },
                            {"scene_gt.json: image 3, instance 0: \"cam_R_m2c\" is not a rotation: "
                             "max |R^T R - I| = 0.210000 (tolerance 0.020000), det = 1.331000"});
}

TEST(BadInputTable, PoseJsonWithNaNAndANonRotation) {
  expect_error<FormatError>([&] { read_pose_json_from_memory(R"({"R": [1,0,0,0,1,0,0,0,1], "t": [NaN, 0, 0]})", "pose.json"); },
                            {"pose.json: malformed JSON: ", "parse error at line 1, column 34", "invalid literal; last read: '\"t\": [N'"});
  expect_error<FormatError>([&] { read_pose_json_from_memory(R"({"R": [1, 0, 0, 0, 2, 0, 0, 0, 1], "t": [0, 0, 0]})", "pose.json"); },
                            {"pose.json: R is not a rotation (orthonormal with det +1 within 1e-6)"});
}

TEST(BadInputTable, CameraFxZeroSceneCameraKeyAndNegativeDiameter) {
  // The intrinsics' own check (CameraIntrinsics::validate) reported as a problem of the file.
  expect_error<FormatError>(
      [&] {
        read_camera_json_from_memory(R"({"fx": 0, "fy": 500, "cx": 320, "cy": 240, "width": 640, "height": 480})", "camera.json");
      },
      {"camera.json: camera intrinsics: fx must be finite and > 0, got 0.000000"});
  expect_error<FormatError>(
      [&] {
        read_scene_camera_from_memory(R"({"three": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1], "depth_scale": 1.0}})",
                                      "scene_camera.json");
      },
      {"scene_camera.json: image id key \"three\" is not an integer"});
  expect_error<FormatError>([&] { read_models_info_from_memory(R"({"1": {"diameter": -1}})", "models_info.json"); },
                            {"models_info.json: object 1: \"diameter\" must be > 0, found -1"});
}

// ---------------------------------------------------------------------------------------------
// BOP results CSV

TEST(BadInputTable, ResultsCsvNaNTruncatedRealFileAndWrongHeader) {
  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  expect_error<FormatError>([&] { read_results_csv_from_memory(header + "2,3,1,1.0,nan 0 0 0 1 0 0 0 1,0 0 1000,1.0\n", "results.csv"); },
                            {"results.csv: line 2: R value 1 'nan' is not a finite number"});
  expect_error<FormatError>([&] { read_results_csv_from_memory("scene,image,object\n", "results.csv"); },
                            {"results.csv: line 1: header 'scene,image,object' is not 'scene_id,im_id,obj_id,score,R,t,time'"});
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string cut = cut_copy(dir, "bop_results_lmo/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv", 300, "cut.csv");
  expect_error<FormatError>([&] { read_results_csv(cut); },
                            {cut + ": line 3: has 5 comma-separated fields, expected 7 (scene_id,im_id,obj_id,score,R,t,time)"});
}

}  // namespace
}  // namespace pose6d::io
