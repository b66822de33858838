#include "pose6d/io/camera_json.hpp"

#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/json_file.hpp"

namespace pose6d::io {

namespace {

int json_size(const nlohmann::json& j, const char* key, const std::string& path) {
  const double v = json_number(j, key, path);
  if (v < 0 || v != std::floor(v) || v > 1e6) {
    throw FormatError(path, std::string("key '") + key + "' must be a non-negative integer, found " + json_excerpt(j.at(key)));
  }
  return static_cast<int>(v);
}

}  // namespace

namespace {

CameraIntrinsics camera_from_json(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object()) throw FormatError(path, "expected a JSON object with camera intrinsics");
  CameraIntrinsics c;
  if (j.contains("cam_K")) {
    // One scene_camera.json entry: K row-major; the image size is not part of it.
    const std::vector<double> K = json_numbers(j, "cam_K", 9, path);
    c.fx = K[0];
    c.cx = K[2];
    c.fy = K[4];
    c.cy = K[5];
    c.width = j.contains("width") ? json_size(j, "width", path) : 0;
    c.height = j.contains("height") ? json_size(j, "height", path) : 0;
  } else if (!j.contains("fx") && !j.empty() && j.begin().value().is_object() && j.begin().value().contains("cam_K")) {
    throw FormatError(path, "this is a whole scene_camera.json (one camera per image id); name the image "
                            "(pose6d: --im-id) or pass a camera.json");
  } else if (j.contains("x_offset") && !j.contains("cx")) {
    // The RealSense capture format of UnseenObjectClustering's demo frames (and of its ROS
    // recorder): the principal point as x_offset / y_offset, the size as img_width / img_height,
    // depth in millimetres (no scale key).
    c.fx = json_number(j, "fx", path);
    c.fy = json_number(j, "fy", path);
    c.cx = json_number(j, "x_offset", path);
    c.cy = json_number(j, "y_offset", path);
    c.width = json_size(j, "img_width", path);
    c.height = json_size(j, "img_height", path);
  } else {
    c.fx = json_number(j, "fx", path);
    c.fy = json_number(j, "fy", path);
    c.cx = json_number(j, "cx", path);
    c.cy = json_number(j, "cy", path);
    c.width = json_size(j, "width", path);
    c.height = json_size(j, "height", path);
  }
  c.depth_scale = j.contains("depth_scale") ? json_number(j, "depth_scale", path) : 1.0;
  try {
    c.validate();
  } catch (const InvalidArgument& e) {
    throw FormatError(path, e.what());
  }
  return c;
}

}  // namespace

CameraIntrinsics read_camera_json(const std::string& path) { return camera_from_json(read_json_file(path), path); }

CameraIntrinsics read_camera_json_from_memory(std::string_view json_text, const std::string& source) {
  return camera_from_json(parse_json(json_text, source), source);
}

CameraIntrinsics read_camera(const std::string& path, std::optional<int> image_id) {
  if (!image_id) return read_camera_json(path);
  const auto cameras = read_scene_camera(path);
  const auto it = cameras.find(*image_id);
  if (it == cameras.end()) {
    throw FormatError(path, "no entry for image id " + std::to_string(*image_id) + " (the file has " +
                                std::to_string(cameras.size()) + " entries)");
  }
  return it->second.camera;
}

void write_camera_json(const std::string& path, const CameraIntrinsics& c) {
  c.validate();
  nlohmann::json j = {{"cx", c.cx}, {"cy", c.cy}, {"depth_scale", c.depth_scale}, {"fx", c.fx},
                      {"fy", c.fy}, {"height", c.height}, {"width", c.width}};
  write_json_file(path, j);
}

}  // namespace pose6d::io
