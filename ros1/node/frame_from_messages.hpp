#pragma once
// The library's frame from ROS messages: depth image (16UC1 millimetres or 32FC1 metres),
// camera_info and an optional registered colour image. Free functions without ROS state, so that
// the node and its tests convert the same way.
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"

namespace pose6d::ros1 {

// The intrinsics of camera_info: fx = K[0], fy = K[4], cx = K[2], cy = K[5], its width and height,
// depth_scale 1 (the depth this node hands the library is in millimetres, depth_from_image).
// Throws InvalidArgument naming camera_info and the field: a zero size, or focal lengths that are
// not finite and > 0 (an uncalibrated camera sends K = 0). A non-zero distortion is not an error:
// the driver's aligned depth is rectified; the node warns once (pose_node.cpp).
CameraIntrinsics camera_from_info(const sensor_msgs::CameraInfo& info);

// Whether camera_info's distortion coefficients are all zero (or absent).
bool has_zero_distortion(const sensor_msgs::CameraInfo& info);

// The depth in millimetres, the library's DepthImage with depth_scale 1:
//   16UC1 (or mono16): millimetres as they are (the RealSense and Kinect drivers' encoding);
//   32FC1: metres, rounded to the nearest millimetre; NaN, infinite, <= 0 or above 65.535 m is 0
//   (no measurement). A float made as mm / 1000 rounds back to the same mm, so both encodings of
//   one frame give the same poses, bit for bit.
// Throws InvalidArgument naming the depth image: another encoding, big-endian data, a step or data
// size that does not match width x height.
DepthImage depth_from_image(const sensor_msgs::Image& image);

// An 8-bit colour image (rgb8, bgr8, rgba8, bgra8) as the library's R, G, B image. Throws
// InvalidArgument naming the colour image for another encoding or a data size that does not match.
ColorImage color_from_image(const sensor_msgs::Image& image);

}  // namespace pose6d::ros1
