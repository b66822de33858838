#pragma once
// Types shared by the segment stage (clip -> plane -> remove -> filter -> cluster, DESIGN.md).
//
// Every stage works on a PointCloud (organised, from a depth frame, or unorganised, from a PCD/PLY
// file) plus an optional selection of point indices into it, and returns indices into the same
// cloud. Nothing is copied: an index of an organised cloud is its pixel (v * width + u), so any
// result can be drawn back onto the image. Stages never throw for "nothing there": a result carries
// a Reason and a message. Bad parameters (eps <= 0, a NaN threshold, ...) throw InvalidArgument
// naming the struct and the field: every parameter struct has a validate() member, which the
// stage's functions call first.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace pose6d::segment {

// Point indices into a cloud, ascending unless a function says otherwise.
using Indices = std::vector<std::uint32_t>;

// Why a stage produced nothing useful (ok when it did).
enum class Reason : std::uint8_t {
  ok = 0,
  too_few_points,   // the input had fewer points than the stage needs
  no_plane_found,   // RANSAC found no plane with enough inliers
  nothing_found,    // the stage ran but nothing survived (no cluster, nothing above the plane)
};
const char* to_string(Reason reason);

// A plane n . p + d = 0 with |n| = 1. signed_distance(p) > 0 on the side the normal points to; the
// plane fit orients the normal towards the sensor (the cloud's origin), so objects standing on the
// plane in front of the camera have positive distances.
struct Plane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float d = 0.0f;

  float signed_distance(float x, float y, float z) const {
    return normal.x() * x + normal.y() * y + normal.z() * z + d;
  }
  float signed_distance(const Eigen::Vector3f& p) const { return normal.dot(p) + d; }
  Eigen::Vector4f coefficients() const { return {normal.x(), normal.y(), normal.z(), d}; }
};

}  // namespace pose6d::segment
