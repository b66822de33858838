#include "pose6d/geometry/depth_projection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/geometry/ray_table.hpp"

namespace pose6d::geometry {

namespace {

void check_size(const DepthImage& depth, const CameraIntrinsics& camera) {
  camera.validate();
  if (depth.empty() || depth.channels != 1) {
    throw InvalidArgument("depth_to_cloud: depth image must be non-empty and single-channel");
  }
  const bool width_known = camera.width > 0;
  const bool height_known = camera.height > 0;
  if ((width_known && camera.width != depth.width) || (height_known && camera.height != depth.height)) {
    throw InvalidArgument("depth_to_cloud: depth image is " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height) + " but the camera is " + std::to_string(camera.width) +
                          "x" + std::to_string(camera.height));
  }
}

// Raw depth values [min, max] that count as valid under the params (0 never does).
struct RawRange {
  std::uint32_t min = 1;
  std::uint32_t max = 65535;
};

RawRange raw_range(const CameraIntrinsics& camera, const DeprojectParams& params) {
  params.validate();
  const double unit = camera.metres_per_unit();
  const double lo = std::max(1.0, std::ceil(params.min_depth_m / unit));
  const double hi = std::isfinite(params.max_depth_m) ? std::floor(params.max_depth_m / unit) : 65535.0;
  return {static_cast<std::uint32_t>(std::min(lo, 65536.0)), static_cast<std::uint32_t>(std::max(0.0, std::min(hi, 65535.0)))};
}

}  // namespace

void DeprojectParams::validate() const {
  require_param(std::isfinite(min_depth_m) && min_depth_m >= 0, "DeprojectParams.min_depth_m", "finite and >= 0",
                min_depth_m);
  require_param(max_depth_m > min_depth_m, "DeprojectParams.max_depth_m", "> min_depth_m (infinity allowed)", max_depth_m);
}

PointCloud depth_to_cloud(const DepthImage& depth, const CameraIntrinsics& camera, const DeprojectParams& params) {
  PointCloud cloud;
  depth_to_cloud(depth, camera, params, cloud);
  return cloud;
}

void depth_to_cloud(const DepthImage& depth, const CameraIntrinsics& camera, const DeprojectParams& params,
                    PointCloud& cloud) {
  check_size(depth, camera);
  const int w = depth.width;
  const int h = depth.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;

  cloud.rgba.clear();
  cloud.nx.clear();
  cloud.ny.clear();
  cloud.nz.clear();
  cloud.label.clear();
  cloud.x.resize(n);
  cloud.y.resize(n);
  cloud.z.resize(n);
  cloud.width = static_cast<std::uint32_t>(w);
  cloud.height = static_cast<std::uint32_t>(h);

  // The pinhole division is the same for every pixel of a column (x) or a row (y): one table,
  // two multiplications per pixel.
  const RayTable rays = make_ray_table(camera, w, h);
  const std::vector<float>& x_per_z = rays.x_per_z;
  const RawRange range = raw_range(camera, params);
  const float scale = static_cast<float>(camera.metres_per_unit());
  const float nan = std::numeric_limits<float>::quiet_NaN();

  for (int v = 0; v < h; ++v) {
    const float y_per_z = rays.y_per_z[static_cast<std::size_t>(v)];
    const std::size_t row = static_cast<std::size_t>(v) * w;
    const std::uint16_t* d = depth.data.data() + row;
    float* xs = cloud.x.data() + row;
    float* ys = cloud.y.data() + row;
    float* zs = cloud.z.data() + row;
    for (int u = 0; u < w; ++u) {
      const std::uint32_t raw = d[u];
      const bool ok = raw >= range.min && raw <= range.max;
      const float z = ok ? static_cast<float>(raw) * scale : nan;
      xs[u] = x_per_z[static_cast<std::size_t>(u)] * z;
      ys[u] = y_per_z * z;
      zs[u] = z;
    }
  }
}

void depth_to_points(const DepthImage& depth, const CameraIntrinsics& camera, const DeprojectParams& params,
                     PointCloud& out, std::vector<std::uint32_t>* pixel_of_point) {
  check_size(depth, camera);
  const int w = depth.width;
  const int h = depth.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  // Size for the worst case, write every pixel at the next free slot and advance only past valid
  // ones: no branch in the loop, one shrink at the end (which keeps the capacity for the next frame).
  out.rgba.clear();
  out.nx.clear();
  out.ny.clear();
  out.nz.clear();
  out.label.clear();
  out.x.resize(n);
  out.y.resize(n);
  out.z.resize(n);
  if (pixel_of_point != nullptr) pixel_of_point->resize(n);

  const RayTable rays = make_ray_table(camera, w, h);
  const std::vector<float>& x_per_z = rays.x_per_z;
  const RawRange range = raw_range(camera, params);
  const float scale = static_cast<float>(camera.metres_per_unit());
  float* xs = out.x.data();
  float* ys = out.y.data();
  float* zs = out.z.data();
  std::uint32_t* pix = pixel_of_point != nullptr ? pixel_of_point->data() : nullptr;
  std::size_t k = 0;
  for (int v = 0; v < h; ++v) {
    const float y_per_z = rays.y_per_z[static_cast<std::size_t>(v)];
    const std::uint16_t* d = depth.data.data() + static_cast<std::size_t>(v) * w;
    for (int u = 0; u < w; ++u) {
      const std::uint32_t raw = d[u];
      const float z = static_cast<float>(raw) * scale;
      xs[k] = x_per_z[static_cast<std::size_t>(u)] * z;
      ys[k] = y_per_z * z;
      zs[k] = z;
      if (pix != nullptr) pix[k] = static_cast<std::uint32_t>(static_cast<std::size_t>(v) * w + u);
      k += (raw >= range.min && raw <= range.max) ? 1u : 0u;
    }
  }
  out.resize(k);
  if (pixel_of_point != nullptr) pixel_of_point->resize(k);
}

PointCloud depth_to_cloud(const DepthImage& depth, const ColorImage& rgb, const CameraIntrinsics& camera,
                          const DeprojectParams& params) {
  if (rgb.channels != 3 || rgb.width != depth.width || rgb.height != depth.height) {
    throw InvalidArgument("depth_to_cloud: colour image is " + std::to_string(rgb.width) + "x" +
                          std::to_string(rgb.height) + "x" + std::to_string(rgb.channels) +
                          " but must be 3-channel and match the depth image's " + std::to_string(depth.width) +
                          "x" + std::to_string(depth.height));
  }
  PointCloud cloud = depth_to_cloud(depth, camera, params);
  cloud.rgba.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint8_t* p = rgb.data.data() + 3 * i;
    cloud.rgba[i] = pack_rgba(p[0], p[1], p[2]);
  }
  return cloud;
}

DepthImage cloud_to_depth(const PointCloud& cloud, const CameraIntrinsics& camera) {
  camera.validate();
  if (camera.width <= 0 || camera.height <= 0) {
    throw InvalidArgument("cloud_to_depth: the camera must state the image width and height");
  }
  DepthImage depth(camera.width, camera.height, 1, 0);
  const double per_metre = 1.0 / camera.metres_per_unit();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i) || cloud.z[i] <= 0.0f) continue;
    const Eigen::Vector2d uv = project(camera, Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]));
    const long u = std::lround(uv.x());
    const long v = std::lround(uv.y());
    if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
    const double raw = std::round(static_cast<double>(cloud.z[i]) * per_metre);
    if (raw < 1.0 || raw > 65535.0) continue;
    std::uint16_t& px = depth.at(static_cast<int>(u), static_cast<int>(v));
    const auto value = static_cast<std::uint16_t>(raw);
    if (px == 0 || value < px) px = value;
  }
  return depth;
}

}  // namespace pose6d::geometry
