#pragma once
// What every estimator returns: detections with their poses, and why there are none.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pose6d/estimate/world_frame.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::estimate {

struct Detection {
  int obj_id = 0;  // the model database's object id; 0 = an unidentified box (the plane locator)
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  // T_world_cam * T_cam_obj: in the frame's T_world_cam, or else in the world frame of the support
  // plane (EstimateResult::world_frame) for methods that find one.
  std::optional<Eigen::Isometry3d> T_world_obj;
  double score = 0;  // in [0, 1], higher is more certain (comparable within one method)
  // The object's box along its own x, y, z axes, metres (for the plane locator: length, width,
  // height; for a model: its bounding box).
  Eigen::Vector3d extents_m = Eigen::Vector3d::Zero();
  // Methods that classify (the learn stage's "pointnet", `locate --classify`): the class's name and
  // its probability in [0, 1]; an empty name when the object was not classified, with the reason
  // (e.g. fewer points than the network takes) in `class_note`.
  std::string class_name;
  double class_probability = 0;
  std::string class_note;
  std::size_t point_count = 0;           // the measured points the pose rests on
  std::vector<std::uint32_t> pixels;     // their indices (pixels v * width + u for organised frames)
  std::optional<Eigen::Matrix<double, 6, 6>> covariance;  // of (rotation vector, translation), when known
  // Seen only in part (organised frames; false when the method cannot tell): `truncated`, its pixels
  // touch the image border or the search region's (ROI / mask) border, so extents_m is a lower bound;
  // `occluded`, along its silhouette a nearer surface (something in front) or missing depth hides it.
  bool truncated = false;
  bool occluded = false;
  // Objects that hold smaller ones (the plane locator: containers.hpp): the detections this one
  // holds, and the one that holds it (indices into EstimateResult::detections).
  std::vector<std::size_t> contents;
  std::optional<std::size_t> held_by;
};

// Milliseconds per named stage, in the order they ran.
struct Timings {
  std::vector<std::pair<std::string, double>> stages;
  double total_ms = 0;
  double stage_ms(const std::string& name) const;  // 0 when the stage did not run
};

struct SupportPlane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // camera frame, towards the camera
  float d = 0;                                        // n . p + d = 0, metres
  std::vector<std::uint32_t> pixels;                  // its points (full resolution)
};

// Every plane a method found in the frame, the support among them.
struct FramePlane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // camera frame, towards the camera
  float d = 0;                                        // metres
  std::size_t inliers = 0;   // its points where it was found (the locator: on the decimated grid)
  std::size_t standing = 0;  // object-like points inside its extent (the supporting choice's score)
  bool support = false;      // the plane `plane` is
};

struct EstimateResult {
  segment::Reason reason = segment::Reason::ok;  // why there is no detection (too_few_points, ...)
  std::string message;
  std::vector<Detection> detections;  // best first
  std::optional<SupportPlane> plane;  // methods that find the support plane report it
  std::vector<FramePlane> planes;     // and may report every plane they found
  // Methods that find the support plane, when the frame has no T_world_cam: the world frame that
  // plane defines, with the camera's height, pitch and roll (world_frame.hpp).
  std::optional<CameraOnPlane> world_frame;
  Timings timings;
  bool ok() const { return reason == segment::Reason::ok; }
};

}  // namespace pose6d::estimate
