#pragma once
// The pinhole ray through every pixel, as two tables: x/z = (u - cx) / fx per column and
// y/z = (v - cy) / fy per row (DESIGN.md conventions). A pixel's ray is (x_per_z[u], y_per_z[v], 1),
// and a pixel with depth z deprojects to z times that: two multiplications a pixel instead of two
// divisions. Deprojection, the renderer's shading and the sensor model's incidence angles all read
// these same tables, so that they agree to the bit.
#include <vector>

#include "pose6d/core/camera.hpp"

namespace pose6d::geometry {

struct RayTable {
  std::vector<float> x_per_z;  // per column u: (u - cx) / fx, computed in double, rounded once
  std::vector<float> y_per_z;  // per row v: (v - cy) / fy
  int width() const { return static_cast<int>(x_per_z.size()); }
  int height() const { return static_cast<int>(y_per_z.size()); }
};

// The table of a width x height image seen by `camera`, into `out` (its buffers reused). The
// camera's own width and height are not looked at (callers pass the image's). Throws
// InvalidArgument when the camera is invalid (CameraIntrinsics::validate) or a size is negative.
void fill_ray_table(const CameraIntrinsics& camera, int width, int height, RayTable& out);
RayTable make_ray_table(const CameraIntrinsics& camera, int width, int height);
// The same for the camera's own size; InvalidArgument when it does not state one (width or height 0).
RayTable make_ray_table(const CameraIntrinsics& camera);

}  // namespace pose6d::geometry
