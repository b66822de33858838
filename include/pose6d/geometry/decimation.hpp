#pragma once
// Decimation: every step-th pixel of each row and column (u = 0, step, 2 step, ...), for the stages
// that need far fewer points than a frame has (plane and cluster search). Pixel u' of the decimated
// image is pixel step u' of the full one, whose ray (step u' - cx) / fx equals (u' - cx / step) /
// (fx / step): the decimated pixels are what a camera with the focal lengths and principal point
// divided by step sees, so decimated depth deprojects with that camera to the full frame's points.
#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::geometry {

// The camera of every step-th pixel of a width x height image: fx, fy, cx, cy divided by step,
// size ceil(width / step) x ceil(height / step), same depth scale. Throws InvalidArgument when the
// camera is invalid, step < 1, or width or height < 0.
CameraIntrinsics decimated_camera(const CameraIntrinsics& camera, int step, int width, int height);

// Every step-th pixel of `depth` into `out_depth` (its buffer reused), ceil(width / step) x
// ceil(height / step), and the camera that image amounts to into `out_camera` (decimated_camera for
// the depth image's size). Throws InvalidArgument when step < 1, the depth image is empty or not
// single-channel, the camera is invalid, or the camera states a size other than the image's.
// Deprojecting out_depth with out_camera gives the full deprojection's every step-th point (to the
// bit for power-of-two steps, whose divisions are exact; otherwise the ray's double-precision value
// may differ in its last bit, which changes its float rounding about once in 10^9 pixels).
void decimate_depth(const DepthImage& depth, const CameraIntrinsics& camera, int step, DepthImage& out_depth,
                    CameraIntrinsics& out_camera);

// Every step-th point of an organised cloud in both directions, still organised
// (ceil(width / step) x ceil(height / step)), into `out` (its buffers reused). Points carry x, y, z
// and, when present, rgba and label (normals are dropped: recompute them at the new resolution).
// Throws InvalidArgument when step < 1 or the cloud is not organised (width x height = size,
// height > 1).
void decimate_organised(const PointCloud& cloud, int step, PointCloud& out);

}  // namespace pose6d::geometry
