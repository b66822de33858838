#include "frame_from_messages.hpp"

#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <cstring>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::ros1 {

namespace {

// The row length the encoding needs, checked against the message's step and data size.
void check_layout(const sensor_msgs::Image& image, std::size_t bytes_per_pixel, const char* what) {
  if (image.width == 0 || image.height == 0) {
    throw InvalidArgument(std::string(what) + ": the image is " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " (empty)");
  }
  if (image.is_bigendian) throw InvalidArgument(std::string(what) + ": big-endian data is not supported");
  const std::size_t row = static_cast<std::size_t>(image.width) * bytes_per_pixel;
  if (image.step < row || image.data.size() < static_cast<std::size_t>(image.step) * image.height) {
    throw InvalidArgument(std::string(what) + ": " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                          " " + image.encoding + " needs a step of at least " + std::to_string(row) +
                          " bytes and step x height bytes of data; got step " + std::to_string(image.step) + " and " +
                          std::to_string(image.data.size()) + " bytes");
  }
}

}  // namespace

CameraIntrinsics camera_from_info(const sensor_msgs::CameraInfo& info) {
  CameraIntrinsics c;
  c.fx = info.K[0];
  c.fy = info.K[4];
  c.cx = info.K[2];
  c.cy = info.K[5];
  c.width = static_cast<int>(info.width);
  c.height = static_cast<int>(info.height);
  c.depth_scale = 1.0;
  if (info.width == 0 || info.height == 0) {
    throw InvalidArgument("camera_info: width and height must be > 0, got " + std::to_string(info.width) + "x" +
                          std::to_string(info.height));
  }
  if (!(std::isfinite(c.fx) && c.fx > 0 && std::isfinite(c.fy) && c.fy > 0)) {
    throw InvalidArgument("camera_info: K[0] (fx) and K[4] (fy) must be finite and > 0 (an uncalibrated camera), got " +
                          std::to_string(c.fx) + " and " + std::to_string(c.fy));
  }
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("camera_info: ") + e.what());
  }
  return c;
}

bool has_zero_distortion(const sensor_msgs::CameraInfo& info) {
  for (double d : info.D)
    if (d != 0.0) return false;
  return true;
}

DepthImage depth_from_image(const sensor_msgs::Image& image) {
  namespace enc = sensor_msgs::image_encodings;
  const bool millimetres = image.encoding == enc::TYPE_16UC1 || image.encoding == enc::MONO16;
  const bool metres = image.encoding == enc::TYPE_32FC1;
  if (!millimetres && !metres) {
    throw InvalidArgument("depth image: encoding '" + image.encoding +
                          "' is not supported (16UC1 in millimetres or 32FC1 in metres)");
  }
  check_layout(image, millimetres ? 2 : 4, "depth image");
  DepthImage depth(static_cast<int>(image.width), static_cast<int>(image.height));
  for (int v = 0; v < depth.height; ++v) {
    const std::uint8_t* row = image.data.data() + static_cast<std::size_t>(v) * image.step;
    std::uint16_t* out = depth.data.data() + static_cast<std::size_t>(v) * depth.width;
    if (millimetres) {
      std::memcpy(out, row, static_cast<std::size_t>(depth.width) * 2);
      continue;
    }
    for (int u = 0; u < depth.width; ++u) {
      float m;
      std::memcpy(&m, row + static_cast<std::size_t>(u) * 4, 4);  // rows need not be aligned
      const float mm = m * 1000.0f;
      out[u] = (std::isfinite(mm) && mm > 0.0f && mm < 65535.5f) ? static_cast<std::uint16_t>(std::lround(mm)) : 0;
    }
  }
  return depth;
}

ColorImage color_from_image(const sensor_msgs::Image& image) {
  namespace enc = sensor_msgs::image_encodings;
  const std::string& e = image.encoding;
  const bool bgr = e == enc::BGR8 || e == enc::BGRA8;
  const std::size_t channels = (e == enc::RGBA8 || e == enc::BGRA8) ? 4 : 3;
  if (e != enc::RGB8 && e != enc::BGR8 && e != enc::RGBA8 && e != enc::BGRA8) {
    throw InvalidArgument("colour image: encoding '" + e + "' is not supported (rgb8, bgr8, rgba8 or bgra8)");
  }
  check_layout(image, channels, "colour image");
  ColorImage color(static_cast<int>(image.width), static_cast<int>(image.height), 3);
  for (int v = 0; v < color.height; ++v) {
    const std::uint8_t* row = image.data.data() + static_cast<std::size_t>(v) * image.step;
    for (int u = 0; u < color.width; ++u) {
      const std::uint8_t* p = row + static_cast<std::size_t>(u) * channels;
      color.at(u, v, 0) = bgr ? p[2] : p[0];
      color.at(u, v, 1) = p[1];
      color.at(u, v, 2) = bgr ? p[0] : p[2];
    }
  }
  return color;
}

}  // namespace pose6d::ros1
