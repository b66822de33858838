#pragma once
// Depth image <-> organised point cloud through the pinhole model (DESIGN.md conventions):
//   x = (u - cx) z / fx,   y = (v - cy) z / fy,   z = value * depth_scale / 1000   (metres)
// and back: u = fx x / z + cx, v = fy y / z + cy.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::geometry {

struct DeprojectParams {
  double min_depth_m = 0.0;                                       // closer measurements become invalid
  double max_depth_m = std::numeric_limits<double>::infinity();  // farther ones too

  // Throws InvalidArgument naming the field: min_depth_m finite and >= 0, max_depth_m > min_depth_m
  // (infinity allowed).
  void validate() const;
};

// One point per pixel (organised, width x height, row-major); pixels with 0 or out of range depth
// are invalid (NaN). Throws InvalidArgument if the camera is invalid or, when the camera states a
// size, the image size differs from it.
PointCloud depth_to_cloud(const DepthImage& depth, const CameraIntrinsics& camera,
                          const DeprojectParams& params = {});
// The same into an existing cloud, reusing its buffers: in a frame loop this avoids a fresh 3.7 MB
// allocation (and its page faults, which cost more than the arithmetic) per 640x480 frame.
// Optional fields of `out` are cleared.
void depth_to_cloud(const DepthImage& depth, const CameraIntrinsics& camera, const DeprojectParams& params,
                    PointCloud& out);
// Only the valid pixels, packed into an unorganised cloud (what Open3D's create_from_depth_image
// returns), in one pass. When `pixel_of_point` is given it receives, per point, its pixel index
// v * width + u, so results can still be drawn back onto the image.
void depth_to_points(const DepthImage& depth, const CameraIntrinsics& camera, const DeprojectParams& params,
                     PointCloud& out, std::vector<std::uint32_t>* pixel_of_point = nullptr);
// The same with colour: rgb must be 3-channel and of the depth image's size (InvalidArgument if not).
// The colour image is assumed registered to the depth image (as BOP and RealSense-aligned frames are).
PointCloud depth_to_cloud(const DepthImage& depth, const ColorImage& rgb, const CameraIntrinsics& camera,
                          const DeprojectParams& params = {});

// Pixel (u, v) with depth z metres -> camera-frame point.
inline Eigen::Vector3d deproject(const CameraIntrinsics& c, double u, double v, double z) {
  return {(u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z};
}
// Camera-frame point -> pixel (u, v); z must be > 0.
inline Eigen::Vector2d project(const CameraIntrinsics& c, const Eigen::Vector3d& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

// Projects the valid points of any cloud (camera frame) into a depth image of the camera's size,
// keeping the nearest point per pixel (a z-buffer); pixel centres are at integer coordinates, so a
// point goes to pixel (round(u), round(v)). Depth is quantised to the camera's depth_scale; points
// behind the camera, outside the image, or too far for 16 bits are dropped. Projecting the cloud
// of depth_to_cloud gives the original image back exactly.
DepthImage cloud_to_depth(const PointCloud& cloud, const CameraIntrinsics& camera);

}  // namespace pose6d::geometry
