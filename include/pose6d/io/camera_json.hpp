#pragma once
// Camera intrinsics from JSON: a BOP camera.json ({"fx","fy","cx","cy","width","height",
// "depth_scale"}) or one scene_camera.json entry ({"cam_K": [9], "depth_scale"}; width and height
// then 0 = taken from the image), or a RealSense capture's camera_params.json ({"fx", "fy",
// "x_offset" = cx, "y_offset" = cy, "img_width", "img_height"}, depth in mm). The result is
// validated.
#include <optional>
#include <string>
#include <string_view>

#include "pose6d/core/camera.hpp"

namespace pose6d::io {

CameraIntrinsics read_camera_json(const std::string& path);
// The same for the file's text in memory; `source` names it in error messages.
CameraIntrinsics read_camera_json_from_memory(std::string_view json_text, const std::string& source);
// Either of the above, or, when `image_id` is given, entry `image_id` of a whole BOP
// scene_camera.json (FormatError naming the id when the file has no such entry).
CameraIntrinsics read_camera(const std::string& path, std::optional<int> image_id = std::nullopt);
void write_camera_json(const std::string& path, const CameraIntrinsics& camera);

}  // namespace pose6d::io
