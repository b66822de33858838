#include "pose6d/geometry/decimation.hpp"

#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::geometry {

namespace {

void check_step(int step, const char* what) {
  if (step < 1) throw InvalidArgument(std::string(what) + ": step must be >= 1, got " + std::to_string(step));
}

}  // namespace

CameraIntrinsics decimated_camera(const CameraIntrinsics& camera, int step, int width, int height) {
  check_step(step, "decimated_camera");
  camera.validate();
  if (width < 0 || height < 0) {
    throw InvalidArgument("decimated_camera: image size must be >= 0 pixels a side, got " + std::to_string(width) +
                          "x" + std::to_string(height));
  }
  CameraIntrinsics out = camera;
  out.fx = camera.fx / step;
  out.fy = camera.fy / step;
  out.cx = camera.cx / step;
  out.cy = camera.cy / step;
  out.width = (width + step - 1) / step;
  out.height = (height + step - 1) / step;
  return out;
}

void decimate_depth(const DepthImage& depth, const CameraIntrinsics& camera, int step, DepthImage& out_depth,
                    CameraIntrinsics& out_camera) {
  check_step(step, "decimate_depth");
  camera.validate();
  if (depth.empty() || depth.channels != 1) {
    throw InvalidArgument("decimate_depth: depth image must be non-empty and single-channel, got " +
                          std::to_string(depth.width) + "x" + std::to_string(depth.height) + "x" +
                          std::to_string(depth.channels));
  }
  if ((camera.width > 0 && camera.width != depth.width) || (camera.height > 0 && camera.height != depth.height)) {
    throw InvalidArgument("decimate_depth: depth image is " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height) + " but the camera is " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height));
  }
  out_camera = decimated_camera(camera, step, depth.width, depth.height);
  out_depth.width = out_camera.width;
  out_depth.height = out_camera.height;
  out_depth.channels = 1;
  out_depth.data.resize(static_cast<std::size_t>(out_depth.width) * out_depth.height);
  std::size_t k = 0;
  for (int v = 0; v < depth.height; v += step) {
    const std::uint16_t* row = depth.data.data() + static_cast<std::size_t>(v) * depth.width;
    for (int u = 0; u < depth.width; u += step) out_depth.data[k++] = row[u];
  }
}

void decimate_organised(const PointCloud& cloud, int step, PointCloud& out) {
  check_step(step, "decimate_organised");
  const std::size_t size = cloud.size();
  if (cloud.y.size() != size || cloud.z.size() != size || (cloud.has_color() && cloud.rgba.size() != size) ||
      (cloud.has_labels() && cloud.label.size() != size)) {
    throw InvalidArgument("decimate_organised: cloud: x, y, z (and rgba, label when present) must have the same size");
  }
  if (cloud.height <= 1 || static_cast<std::size_t>(cloud.width) * cloud.height != size) {
    throw InvalidArgument("decimate_organised: the cloud must be organised (width x height = size, height > 1), got " +
                          std::to_string(cloud.width) + "x" + std::to_string(cloud.height) + " for " +
                          std::to_string(size) + " points");
  }
  const auto s = static_cast<std::uint32_t>(step);
  const std::uint32_t w = (cloud.width + s - 1) / s, h = (cloud.height + s - 1) / s;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  out.x.resize(n);
  out.y.resize(n);
  out.z.resize(n);
  const bool colour = cloud.has_color(), labels = cloud.has_labels();
  if (colour) {
    out.rgba.resize(n);
  } else {
    out.rgba.clear();
  }
  if (labels) {
    out.label.resize(n);
  } else {
    out.label.clear();
  }
  out.nx.clear();
  out.ny.clear();
  out.nz.clear();
  std::size_t k = 0;
  for (std::uint32_t v = 0; v < cloud.height; v += s) {
    const std::size_t row = static_cast<std::size_t>(v) * cloud.width;
    for (std::uint32_t u = 0; u < cloud.width; u += s, ++k) {
      const std::size_t i = row + u;
      out.x[k] = cloud.x[i];
      out.y[k] = cloud.y[i];
      out.z[k] = cloud.z[i];
      if (colour) out.rgba[k] = cloud.rgba[i];
      if (labels) out.label[k] = cloud.label[i];
    }
  }
  out.width = w;
  out.height = h;
}

}  // namespace pose6d::geometry
