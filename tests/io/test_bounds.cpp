// Reliability: no allocation sized by an untrusted header without a bound. Each input here claims far
// more than it holds (or more than pose6d reads) and must get a FormatError naming the input and
// the claim, before anything of that size is allocated: under the sanitizer build an allocation of
// 10^10 pixels or 10^12 points would abort the test, so passing is the proof.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/io/pose_json.hpp"
#include "test_support.hpp"

namespace pose6d::io {
namespace {

using test::expect_error;
using test::TempDir;
using test::write_text;

void append_be32(std::string& s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s += static_cast<char>((v >> shift) & 0xFFu);
}

// A PNG signature and IHDR chunk claiming width x height (the CRC is not checked before ours), then
// an IEND chunk: no pixel data at all.
std::string png_header(std::uint32_t width, std::uint32_t height, int bit_depth, int colour_type) {
  std::string png = "\x89PNG\r\n\x1a\n";
  append_be32(png, 13);
  png += "IHDR";
  append_be32(png, width);
  append_be32(png, height);
  png += static_cast<char>(bit_depth);
  png += static_cast<char>(colour_type);
  png += std::string(3, '\0');  // compression, filter, interlace
  append_be32(png, 0);          // CRC
  append_be32(png, 0);
  png += "IEND";
  append_be32(png, 0xAE426082u);
  return png;
}

// ---------------------------------------------------------------------------------------------
// Images: the size in the header is checked before OpenCV allocates the image.

TEST(Bounds, SixteenBitPngOfTenToTheTenPixels) {
  const std::string png = png_header(100000, 100000, 16, 0);
  expect_error<FormatError>([&] { read_depth_from_memory(png, "huge.png"); },
                            {"huge.png: PNG header claims 100000 x 100000 pixels",
                             "more than the 67108864 pixels pose6d reads"});
  expect_error<FormatError>([&] { read_color_from_memory(png, "huge.png"); }, {"huge.png", "100000 x 100000"});
  // The same through the file reader.
  TempDir dir;
  write_text(dir.file("huge.png"), png);
  expect_error<FormatError>([&] { read_depth(dir.file("huge.png")); }, {dir.file("huge.png"), "100000 x 100000"});
}

TEST(Bounds, PngLargerThanDeflateCanExpandItsFileTo) {
  // 8000 x 8000 is under the pixel cap, but 128 MB of pixels cannot come out of 45 bytes.
  expect_error<FormatError>([&] { read_depth_from_memory(png_header(8000, 8000, 16, 0), "big.png"); },
                            {"big.png: PNG header claims 8000 x 8000 pixels of 16 bits (128000000 bytes)",
                             "more than the file's 45 bytes can hold (deflate expands at most 1032 times)"});
}

TEST(Bounds, PngWithZeroWidth) {
  expect_error<FormatError>([&] { read_depth_from_memory(png_header(0, 480, 16, 0), "empty.png"); },
                            {"empty.png: PNG header claims 0 x 480 pixels (an empty image)"});
}

TEST(Bounds, TiffAndJpegHeadersOverTheCap) {
  // Classic little-endian TIFF: one directory with ImageWidth and ImageLength as LONG.
  std::string tiff("II*\0\x08\0\0\0", 8);
  tiff += std::string("\x02\0", 2);
  tiff += std::string("\x00\x01\x04\x00\x01\x00\x00\x00", 8) + std::string("\xA0\x86\x01\x00", 4);  // 256: 100000
  tiff += std::string("\x01\x01\x04\x00\x01\x00\x00\x00", 8) + std::string("\xA0\x86\x01\x00", 4);  // 257: 100000
  tiff += std::string(4, '\0');
  expect_error<FormatError>([&] { read_depth_from_memory(tiff, "huge.tiff"); },
                            {"huge.tiff: TIFF header claims 100000 x 100000 pixels", "more than the 67108864"});
  // A directory beyond the end of the file.
  std::string lost("MM\0*\x7F\xFF\xFF\xFF", 8);
  expect_error<FormatError>([&] { read_depth_from_memory(lost, "lost.tiff"); },
                            {"lost.tiff: TIFF's first image directory at byte 2147483647 lies beyond the file's 8 bytes"});
  // JPEG: SOI, then SOF0 with 65535 x 65535.
  const std::string jpeg("\xFF\xD8\xFF\xC0\x00\x11\x08\xFF\xFF\xFF\xFF\x03", 12);
  expect_error<FormatError>([&] { read_color_from_memory(jpeg + std::string(9, '\0'), "huge.jpg"); },
                            {"huge.jpg: JPEG header claims 65535 x 65535 pixels", "more than the 67108864"});
  expect_error<FormatError>([&] { read_color_from_memory(jpeg.substr(0, 6), "cut.jpg"); },
                            {"cut.jpg: JPEG file ends before its frame header (SOF)"});
}

TEST(Bounds, WrongMagicIsNamed) {
  expect_error<FormatError>([&] { read_depth_from_memory("BM6 not an image", "x.bmp"); },
                            {"x.bmp: not a PNG, JPEG or TIFF image (the file starts with bytes 42 4d 36 20)"});
  expect_error<FormatError>([&] { read_depth_from_memory("", "empty.png"); },
                            {"empty.png: empty file, not a PNG, JPEG or TIFF image"});
}

TEST(Bounds, RealSizedImagesStillRead) {
  TempDir dir;
  DepthImage d(640, 480, 1, 1000);
  write_png16(dir.file("d.png"), d);
  EXPECT_EQ(read_depth(dir.file("d.png")).data, d.data);
  // 64 x 64 of one value compresses far (about 30:1 here), still within deflate's 1032.
  ColorImage c(64, 64, 3, 200);
  write_color(dir.file("c.png"), c);
  EXPECT_EQ(read_color(dir.file("c.png")).data, c.data);
}

// ---------------------------------------------------------------------------------------------
// JSON: bounded while parsing (json_file.hpp).

TEST(Bounds, JsonWithAMillionObjects) {
  std::string text = "[";
  for (std::size_t i = 0; i < kMaxJsonContainers; ++i) text += "{},";
  text += "{}]";
  expect_error<FormatError>([&] { read_targets_from_memory(text, "targets.json"); },
                            {"targets.json: JSON holds more than 1000000 objects and arrays (the most pose6d reads)"});
}

TEST(Bounds, JsonWithTenMillionValues) {
  std::string text = "{\"1\": [";
  for (std::size_t i = 0; i < kMaxJsonValues; ++i) text += "0,";
  text += "0]}";
  expect_error<FormatError>([&] { read_scene_gt_from_memory(text, "scene_gt.json"); },
                            {"scene_gt.json: JSON holds more than 10000000 values (the most pose6d reads)"});
}

TEST(Bounds, JsonNestedAMillionDeep) {
  const std::string text = std::string(1000000, '[') + std::string(1000000, ']');
  expect_error<FormatError>([&] { read_camera_json_from_memory(text, "camera.json"); },
                            {"camera.json: JSON nests deeper than 64 levels"});
  // 64 levels are fine for the parser (and then not a camera).
  const std::string deep = std::string(64, '[') + std::string(64, ']');
  expect_error<FormatError>([&] { read_camera_json_from_memory(deep, "camera.json"); },
                            {"camera.json: expected a JSON object with camera intrinsics"});
}

TEST(Bounds, JsonFileLargerThanTheCapIsNotRead) {
  TempDir dir;
  const std::string path = dir.file("scene_gt.json");
  { std::ofstream(path) << "{}"; }
  std::filesystem::resize_file(path, kMaxJsonBytes + 1);  // sparse: costs no disk
  expect_error<FormatError>([&] { read_scene_gt(path); },
                            {path, "JSON file of 134217729 bytes is larger than the 134217728 bytes pose6d reads"});
}

TEST(Bounds, LongValuesAreCutInMessages) {
  // A wrong-type value of a megabyte is quoted in the error, not copied whole into it.
  const std::string text = R"({"fx": ")" + std::string(1000000, 'a') + R"(", "fy": 1, "cx": 1, "cy": 1, "width": 1, "height": 1})";
  const std::string message = test::message_of<FormatError>([&] { read_camera_json_from_memory(text, "camera.json"); });
  test::expect_contains(message, "key 'fx' must be a number, found \"aaaa");
  EXPECT_LT(message.size(), 200u) << message.substr(0, 300);
}

// ---------------------------------------------------------------------------------------------
// Point clouds and meshes through the memory readers (the file readers are covered in test_pcd and
// test_ply with the same claims).

TEST(Bounds, PcdAndPlyClaimingTenToTheTwelvePoints) {
  const std::string pcd =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000\nHEIGHT 1000000\nPOINTS 1000000000000\nDATA binary\n" +
      std::string(24, '\0');
  expect_error<FormatError>([&] { read_pcd_from_memory(pcd, "big.pcd"); },
                            {"big.pcd: truncated binary body: 24 bytes for POINTS = 1000000000000 records of 12 bytes"});
  const std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n" + std::string(24, '\0');
  expect_error<FormatError>([&] { read_ply_mesh_from_memory(ply, "big.ply"); },
                            {"big.ply: truncated data: element vertex claims 1000000000000 records of 12 bytes, "
                             "but only 24 bytes of data remain: the data ends in record 2"});
}

}  // namespace
}  // namespace pose6d::io
