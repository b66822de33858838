#pragma once
// z-range clip ([PointNetGrasp] section 4.1.1: the work range is about 1 m, "so the point cloud can be
// clipped though the value of Z-axis", which removes most of the useless points before anything
// else runs). Also the first pass of a frame: it turns a cloud with NaN = invalid into the list of
// valid points every later stage works on, optionally inside a pixel rectangle of an organised
// cloud (the locator's --roi).
#include <cstdint>
#include <limits>
#include <string>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct ZClipParams {
  // Points are kept when min_z_m <= z <= max_z_m (camera frame, metres). The defaults keep
  // everything in front of the camera; [PointNetGrasp] clips at about 1 m for its table-top work range.
  double min_z_m = 0.0;
  double max_z_m = std::numeric_limits<double>::infinity();
  // Organised clouds only: keep only pixels with roi_u <= u < roi_u + roi_width and
  // roi_v <= v < roi_v + roi_height (clamped to the image). roi_width = 0 or roi_height = 0 = the
  // whole image. Ignored (must stay 0) for unorganised clouds.
  std::uint32_t roi_u = 0;
  std::uint32_t roi_v = 0;
  std::uint32_t roi_width = 0;
  std::uint32_t roi_height = 0;

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless min_z_m and max_z_m are not NaN (either may be infinite) and min_z_m <= max_z_m. Any
  // roi_* is valid here; a roi on an unorganised cloud is an error of clip_z's input.
  void validate() const;
  void validate(const std::string& path) const;
};

struct ZClipResult {
  Indices indices;                // valid points inside the range (and roi), ascending
  Reason reason = Reason::ok;     // nothing_found when no point survived
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// All valid points of `cloud` within the range. Throws InvalidArgument when params.validate() does,
// or a roi is given for an unorganised cloud.
ZClipResult clip_z(const PointCloud& cloud, const ZClipParams& params = {});
// The same into `out`, reusing its buffers (frame loops).
void clip_z(const PointCloud& cloud, const ZClipParams& params, ZClipResult& out);
// Only the given points (indices into `cloud`; invalid ones are dropped too). The roi applies as well.
void clip_z(const PointCloud& cloud, const Indices& indices, const ZClipParams& params, ZClipResult& out);

}  // namespace pose6d::segment
