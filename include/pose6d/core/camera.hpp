#pragma once
// Pinhole camera intrinsics, OpenCV frame (x right, y down, z forward).
#include <Eigen/Core>

namespace pose6d {

struct CameraIntrinsics {
  // Defaults: Intel RealSense D435 at 640x480 as given in [PlaneIso] (section 2, "intrinsic
  // parameters for the RealSense D435").
  double fx = 617.3;         // focal length along x, pixels
  double fy = 617.3;         // focal length along y, pixels
  double cx = 323.0;         // principal point x, pixels
  double cy = 237.1;         // principal point y, pixels
  int width = 640;           // image width, pixels; 0 = unknown (taken from the image)
  int height = 480;          // image height, pixels; 0 = unknown
  double depth_scale = 1.0;  // millimetres per depth unit (BOP convention; TUM's 1/5000 m is 0.2)

  static CameraIntrinsics realsense_d435() { return CameraIntrinsics{}; }

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
    return k;
  }
  // Metres per raw depth unit.
  double metres_per_unit() const { return depth_scale * 1e-3; }

  // Throws InvalidArgument naming the first bad field: focal lengths and depth scale must be
  // finite and > 0, the principal point finite, width and height >= 0.
  void validate() const;
};

}  // namespace pose6d
