#include "pose6d/geometry/ray_table.hpp"

#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::geometry {

void fill_ray_table(const CameraIntrinsics& camera, int width, int height, RayTable& out) {
  camera.validate();
  if (width < 0 || height < 0) {
    throw InvalidArgument("ray table: image size must be >= 0 pixels a side, got " + std::to_string(width) + "x" +
                          std::to_string(height));
  }
  // The division in double and one rounding to float: the value every caller had computed on its
  // own before, so that moving them here changed no output bit.
  out.x_per_z.resize(static_cast<std::size_t>(width));
  out.y_per_z.resize(static_cast<std::size_t>(height));
  for (int u = 0; u < width; ++u) out.x_per_z[static_cast<std::size_t>(u)] = static_cast<float>((u - camera.cx) / camera.fx);
  for (int v = 0; v < height; ++v) out.y_per_z[static_cast<std::size_t>(v)] = static_cast<float>((v - camera.cy) / camera.fy);
}

RayTable make_ray_table(const CameraIntrinsics& camera, int width, int height) {
  RayTable table;
  fill_ray_table(camera, width, height, table);
  return table;
}

RayTable make_ray_table(const CameraIntrinsics& camera) {
  if (camera.width <= 0 || camera.height <= 0) {
    throw InvalidArgument("ray table: the camera must state the image width and height, got " +
                          std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  return make_ray_table(camera, camera.width, camera.height);
}

}  // namespace pose6d::geometry
