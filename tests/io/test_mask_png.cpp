// The 8-bit mask PNG writer, checked by decoding its files with OpenCV (through io::read_color) and
// with the PNG header read byte by byte (8-bit greyscale, not RGB or 16-bit).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/io/image_io.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::io;
using pose6d::test::expect_error;
using pose6d::test::TempDir;

namespace {

void expect_round_trip(const Image<std::uint8_t>& mask, const std::string& path) {
  write_mask_png(path, mask);
  const ColorImage back = io::read_color(path);  // OpenCV expands greyscale to three channels
  ASSERT_EQ(back.width, mask.width);
  ASSERT_EQ(back.height, mask.height);
  int wrong = 0;
  for (int v = 0; v < mask.height; ++v) {
    for (int u = 0; u < mask.width; ++u) {
      for (int c = 0; c < 3; ++c) wrong += back.at(u, v, c) != mask.at(u, v) ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, 0) << path;
  // IHDR (PNG specification, ISO/IEC 15948 section 11.2.2): bytes 24 and 25 of the file are the bit
  // depth and the colour type; 8 and 0 = 8-bit greyscale, what BOP's mask readers expect.
  const std::string bytes = pose6d::test::read_text(path);
  ASSERT_GT(bytes.size(), 26u);
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(static_cast<int>(static_cast<unsigned char>(bytes[24])), 8) << path;
  EXPECT_EQ(static_cast<int>(static_cast<unsigned char>(bytes[25])), 0) << path;
}

}  // namespace

TEST(MaskPng, DecodesToTheSameMaskWithAnyDecoder) {
  TempDir dir;
  // Blobs and stripes, repeated rows, runs longer than 258 bytes, isolated pixels.
  Image<std::uint8_t> mask(641, 480, 1, 0);
  for (int v = 0; v < mask.height; ++v) {
    for (int u = 0; u < mask.width; ++u) {
      const bool disc = std::hypot(u - 300.0, v - 200.0) < 120.0;
      const bool stripe = v > 400 && (u / 7) % 2 == 0;
      const bool dot = (u * 31 + v * 17) % 997 == 0;
      mask.at(u, v) = disc || stripe || dot ? 255 : 0;
    }
  }
  expect_round_trip(mask, dir.file("blobs.png"));
  // Any 8-bit values, not only 0 / 255.
  Image<std::uint8_t> ramp(300, 3, 1, 0);
  for (int u = 0; u < ramp.width; ++u) {
    for (int v = 0; v < 3; ++v) ramp.at(u, v) = static_cast<std::uint8_t>((u * 7 + v * 50) % 256);
  }
  expect_round_trip(ramp, dir.file("ramp.png"));
  expect_round_trip(Image<std::uint8_t>(1, 1, 1, 255), dir.file("one.png"));
  expect_round_trip(Image<std::uint8_t>(640, 480, 1, 0), dir.file("empty.png"));
  // Small: a 640x480 mask in a few kB, not the 300 kB of its pixels (zlib's run-length strategy
  // codes a row of one value in a handful of bytes).
  EXPECT_LT(std::filesystem::file_size(dir.file("blobs.png")), 30000u);
  EXPECT_LT(std::filesystem::file_size(dir.file("empty.png")), 5000u);
}

TEST(MaskPng, SameMaskSameBytes) {
  TempDir dir;
  Image<std::uint8_t> mask(64, 48, 1, 0);
  for (int i = 0; i < 500; ++i) mask.data[static_cast<std::size_t>(i * 37 % 3072)] = 255;
  write_mask_png(dir.file("a.png"), mask);
  write_mask_png(dir.file("b.png"), mask);
  EXPECT_EQ(pose6d::test::read_text(dir.file("a.png")), pose6d::test::read_text(dir.file("b.png")));
}

TEST(MaskPng, BadInput) {
  TempDir dir;
  expect_error<InvalidArgument>([&] { write_mask_png(dir.file("x.png"), Image<std::uint8_t>()); }, {"x.png", "1-channel"});
  expect_error<InvalidArgument>([&] { write_mask_png(dir.file("x.png"), Image<std::uint8_t>(4, 4, 3, 0)); }, {"1-channel"});
  expect_error<IoError>([&] { write_mask_png(dir.file("no/such/folder/x.png"), Image<std::uint8_t>(4, 4, 1, 0)); },
                        {"cannot open"});
}
