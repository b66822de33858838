// PCD reader/writer and its LZF codec. Figures on the real files were computed independently with
// a numpy PCD parser (its own pure-Python LZF decoder) and cross-checked with Open3D 0.16.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/lzf.hpp"
#include "pose6d/io/pcd.hpp"
#include "test_support.hpp"

namespace pose6d::io {
namespace {

using test::shared_data;
using test::TempDir;
using test::write_text;

std::uint32_t bits(float f) {
  std::uint32_t b = 0;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

float from_bits(std::uint32_t b) {
  float f = 0.0f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

std::map<std::uint32_t, std::size_t> label_counts(const PointCloud& cloud) {
  std::map<std::uint32_t, std::size_t> counts;
  for (std::uint32_t l : cloud.label) ++counts[l];
  return counts;
}

std::uint64_t sum_red(const PointCloud& cloud) {
  std::uint64_t sum = 0;
  for (std::uint32_t c : cloud.rgba) sum += red(c);
  return sum;
}

// Mean of red, green, blue over the valid points.
std::array<double, 3> mean_color_of_valid(const PointCloud& cloud) {
  std::array<double, 3> sum = {0, 0, 0};
  std::size_t n = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    sum[0] += red(cloud.rgba[i]);
    sum[1] += green(cloud.rgba[i]);
    sum[2] += blue(cloud.rgba[i]);
    ++n;
  }
  return {sum[0] / n, sum[1] / n, sum[2] / n};
}

// Floats equal bit for bit, or (for ascii, where a NaN's payload is not text) both NaN.
void expect_same_floats(const std::vector<float>& a, const std::vector<float>& b, bool nan_payload_kept,
                        const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!nan_payload_kept && std::isnan(a[i])) {
      ASSERT_TRUE(std::isnan(b[i])) << what << "[" << i << "]";
    } else {
      ASSERT_EQ(bits(a[i]), bits(b[i])) << what << "[" << i << "] " << a[i] << " vs " << b[i];
    }
  }
}

void expect_same_cloud(const PointCloud& a, const PointCloud& b, bool nan_payload_kept) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  expect_same_floats(a.x, b.x, nan_payload_kept, "x");
  expect_same_floats(a.y, b.y, nan_payload_kept, "y");
  expect_same_floats(a.z, b.z, nan_payload_kept, "z");
  expect_same_floats(a.nx, b.nx, nan_payload_kept, "nx");
  expect_same_floats(a.ny, b.ny, nan_payload_kept, "ny");
  expect_same_floats(a.nz, b.nz, nan_payload_kept, "nz");
  EXPECT_EQ(a.rgba, b.rgba);
  EXPECT_EQ(a.label, b.label);
}

const PcdEncoding kEncodings[] = {PcdEncoding::ascii, PcdEncoding::binary, PcdEncoding::binary_compressed};
const char* name_of(PcdEncoding e) {
  return e == PcdEncoding::ascii ? "ascii" : e == PcdEncoding::binary ? "binary" : "binary_compressed";
}

// ---------------------------------------------------------------------------------------------
// Real files

TEST(PcdReal, MosdTest0IsOrganisedWithLabelsAndNaNForLabelZero) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("mosd/test/test0.pcd"));
  EXPECT_EQ(cloud.width, 640u);
  EXPECT_EQ(cloud.height, 480u);
  EXPECT_TRUE(cloud.is_organised());
  ASSERT_EQ(cloud.size(), 307200u);
  ASSERT_TRUE(cloud.has_labels());
  ASSERT_TRUE(cloud.has_color());
  EXPECT_FALSE(cloud.has_normals());
  const std::map<std::uint32_t, std::size_t> expected = {{0, 118002}, {1, 162732}, {20, 16630}, {30, 9836}};
  EXPECT_EQ(label_counts(cloud), expected);
  EXPECT_EQ(cloud.count_valid(), 189198u);  // = 307200 - 118002
  for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(cloud.valid(i), cloud.label[i] != 0) << "point " << i;
  // The file's rgba field has alpha 0 everywhere; an rgba field is kept as written.
  EXPECT_EQ(alpha(cloud.rgba[0]), 0u);
  const auto mean = mean_color_of_valid(cloud);
  EXPECT_NEAR(mean[0], 176.3582, 1e-3);
  EXPECT_NEAR(mean[1], 160.3626, 1e-3);
  EXPECT_NEAR(mean[2], 162.1362, 1e-3);
}

TEST(PcdReal, EveryMosdSceneReads) {
  POSE6D_REQUIRE_DATA();
  struct SceneCounts {
    std::uint32_t width, height;
    std::size_t valid;
  };
  // test43 is the exception: unorganised (170986 x 1), its invalid points already removed.
  const std::map<std::string, SceneCounts> expected = {
      {"test0.pcd", {640, 480, 189198}},  {"test16.pcd", {640, 480, 187775}},  {"test24.pcd", {640, 480, 185257}},
      {"test31.pcd", {640, 480, 170909}}, {"test43.pcd", {170986, 1, 170986}}, {"test55.pcd", {640, 480, 175178}}};
  std::set<std::string> seen;
  for (const auto& entry : std::filesystem::directory_iterator(shared_data("mosd/test"))) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".pcd") continue;
    seen.insert(name);
    ASSERT_EQ(expected.count(name), 1u) << "unexpected file " << name;
    const PointCloud cloud = read_pcd(entry.path().string());
    const SceneCounts& e = expected.at(name);
    EXPECT_EQ(cloud.width, e.width) << name;
    EXPECT_EQ(cloud.height, e.height) << name;
    EXPECT_EQ(cloud.count_valid(), e.valid) << name;
    ASSERT_TRUE(cloud.has_labels()) << name;
    for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_EQ(cloud.valid(i), cloud.label[i] != 0) << name << " " << i;
  }
  EXPECT_EQ(seen.size(), expected.size());
}

TEST(PcdReal, MilkCartonSceneIsOrganisedWithOpaqueColour) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("pcl/milk_cartoon_all_small_clorox.pcd"));
  EXPECT_EQ(cloud.width, 640u);
  EXPECT_EQ(cloud.height, 480u);
  EXPECT_EQ(cloud.count_valid(), 241407u);
  ASSERT_TRUE(cloud.has_color());
  for (std::uint32_t c : cloud.rgba) ASSERT_EQ(alpha(c), 255u);
  EXPECT_EQ(sum_red(cloud), 24001028u);
  const auto mean = mean_color_of_valid(cloud);
  EXPECT_NEAR(mean[0], 75.3630, 1e-3);
  EXPECT_NEAR(mean[1], 68.0144, 1e-3);
  EXPECT_NEAR(mean[2], 61.5022, 1e-3);
}

// milk.pcd is the carton's segment of the scene: every one of its points is a scene point, bit for
// bit (later stages use it as a ground-truth segment), and milk_color.pcd adds the scene's colours.
TEST(PcdReal, MilkSegmentIsASubsetOfTheScene) {
  POSE6D_REQUIRE_DATA();
  const PointCloud scene = read_pcd(shared_data("pcl/milk_cartoon_all_small_clorox.pcd"));
  const PointCloud milk = read_pcd(shared_data("pcl/milk.pcd"));
  const PointCloud milk_color = read_pcd(shared_data("pcl/milk_color.pcd"));
  ASSERT_EQ(milk.size(), 13704u);
  EXPECT_EQ(milk.width, 13704u);
  EXPECT_EQ(milk.height, 1u);
  EXPECT_EQ(milk.count_valid(), 13704u);
  EXPECT_FALSE(milk.has_color());
  ASSERT_EQ(milk_color.size(), milk.size());

  const auto key = [](const PointCloud& c, std::size_t i) {
    return std::to_string(bits(c.x[i])) + "," + std::to_string(bits(c.y[i])) + "," + std::to_string(bits(c.z[i]));
  };
  std::unordered_map<std::string, std::size_t> scene_index;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    if (scene.valid(i)) scene_index.emplace(key(scene, i), i);
  }
  std::set<std::size_t> hit;
  for (std::size_t i = 0; i < milk.size(); ++i) {
    const auto it = scene_index.find(key(milk, i));
    ASSERT_NE(it, scene_index.end()) << "milk point " << i << " is not in the scene";
    hit.insert(it->second);
    ASSERT_EQ(key(milk_color, i), key(milk, i));
    ASSERT_EQ(milk_color.rgba[i], scene.rgba[it->second]) << "milk point " << i;
    if (i == 0) {
      EXPECT_EQ(it->second, 62310u);  // pixel (u 230, v 97)
    }
  }
  EXPECT_EQ(hit.size(), milk.size());  // distinct scene points
}

TEST(PcdReal, TableSceneMugIsOrganised) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("pcl/table_scene_mug_stereo_textured.pcd"));
  EXPECT_EQ(cloud.width, 640u);
  EXPECT_EQ(cloud.height, 480u);
  EXPECT_EQ(cloud.count_valid(), 209280u);
  EXPECT_EQ(sum_red(cloud), 54255613u);
}

TEST(PcdReal, GrabberSequenceFrameIsOrganised) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("pcl/grabber_sequences/pcd/frame_20121214T142255.814212.pcd"));
  EXPECT_EQ(cloud.width, 640u);
  EXPECT_EQ(cloud.height, 480u);
  EXPECT_EQ(cloud.count_valid(), 271575u);
  EXPECT_EQ(sum_red(cloud), 21149585u);
}

TEST(PcdReal, MilkModelIsPureBlue) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("pcl/correspondence_grouping/milk_model.pcd"));
  ASSERT_EQ(cloud.size(), 12575u);
  EXPECT_EQ(cloud.count_valid(), 12575u);
  for (std::uint32_t c : cloud.rgba) ASSERT_EQ(c, 0x000000FFu);  // rgba as written: alpha 0, blue 255
}

TEST(PcdReal, BunnyAsciiHasNormalsAndSkipsCurvature) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("pcl/bun0.pcd"));
  ASSERT_EQ(cloud.size(), 397u);
  EXPECT_EQ(cloud.width, 397u);
  EXPECT_EQ(cloud.height, 1u);
  ASSERT_TRUE(cloud.has_normals());
  EXPECT_FALSE(cloud.has_color());
  // First and last lines of the file.
  EXPECT_EQ(cloud.x[0], 0.0054215998f);
  EXPECT_EQ(cloud.y[0], 0.11349f);
  EXPECT_EQ(cloud.z[0], 0.040748999f);
  EXPECT_EQ(cloud.nx[0], -0.16884723f);
  EXPECT_EQ(cloud.ny[0], -0.45159745f);
  EXPECT_EQ(cloud.nz[0], -0.87609947f);
  EXPECT_EQ(cloud.x[396], -0.077930003f);
  EXPECT_EQ(cloud.nz[396], -0.48764735f);
  double sum_z = 0;
  for (float z : cloud.z) sum_z += z;
  EXPECT_NEAR(sum_z, 10.838877076108474, 1e-9);
}

TEST(PcdReal, SacPlaneAsciiKeepsNanNormals) {
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = read_pcd(shared_data("pcl/sac_plane_test.pcd"));
  ASSERT_EQ(cloud.size(), 3283u);
  EXPECT_EQ(cloud.count_valid(), 3283u);
  ASSERT_TRUE(cloud.has_normals());
  std::size_t nan_normals = 0;
  for (float n : cloud.nx) nan_normals += std::isnan(n) ? 1u : 0u;
  EXPECT_EQ(nan_normals, 15u);
  EXPECT_TRUE(std::isnan(cloud.nz[151]));  // file line 163: "0.74564999 0.1992 0.23275 nan nan nan nan"
  EXPECT_EQ(cloud.x[151], 0.74564999f);
  EXPECT_EQ(cloud.x[0], 1.068f);
  double sum_x = 0;
  for (float x : cloud.x) sum_x += x;
  EXPECT_NEAR(sum_x, 3697.3390234708786, 1e-7);
}

// ---------------------------------------------------------------------------------------------
// Reader features on hand-written files

std::string pcd_header(const std::string& fields, const std::string& size, const std::string& type,
                       const std::string& count, std::size_t width, std::size_t height, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " +
         type + "\nCOUNT " + count + "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(width * height) + "\nDATA " + data + "\n";
}

template <typename T>
void append_raw(std::string& out, T value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof value);
}

TEST(PcdFeatures, AsciiWithPaddingMultiValueFieldsNanTabsAndCrlf) {
  TempDir dir;
  const std::string path = dir.file("a.pcd");
  // "_" padding, a COUNT 3 field, an rgb float from an old writer (bits 0x00FF8000), a signed label,
  // "nan" spelt three ways, tabs, CRLF, comments inside the header and a blank line in the body.
  const float old_rgb = from_bits(0x00FF8000u);
  char rgb_text[32];
  std::snprintf(rgb_text, sizeof rgb_text, "%.9g", static_cast<double>(old_rgb));
  write_text(path,
             "# comment\r\nVERSION .7\r\nFIELDS x _ y z hist rgb label\r\n# another comment\r\nSIZE 4 1 4 8 4 4 4\r\n"
             "TYPE F U F F F F I\r\nCOUNT 1 2 1 1 3 1 1\r\nWIDTH 3\r\nHEIGHT 1\r\nVIEWPOINT 0 0 0 1 0 0 0\r\n"
             "POINTS 3\r\nDATA ascii\r\n"
             "1.5\t7 7\t-2.25 3e-1 0.1 0.2 0.3 " +
                 std::string(rgb_text) +
                 " -1\r\n"
                 "\r\n"
                 "nan 0 0 NaN -nan 9 9 9 4294901760 2\r\n"
                 "-0 0 0 1e-40 inf 1 2 3 0 7\r\n");
  const PointCloud cloud = read_pcd(path);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_EQ(cloud.x[0], 1.5f);
  EXPECT_EQ(cloud.y[0], -2.25f);
  EXPECT_EQ(cloud.z[0], 0.3f);            // a SIZE 8 field in ascii: text parsed straight to float
  EXPECT_EQ(cloud.rgba[0], 0xFFFF8000u);  // old float rgb: bits kept, alpha forced to 255
  EXPECT_EQ(cloud.rgba[1], 0xFFFF0000u);  // PCL >= 1.8 writes the bits as an integer
  EXPECT_EQ(cloud.rgba[2], 0xFF000000u);
  EXPECT_EQ(cloud.label[0], 0xFFFFFFFFu);  // signed -1 keeps its bits
  EXPECT_EQ(cloud.label[1], 2u);
  EXPECT_TRUE(std::isnan(cloud.x[1]));
  EXPECT_TRUE(std::isnan(cloud.z[1]));
  EXPECT_FALSE(cloud.valid(1));
  EXPECT_EQ(bits(cloud.x[2]), 0x80000000u);  // -0 stays negative zero
  EXPECT_EQ(cloud.y[2], 1e-40f);             // subnormal
  EXPECT_TRUE(std::isinf(cloud.z[2]));
  EXPECT_FALSE(cloud.has_normals());
}

TEST(PcdFeatures, BinaryRecordsWithPaddingDoublesAndSmallLabels) {
  TempDir dir;
  const std::string path = dir.file("b.pcd");
  std::string file =
      pcd_header("label x y z _ hist rgba", "2 4 4 8 1 4 4", "U F F F U F U", "1 1 1 1 3 2 1", 2, 1, "binary");
  const float xs[2] = {0.25f, std::numeric_limits<float>::quiet_NaN()};
  for (int i = 0; i < 2; ++i) {
    append_raw<std::uint16_t>(file, static_cast<std::uint16_t>(40000 + i));
    append_raw<float>(file, xs[i]);
    append_raw<float>(file, -1.0f * i);
    append_raw<double>(file, 0.1 + i);
    file.append("\x01\x02\x03", 3);
    append_raw<float>(file, 9.0f);
    append_raw<float>(file, 9.0f);
    append_raw<std::uint32_t>(file, 0x12345678u + i);
  }
  file += "trailing bytes are ignored, as PCL ignores them";
  write_text(path, file);
  const PointCloud cloud = read_pcd(path);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.label, (std::vector<std::uint32_t>{40000, 40001}));
  EXPECT_EQ(cloud.x[0], 0.25f);
  EXPECT_TRUE(std::isnan(cloud.x[1]));
  EXPECT_EQ(cloud.y[1], -1.0f);
  EXPECT_EQ(cloud.z[0], 0.1f);
  EXPECT_EQ(cloud.z[1], 1.1f);
  EXPECT_EQ(cloud.rgba, (std::vector<std::uint32_t>{0x12345678u, 0x12345679u}));  // rgba: alpha as written
}

// binary_compressed is field-major: all values of field 1, then all of field 2, ... where a field
// with COUNT k holds k values per point; PCL leaves "_" padding fields out of the compressed data.
TEST(PcdFeatures, CompressedFieldMajorWithMultiValueAndPaddingFields) {
  TempDir dir;
  const std::string path = dir.file("c.pcd");
  const std::size_t n = 5;
  std::string unpacked;
  for (std::size_t i = 0; i < n; ++i) append_raw<float>(unpacked, 1.0f + i);   // x
  for (std::size_t i = 0; i < 2 * n; ++i) append_raw<float>(unpacked, -7.0f);  // fpfh, COUNT 2
  for (std::size_t i = 0; i < n; ++i) append_raw<float>(unpacked, 10.0f + i);  // y
  for (std::size_t i = 0; i < n; ++i) append_raw<float>(unpacked, 20.0f + i);  // z
  for (std::size_t i = 0; i < n; ++i) append_raw<std::uint8_t>(unpacked, static_cast<std::uint8_t>(i));  // label
  const std::string stream = lzf_compress(unpacked);
  std::string file =
      pcd_header("x fpfh _ y z label", "4 4 4 4 4 1", "F F F F F U", "1 2 1 1 1 1", n, 1, "binary_compressed");
  append_raw<std::uint32_t>(file, static_cast<std::uint32_t>(stream.size()));
  append_raw<std::uint32_t>(file, static_cast<std::uint32_t>(unpacked.size()));
  write_text(path, file + stream);
  const PointCloud cloud = read_pcd(path);
  ASSERT_EQ(cloud.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(cloud.x[i], 1.0f + i);
    EXPECT_EQ(cloud.y[i], 10.0f + i);
    EXPECT_EQ(cloud.z[i], 20.0f + i);
    EXPECT_EQ(cloud.label[i], i);
  }
}

// ---------------------------------------------------------------------------------------------
// Round trips

PointCloud synthetic_cloud() {
  PointCloud c;
  c.width = 4;
  c.height = 3;
  const std::size_t n = 12;
  const float specials[] = {0.0f,
                            -0.0f,
                            std::numeric_limits<float>::quiet_NaN(),
                            1e-40f,
                            3.4e38f,
                            -1.2345678e-7f,
                            0.1f,
                            from_bits(0x7FC12345u) /* NaN with a payload */};
  for (std::size_t i = 0; i < n; ++i) {
    c.x.push_back(specials[i % 8]);
    c.y.push_back(0.5f * static_cast<float>(i) - 1.0f);
    c.z.push_back(specials[(i + 3) % 8]);
    c.nx.push_back(std::sqrt(0.5f));
    c.ny.push_back(-std::sqrt(0.5f));
    c.nz.push_back(i == 5 ? std::numeric_limits<float>::quiet_NaN() : 0.0f);
    // 0xFFFF0000 is a NaN when read as a float: it must survive every encoding.
    c.rgba.push_back(i % 2 == 0 ? 0xFFFF0000u : pack_rgba(static_cast<std::uint8_t>(20 * i), 3, 250));
    c.label.push_back(i == 7 ? 0xFFFFFFFFu : static_cast<std::uint32_t>(i * 10));
  }
  return c;
}

TEST(PcdRoundTrip, SyntheticCloudWithEveryFieldInEveryEncoding) {
  TempDir dir;
  const PointCloud original = synthetic_cloud();
  for (PcdEncoding e : kEncodings) {
    SCOPED_TRACE(name_of(e));
    const std::string path = dir.file(std::string("s_") + name_of(e) + ".pcd");
    write_pcd(path, original, e);
    const PointCloud back = read_pcd(path);
    ASSERT_TRUE(back.has_normals() && back.has_color() && back.has_labels());
    expect_same_cloud(original, back, e != PcdEncoding::ascii);
  }
}

TEST(PcdRoundTrip, RealSceneInEveryEncoding) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const PointCloud original = read_pcd(shared_data("pcl/milk_cartoon_all_small_clorox.pcd"));
  for (PcdEncoding e : kEncodings) {
    SCOPED_TRACE(name_of(e));
    const std::string path = dir.file(std::string("scene_") + name_of(e) + ".pcd");
    write_pcd(path, original, e);
    const PointCloud back = read_pcd(path);
    EXPECT_EQ(back.count_valid(), 241407u);
    expect_same_cloud(original, back, e != PcdEncoding::ascii);
  }
}

// PCL's "rgb" field has no alpha: whatever alpha the cloud holds, the file reads back opaque.
TEST(PcdRoundTrip, LabelledSceneKeepsLabelsAndColourButNotAlpha) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const PointCloud original = read_pcd(shared_data("mosd/test/test0.pcd"));
  const std::string path = dir.file("test0.pcd");
  write_pcd(path, original, PcdEncoding::binary_compressed);
  const PointCloud back = read_pcd(path);
  EXPECT_EQ(back.label, original.label);
  expect_same_floats(original.x, back.x, true, "x");
  expect_same_floats(original.z, back.z, true, "z");
  ASSERT_EQ(back.rgba.size(), original.rgba.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    ASSERT_EQ(back.rgba[i], original.rgba[i] | 0xFF000000u) << i;
  }
}

TEST(PcdRoundTrip, EmptyCloudInEveryEncoding) {
  TempDir dir;
  const PointCloud empty;
  for (PcdEncoding e : kEncodings) {
    const std::string path = dir.file(std::string("empty_") + name_of(e) + ".pcd");
    write_pcd(path, empty, e);
    const PointCloud back = read_pcd(path);
    EXPECT_TRUE(back.empty()) << name_of(e);
    EXPECT_EQ(back.width, 0u);
  }
}

// The compressed file holds the fields one after another (x block first) and is much smaller than
// the binary one: PCL's own file of this scene is 1.9 times smaller than its data.
TEST(PcdRoundTrip, CompressedIsFieldMajorAndReallyCompresses) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const PointCloud scene = read_pcd(shared_data("pcl/milk_cartoon_all_small_clorox.pcd"));
  write_pcd(dir.file("b.pcd"), scene, PcdEncoding::binary);
  write_pcd(dir.file("c.pcd"), scene, PcdEncoding::binary_compressed);
  const std::string file = test::read_text(dir.file("c.pcd"));
  const std::size_t body = file.find("DATA binary_compressed\n");
  ASSERT_NE(body, std::string::npos);
  const std::size_t start = body + std::strlen("DATA binary_compressed\n");
  std::uint32_t sizes[2];
  std::memcpy(sizes, file.data() + start, sizeof sizes);
  EXPECT_EQ(sizes[1], scene.size() * 16);  // x y z rgb, 4 bytes each
  EXPECT_EQ(start + 8 + sizes[0], file.size());
  const std::string unpacked = lzf_decompress(std::string_view(file).substr(start + 8, sizes[0]), sizes[1], "c.pcd");
  EXPECT_EQ(std::memcmp(unpacked.data(), scene.x.data(), 4 * scene.size()), 0);
  EXPECT_EQ(std::memcmp(unpacked.data() + 12 * scene.size(), scene.rgba.data(), 4 * scene.size()), 0);
  const auto binary_size = std::filesystem::file_size(dir.file("b.pcd"));
  const auto compressed_size = std::filesystem::file_size(dir.file("c.pcd"));
  EXPECT_LT(compressed_size * 3, binary_size * 2) << compressed_size << " vs " << binary_size;
}

TEST(PcdRoundTrip, WriteRejectsAnInconsistentCloud) {
  TempDir dir;
  PointCloud cloud = synthetic_cloud();
  cloud.width = 5;  // 5 * 3 != 12
  EXPECT_THROW(write_pcd(dir.file("w.pcd"), cloud, PcdEncoding::binary), InvalidArgument);
  cloud = synthetic_cloud();
  cloud.label.pop_back();
  EXPECT_THROW(write_pcd(dir.file("w.pcd"), cloud, PcdEncoding::binary), InvalidArgument);
}

TEST(PcdRoundTrip, WriteToAMissingFolderIsAnIoError) {
  TempDir dir;
  const std::string path = dir.file("no_such_folder/w.pcd");
  try {
    write_pcd(path, synthetic_cloud());
    FAIL() << "no exception";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// LZF codec

TEST(PcdLzf, DecodesHandAssembledTokens) {
  // literal "abc"; back-reference length 6 distance 3 (overlapping); long back-reference
  // (length code 7 + 10 = 17, so 19 bytes) distance 1, which repeats the last 'c'.
  const std::string stream = std::string(
                                 "\x02"
                                 "abc",
                                 4) +
                             std::string("\x80\x02", 2) + std::string("\xE0\x0A\x00", 3);
  EXPECT_EQ(lzf_decompress(stream, 9 + 19, "t"), "abcabcabc" + std::string(19, 'c'));
}

TEST(PcdLzf, CompressorRoundTripsAndIsBounded) {
  std::mt19937 rng(7);
  std::string random(100000, '\0');
  for (char& c : random) c = static_cast<char>(rng() & 0xFF);
  std::string text;
  for (int i = 0; i < 2000; ++i)
    text += "point " + std::to_string(i % 37) + " lies at " + std::to_string(i * 0.25) + "\n";
  const std::vector<std::string> inputs = {"",
                                           "a",
                                           "ab",
                                           "abc",
                                           std::string(100000, '\0'),
                                           random,
                                           text,
                                           std::string(300, 'x') + "y" + std::string(9000, 'x')};
  for (const std::string& input : inputs) {
    const std::string stream = lzf_compress(input);
    EXPECT_LE(stream.size(), input.size() + input.size() / 32 + 1);
    EXPECT_EQ(lzf_decompress(stream, input.size(), "t"), input) << "input of " << input.size() << " bytes";
  }
  EXPECT_LT(lzf_compress(std::string(100000, '\0')).size(), 1200u);  // 3 bytes per 264-byte run
  EXPECT_LT(lzf_compress(text).size(), text.size() / 3);
  // Every hash-table size (2^8 slots up to 2^14, chosen from the input's size), around each step.
  for (std::size_t n = 128; n <= 32768; n *= 2) {
    for (const std::size_t size : {n - 1, n, n + 1}) {
      const std::string input = text.substr(0, size);
      const std::string stream = lzf_compress(input);
      // The text repeats itself within a few lines: from 1 KB on, half the size at most (it is a
      // quarter to a third from 2 KB on; the first 128 bytes hardly repeat).
      if (size >= 1024) {
        EXPECT_LT(stream.size(), input.size() / 2) << size;
      }
      EXPECT_EQ(lzf_decompress(stream, input.size(), "t"), input) << "input of " << size << " bytes";
    }
  }
}

std::string lzf_error(const std::string& stream, std::size_t expected_size) {
  try {
    lzf_decompress(stream, expected_size, "src");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no FormatError";
}

TEST(PcdLzf, CorruptStreamsAreFormatErrors) {
  using std::string;
  EXPECT_NE(lzf_error(string("\x05"
                             "ab",
                             3),
                      6)
                .find("literal run of 6 bytes, only 2 left"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x02"
                             "abc",
                             4),
                      2)
                .find("overruns the expected 2 bytes"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x00"
                             "a"
                             "\x20\x05",
                             4),
                      4)
                .find("6 bytes back, only 1 bytes decoded"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x00"
                             "a"
                             "\x20",
                             3),
                      4)
                .find("missing its offset byte"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x00"
                             "a"
                             "\xE0",
                             3),
                      40)
                .find("missing its length byte"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x00"
                             "a"
                             "\x20\x00",
                             4),
                      3)
                .find("overruns"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x01"
                             "ab",
                             3),
                      5)
                .find("ends after 2 bytes of output, expected 5"),
            string::npos);
  EXPECT_NE(lzf_error(string("\x01"
                             "ab",
                             3),
                      100000)
                .find("cannot expand to 100000 bytes"),
            string::npos);
  EXPECT_EQ(lzf_error(string("\x00"
                             "a"
                             "\x20\x00",
                             4),
                      4),
            "no FormatError");  // "a" + 3 x "a"
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the file and the problem

const std::string kXyzHeader = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "ascii");

// Writes `content`, reads it, and expects a FormatError whose message starts with the file's path
// and contains `fragment`.
void expect_format_error(const std::string& content, const std::string& fragment) {
  TempDir dir;
  const std::string path = dir.file("bad.pcd");
  write_text(path, content);
  try {
    read_pcd(path);
    ADD_FAILURE() << "no exception; expected a FormatError with: " << fragment;
  } catch (const FormatError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << "message does not start with the path: " << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << "message: " << message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FormatError: " << e.what();
  }
}

TEST(PcdErrors, MissingFileIsAnIoError) {
  TempDir dir;
  const std::string path = dir.file("missing.pcd");
  try {
    read_pcd(path);
    FAIL() << "no exception";
  } catch (const IoError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos);
    EXPECT_NE(message.find("cannot open"), std::string::npos) << message;
  }
}

TEST(PcdErrors, EmptyFile) { expect_format_error("", "empty file"); }

TEST(PcdErrors, MissingDataLine) {
  expect_format_error("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\n",
                      "header has no DATA line");
}

TEST(PcdErrors, UnknownDataEncoding) {
  expect_format_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA binary_lz4\n",
                      "line 6: unknown DATA encoding 'binary_lz4' (expected ascii, binary or binary_compressed)");
}

TEST(PcdErrors, SizeCountDiffersFromFields) {
  expect_format_error(pcd_header("x y z rgb", "4 4 4", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 4\n",
                      "line 4: SIZE has 3 values but FIELDS names 4 fields");
}

TEST(PcdErrors, TypeCountDiffersFromFields) {
  expect_format_error(pcd_header("x y z", "4 4 4", "F F F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
                      "line 5: TYPE has 4 values but FIELDS names 3 fields");
}

TEST(PcdErrors, CountCountDiffersFromFields) {
  expect_format_error(pcd_header("x y z", "4 4 4", "F F F", "1 1", 1, 1, "ascii") + "1 2 3\n",
                      "line 6: COUNT has 2 values but FIELDS names 3 fields");
}

TEST(PcdErrors, BadSizeAndTypeValues) {
  expect_format_error(pcd_header("x y z", "4 3 4", "F F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
                      "SIZE '3' of field 'y' is not 1, 2, 4 or 8");
  expect_format_error(pcd_header("x y z", "4 4 4", "F D F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
                      "TYPE 'D' of field 'y' is not F, U or I");
  expect_format_error(pcd_header("x y z", "4 4 2", "F F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
                      "SIZE 2 of field 'z' is not 4 or 8 as TYPE F needs");
  expect_format_error(pcd_header("x y z", "4 4 4", "F F F", "1 0 1", 1, 1, "ascii") + "1 2 3\n",
                      "COUNT '0' of field 'y' is not a positive integer");
}

TEST(PcdErrors, NoXField) {
  expect_format_error(pcd_header("y z rgb", "4 4 4", "F F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
                      "FIELDS has no 'x' field (found: y z rgb)");
}

TEST(PcdErrors, CoordinateThatIsNotAFloat) {
  expect_format_error(pcd_header("x y z", "4 4 4", "U F F", "1 1 1", 1, 1, "ascii") + "1 2 3\n",
                      "field 'x' must be TYPE F COUNT 1, found TYPE U SIZE 4 COUNT 1");
}

TEST(PcdErrors, DuplicateField) {
  expect_format_error(pcd_header("x y z x", "4 4 4 4", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 4\n",
                      "field 'x' appears twice");
}

TEST(PcdErrors, UnknownHeaderKeywordAndRepeatedLine) {
  expect_format_error("VERSION 0.7\nFIELDS x y z\nCOLOURS 3\nDATA ascii\n", "line 3: unknown header keyword 'COLOURS'");
  expect_format_error("FIELDS x y z\nWIDTH 1\nWIDTH 2\nDATA ascii\n", "line 3: second WIDTH line (first on line 2)");
}

TEST(PcdErrors, BadVersionViewpointAndWidth) {
  const std::string fields = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  expect_format_error("VERSION 0.8\n" + fields + "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "line 1: unsupported VERSION");
  expect_format_error(fields + "WIDTH 1\nVIEWPOINT 0 0 0 1 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "line 5: VIEWPOINT must be 7 numbers");
  expect_format_error(fields + "WIDTH -3\nPOINTS 1\nDATA ascii\n1 2 3\n",
                      "line 4: WIDTH must be one non-negative integer");
}

TEST(PcdErrors, WidthTimesHeightDiffersFromPoints) {
  expect_format_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 10\nHEIGHT 2\nPOINTS 21\nDATA ascii\n",
                      "WIDTH * HEIGHT = 10 * 2 = 20 differs from POINTS = 21");
}

TEST(PcdErrors, WidthBeyond32Bits) {
  expect_format_error(
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 5000000000\nHEIGHT 1\nPOINTS 5000000000\nDATA binary\n",
      "WIDTH or HEIGHT does not fit in 32 bits");
}

// A header claiming 10^12 points over a few bytes must be rejected before anything is allocated.
TEST(PcdErrors, TrillionPointsWithATinyBody) {
  const std::string head =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000\nHEIGHT 1000000\nPOINTS 1000000000000\nDATA ";
  expect_format_error(head + "binary\n" + std::string(24, '\0'),
                      "truncated binary body: 24 bytes for POINTS = 1000000000000 records of 12 bytes");
  expect_format_error(head + "ascii\n1 2 3\n",
                      "POINTS = 1000000000000 needs at least 6 bytes per point but the ascii body has 6 bytes");
  std::string compressed = head + "binary_compressed\n";
  append_raw<std::uint32_t>(compressed, 4);
  append_raw<std::uint32_t>(compressed, 0xFFFFFFF0u);
  expect_format_error(compressed +
                          "\x03"
                          "abc",
                      "uncompressed size 4294967280 differs from POINTS * point size = 1000000000000 * 12");
}

TEST(PcdErrors, TruncatedBinaryBody) {
  std::string file = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, "binary");
  file += std::string(23, '\x01');
  expect_format_error(file, "truncated binary body: 23 bytes for POINTS = 2 records of 12 bytes");
}

TEST(PcdErrors, TruncatedAsciiBody) {
  expect_format_error(pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, 1, "ascii") + "1.0 2.0 3.0\n\n4.0 5.0 6.0\n",
                      "truncated ascii body: 2 points, POINTS = 3");
}

TEST(PcdErrors, AsciiBodyLongerThanPoints) {
  expect_format_error(kXyzHeader + "1 2 3\n4 5 6\n7 8 9\n", "line 14: more points in the ascii body than POINTS = 2");
}

TEST(PcdErrors, AsciiLineWithTooFewValues) {
  expect_format_error(kXyzHeader + "1.5 2.5 3.5\n4.5 5.5\n", "line 13: 2 values, expected 3 (one per FIELDS element)");
}

TEST(PcdErrors, NonNumericAsciiToken) {
  expect_format_error(kXyzHeader + "1 2 3\n4 five 6\n", "line 13: 'five' is not a number (field 'y')");
  expect_format_error(pcd_header("x y z label", "4 4 4 4", "F F F U", "1 1 1 1", 1, 1, "ascii") + "1 2 3 0.5\n",
                      "line 12: '0.5' is not a 32-bit integer (field 'label')");
}

TEST(PcdErrors, CorruptLzfStream) {
  std::string file = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed");
  const std::string stream = std::string(
      "\x00"
      "a"
      "\x40\x07",
      4);  // reaches 8 bytes back after 1
  append_raw<std::uint32_t>(file, static_cast<std::uint32_t>(stream.size()));
  append_raw<std::uint32_t>(file, 12);
  expect_format_error(file + stream,
                      "corrupt LZF stream: token at byte 2 of 4: back-reference 8 bytes back, only 1 bytes decoded");
}

TEST(PcdErrors, CompressedSizeLargerThanTheFile) {
  std::string file = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed");
  append_raw<std::uint32_t>(file, 1000);
  append_raw<std::uint32_t>(file, 12);
  expect_format_error(file + std::string(13, '\x0B'),
                      "compressed size 1000 is larger than the 13 bytes that follow the size prefix");
}

TEST(PcdErrors, CompressedBodyWithoutItsSizes) {
  expect_format_error(pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, "binary_compressed") + "abc",
                      "binary_compressed body has 3 bytes, less than its 8-byte size prefix");
}

}  // namespace
}  // namespace pose6d::io
