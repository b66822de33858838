#include "pose6d/io/image_io.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pose6d/core/error.hpp"

namespace pose6d::io {

namespace {

std::string read_bytes(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw IoError(path, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open for reading");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw IoError(path, "read error");
  return bytes.str();
}

// ---------------------------------------------------------------------------------------------
// The image size from the file's header, read here before OpenCV allocates anything for it.

std::uint64_t load_be(std::string_view b, std::size_t pos, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(b[pos + i]);
  return v;
}

std::uint64_t load_le(std::string_view b, std::size_t pos, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = n; i-- > 0;) v = (v << 8) | static_cast<unsigned char>(b[pos + i]);
  return v;
}

struct HeaderSize {
  const char* format = "";
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};

bool starts_with(std::string_view bytes, std::string_view magic) { return bytes.substr(0, magic.size()) == magic; }

// PNG: the 8-byte signature, then the IHDR chunk (length 13, "IHDR", width, height, bit depth,
// colour type, ...), which the specification requires to come first. Besides the pixel cap, the
// size is checked against the file: deflate expands by at most 1032 times (zlib's documented limit),
// so the pixels' bytes cannot exceed 1032 times the file's.
HeaderSize png_size(std::string_view b, const std::string& source) {
  if (b.size() < 26 || b.substr(12, 4) != "IHDR") throw FormatError(source, "PNG file without an IHDR header chunk");
  HeaderSize size{"PNG", load_be(b, 16, 4), load_be(b, 20, 4)};
  const std::uint64_t bit_depth = static_cast<unsigned char>(b[24]);
  const int colour_type = static_cast<unsigned char>(b[25]);
  const std::uint64_t channels = colour_type == 2 ? 3 : colour_type == 4 ? 2 : colour_type == 6 ? 4 : 1;
  if (size.width != 0 && size.height != 0 && size.width * size.height <= kMaxImagePixels) {
    const std::uint64_t row_bytes = (size.width * bit_depth * channels + 7) / 8;
    const std::uint64_t pixel_bytes = row_bytes * size.height;
    constexpr std::uint64_t kMaxDeflateRatio = 1032;
    if (pixel_bytes / kMaxDeflateRatio > b.size()) {
      throw FormatError(source, "PNG header claims " + std::to_string(size.width) + " x " +
                                    std::to_string(size.height) + " pixels of " + std::to_string(bit_depth * channels) +
                                    " bits (" + std::to_string(pixel_bytes) + " bytes), more than the file's " +
                                    std::to_string(b.size()) + " bytes can hold (deflate expands at most 1032 times)");
    }
  }
  return size;
}

// JPEG: markers up to the first start-of-frame (SOF0-SOF15 but DHT C4, JPG C8, DAC CC), whose
// segment holds precision, height and width.
HeaderSize jpeg_size(std::string_view b, const std::string& source) {
  std::size_t pos = 2;
  while (true) {
    while (pos < b.size() && static_cast<unsigned char>(b[pos]) == 0xFF) ++pos;  // fill bytes
    if (pos >= b.size()) break;
    const int marker = static_cast<unsigned char>(b[pos++]);
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) {
      throw FormatError(source, "JPEG file has no frame header (SOF) before its image data");
    }
    if (pos + 2 > b.size()) break;
    const std::size_t length = static_cast<std::size_t>(load_be(b, pos, 2));
    if (length < 2) throw FormatError(source, "JPEG marker segment of length " + std::to_string(length) + " (< 2)");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (length < 7 || pos + 7 > b.size()) break;
      return {"JPEG", load_be(b, pos + 5, 2), load_be(b, pos + 3, 2)};
    }
    pos += length;
  }
  throw FormatError(source, "JPEG file ends before its frame header (SOF)");
}

// TIFF (classic and BigTIFF, either byte order): ImageWidth (tag 256) and ImageLength (257) of the
// first image file directory, the image OpenCV reads.
HeaderSize tiff_size(std::string_view b, const std::string& source) {
  const bool le = b[0] == 'I';
  const auto load = [&](std::size_t pos, std::size_t n) { return le ? load_le(b, pos, n) : load_be(b, pos, n); };
  const bool big = load(2, 2) == 43;
  if (big && (b.size() < 16 || load(4, 2) != 8)) throw FormatError(source, "BigTIFF header is truncated or malformed");
  const std::uint64_t ifd = big ? load(8, 8) : load(4, 4);
  const std::size_t count_bytes = big ? 8 : 2;
  const std::size_t entry_bytes = big ? 20 : 12;
  if (ifd > b.size() || b.size() - ifd < count_bytes) {
    throw FormatError(source, "TIFF's first image directory at byte " + std::to_string(ifd) + " lies beyond the file's " +
                                  std::to_string(b.size()) + " bytes");
  }
  const std::uint64_t entries = load(static_cast<std::size_t>(ifd), count_bytes);
  const std::size_t first = static_cast<std::size_t>(ifd) + count_bytes;
  if (entries > (b.size() - first) / entry_bytes) {
    throw FormatError(source, "TIFF's first image directory claims " + std::to_string(entries) +
                                  " entries, more than the file holds");
  }
  HeaderSize size{"TIFF", 0, 0};
  bool have_width = false;
  bool have_height = false;
  for (std::uint64_t i = 0; i < entries; ++i) {
    const std::size_t e = first + static_cast<std::size_t>(i) * entry_bytes;
    const std::uint64_t tag = load(e, 2);
    if (tag != 256 && tag != 257) continue;
    const std::uint64_t type = load(e + 2, 2);
    const std::size_t value = e + (big ? 12 : 8);
    std::uint64_t v = 0;
    if (type == 3) {
      v = load(value, 2);  // SHORT
    } else if (type == 4) {
      v = load(value, 4);  // LONG
    } else if (type == 16 && big) {
      v = load(value, 8);  // LONG8
    } else {
      throw FormatError(source, "TIFF tag " + std::to_string(tag) + " (image size) has type " + std::to_string(type) +
                                    ", expected SHORT or LONG");
    }
    (tag == 256 ? size.width : size.height) = v;
    (tag == 256 ? have_width : have_height) = true;
  }
  if (!have_width || !have_height) {
    throw FormatError(source, "TIFF's first image directory has no ImageWidth or ImageLength tag");
  }
  return size;
}

void check_header_size(std::string_view bytes, const std::string& source) {
  HeaderSize size;
  if (starts_with(bytes, "\x89PNG\r\n\x1a\n")) {
    size = png_size(bytes, source);
  } else if (starts_with(bytes, "\xFF\xD8\xFF")) {
    size = jpeg_size(bytes, source);
  } else if (bytes.size() >= 8 && (starts_with(bytes, std::string_view("II*\0", 4)) ||
                                   starts_with(bytes, std::string_view("MM\0*", 4)) ||
                                   starts_with(bytes, std::string_view("II+\0", 4)) ||
                                   starts_with(bytes, std::string_view("MM\0+", 4)))) {
    size = tiff_size(bytes, source);
  } else if (bytes.empty()) {
    throw FormatError(source, "empty file, not a PNG, JPEG or TIFF image");
  } else {
    std::string start;
    for (std::size_t i = 0; i < std::min<std::size_t>(bytes.size(), 4); ++i) {
      static const char* hex = "0123456789abcdef";
      const auto c = static_cast<unsigned char>(bytes[i]);
      start += std::string(i > 0 ? " " : "") + hex[c >> 4] + hex[c & 15];
    }
    throw FormatError(source, "not a PNG, JPEG or TIFF image (the file starts with bytes " + start + ")");
  }
  const std::string claim = std::string(size.format) + " header claims " + std::to_string(size.width) + " x " +
                            std::to_string(size.height) + " pixels";
  if (size.width == 0 || size.height == 0) throw FormatError(source, claim + " (an empty image)");
  // Both are below 2^32 (PNG and classic TIFF store 32 bits, JPEG 16); BigTIFF's 64-bit ones are
  // compared one by one first so that the product cannot wrap.
  if (size.width > kMaxImagePixels || size.height > kMaxImagePixels ||
      size.width * size.height > kMaxImagePixels) {
    throw FormatError(source, claim + ", more than the " + std::to_string(kMaxImagePixels) +
                                  " pixels pose6d reads (kMaxImagePixels)");
  }
}

// OpenCV returns an empty Mat for "undecodable"; the size was checked above, so that what it
// allocates is bounded.
cv::Mat decode_checked(std::string_view bytes, const std::string& source, int flags) {
  check_header_size(bytes, source);
  if (bytes.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw FormatError(source, "image file of " + std::to_string(bytes.size()) + " bytes is larger than OpenCV decodes");
  }
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    throw FormatError(source, std::string("cannot decode image: ") + e.what());
  }
  if (image.empty()) throw FormatError(source, "cannot decode image (corrupt or truncated PNG/JPEG/TIFF)");
  return image;
}

std::string describe(const cv::Mat& m) {
  const int depth = m.depth();
  const char* type = depth == CV_8U ? "8-bit" : depth == CV_16U ? "16-bit" : depth == CV_32F ? "32-bit float" : "other-type";
  return std::string(type) + " with " + std::to_string(m.channels()) + " channel(s)";
}

void imwrite_checked(const std::string& path, const cv::Mat& m) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception& e) {
    throw IoError(path, std::string("cannot write image: ") + e.what());
  }
  if (!ok) throw IoError(path, "cannot write image");
}

}  // namespace

DepthImage read_depth(const std::string& path) { return read_depth_from_memory(read_bytes(path), path); }

ColorImage read_color(const std::string& path) { return read_color_from_memory(read_bytes(path), path); }

DepthImage read_depth_from_memory(std::string_view bytes, const std::string& path) {
  const cv::Mat m = decode_checked(bytes, path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (m.depth() != CV_16U || m.channels() != 1) {
    throw FormatError(path, "depth must be a single-channel 16-bit image, found " + describe(m));
  }
  DepthImage depth(m.cols, m.rows, 1);
  for (int v = 0; v < m.rows; ++v) {
    const auto* row = m.ptr<std::uint16_t>(v);
    std::copy(row, row + m.cols, depth.data.begin() + static_cast<std::ptrdiff_t>(v) * m.cols);
  }
  return depth;
}

ColorImage read_color_from_memory(std::string_view bytes, const std::string& path) {
  cv::Mat m = decode_checked(bytes, path, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U || m.channels() != 3) {
    throw FormatError(path, "colour must be an 8- or 16-bit image, found " + describe(m));
  }
  cv::Mat rgb;
  cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
  ColorImage image(rgb.cols, rgb.rows, 3);
  for (int v = 0; v < rgb.rows; ++v) {
    const auto* row = rgb.ptr<std::uint8_t>(v);
    std::copy(row, row + 3 * rgb.cols, image.data.begin() + static_cast<std::ptrdiff_t>(v) * 3 * rgb.cols);
  }
  return image;
}

void write_png16(const std::string& path, const Image<std::uint16_t>& image) {
  if (image.channels != 1 || image.empty()) throw InvalidArgument("write_png16: " + path + ": need a non-empty 1-channel image");
  const cv::Mat m(image.height, image.width, CV_16UC1, const_cast<std::uint16_t*>(image.data.data()));
  imwrite_checked(path, m);
}

void write_color(const std::string& path, const ColorImage& image) {
  if (image.channels != 3 || image.empty()) throw InvalidArgument("write_color: " + path + ": need a non-empty 3-channel image");
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  imwrite_checked(path, bgr);
}

void write_mask_png(const std::string& path, const Image<std::uint8_t>& mask) {
  if (mask.channels != 1 || mask.empty() ||
      mask.data.size() != static_cast<std::size_t>(mask.width) * static_cast<std::size_t>(mask.height)) {
    throw InvalidArgument("write_mask_png: " + path + ": need a non-empty 1-channel image");
  }
  const cv::Mat m(mask.height, mask.width, CV_8UC1, const_cast<std::uint8_t*>(mask.data.data()));
  // Run-length strategy and no compression level: OpenCV 4.6's PNG encoder then also sets zlib's
  // fastest level and the Sub row filter only. Naming a level (IMWRITE_PNG_COMPRESSION 1) leaves
  // libpng's adaptive choice among all five filters per row: 3.4 times the encoding time on
  // bench_mask_png's 640x480 mask (2.6 ms against 0.76 ms) and a larger file (2.6 kB, 2.1 kB).
  // Encoded in memory and written here, because cv::imwrite reports a missing folder or a full disk
  // only as "false"; this way each is an IoError that says which.
  std::vector<std::uint8_t> png;
  try {
    cv::imencode(".png", m, png, {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_RLE});
  } catch (const cv::Exception& e) {
    throw IoError(path, std::string("cannot encode PNG: ") + e.what());
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open for writing");
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) throw IoError(path, "write error");
}

}  // namespace pose6d::io
