#pragma once
// What every estimator is given: one RGB-D frame, held by value (DESIGN.md "Estimators").
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::estimate {

// Where to look for objects. Empty: the whole frame. Organised inputs only (pixels).
struct Region {
  std::optional<Eigen::Vector4i> roi;  // x, y, w, h in pixels
  std::optional<LabelImage> mask;      // non-zero pixels are searched (the frame's size)
  // A segmentation given by the caller (the frame's size): each non-zero label is one object's
  // pixels. Estimators that segment by themselves use these segments instead.
  std::optional<LabelImage> labels;

  bool empty() const { return !roi && !mask && !labels; }
  // Throws InvalidArgument when the ROI has a negative size or the mask/labels are not
  // width x height single-channel images.
  void validate(int width, int height) const;
  // Whether pixel (u, v) is inside the ROI and the mask (labels do not restrict).
  bool contains(int u, int v) const;
};

struct Frame {
  // The measurements: a depth image (raw units, camera.depth_scale) and/or a point cloud in the
  // camera frame (metres, organised or not). An estimator uses the depth when both are given.
  DepthImage depth;
  PointCloud cloud;
  std::optional<ColorImage> color;  // registered to the depth, the same size
  CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  std::optional<Eigen::Isometry3d> T_world_cam;  // when given, detections also carry T_world_obj
  Region region;
  std::string name;  // where the frame came from (messages name it)

  bool has_depth() const { return !depth.empty(); }
  bool has_cloud() const { return cloud.size() > 0; }
  int width() const { return has_depth() ? depth.width : static_cast<int>(cloud.width); }
  int height() const { return has_depth() ? depth.height : static_cast<int>(cloud.height); }
  bool is_organised() const { return has_depth() || cloud.height > 1; }
  // Throws InvalidArgument naming the frame: neither depth nor cloud, a colour image or region of
  // another size, a region on an unorganised cloud, T_world_cam not a rigid transform.
  void validate() const;
};

}  // namespace pose6d::estimate
