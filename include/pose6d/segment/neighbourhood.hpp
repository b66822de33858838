#pragma once
// How the segment stage finds a point's neighbours (DESIGN.md, performance habits: "work on the
// organised depth image where it helps").
//
// Organised cloud (height > 1, width x height = size): the neighbours of the point at pixel (u, v)
// are searched in the pixel window around it, and within the window the 3D distance decides. No
// index is built and the cost per point is bounded by the window. The radius filter sizes the
// window to the ball: a ball of radius r at depth z spans about r * f / z pixels (f the focal length
// in pixels), so its half-size is min(ceil(r * f / z), max_window_px); DBSCAN uses the whole
// max_window_px window (a symmetric neighbourhood). Where the window is smaller than the ball (large
// radius, near points) the search is local to the image, which is also what keeps surfaces apart
// that only come close in 3D across an occlusion gap.
//
// Unorganised cloud: a uniform hash grid with cells of the search radius; the 27 cells around a
// point hold every neighbour within the radius (exact, O(1) per cell).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct NeighbourhoodParams {
  // Organised clouds: the cap on the search window's half-size, pixels, in [1, 15] (2 = at most
  // 5 x 5 pixels).
  int max_window_px = 2;
  // Organised clouds: the focal length in pixels that converts metric radii to pixels; 0 = estimate
  // it from the cloud itself (estimate_focal_px).
  double focal_px = 0.0;
  // false: treat an organised cloud as unorganised (3D hash grid), e.g. to compare both paths.
  bool use_organisation = true;

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless max_window_px is in [1, 15] and focal_px is finite and >= 0. `path` is the name the
  // message gives this struct: a parent passes its own field path ("DbscanParams.neighbourhood").
  void validate() const;
  void validate(const std::string& path) const;
};

// The focal length (pixels) of an organised cloud from a depth camera, from its own points: for a
// pinhole camera x / z = (u - cx) / fx and y / z = (v - cy) / fy, fitted by least squares on up to a
// few thousand valid points; returns the mean of fx and fy. Returns 0 when the cloud is not
// organised or has too few valid points (fewer than 16, or all in one column and one row).
double estimate_focal_px(const PointCloud& cloud);

// An unorganised cloud seen from one viewpoint (a depth camera's cloud with its NaNs removed, as
// mOSD's test43) gets its image back by projecting it through a virtual pinhole camera at the
// origin looking along +z: the surface operations that need a pixel grid (split_surface_breaks)
// then run on it.
struct ProjectionParams {
  // Focal length of the virtual camera, pixels; 0 = from the cloud: pixel_density / (the median
  // angular spacing of nearest neighbours in x/z, y/z), so the grid matches the sensor's.
  double focal_px = 0.0;
  // 1 recovers a depth camera's own grid (its points lie on one, the spacing is exact). Below 1 the
  // virtual pixels are larger than the points' spacing, so that a pixel is rarely empty inside a
  // surface of an irregular cloud (holes break the grid's adjacency); several points then share a
  // pixel and the nearest is shown.
  double pixel_density = 1.0;
  // The virtual image is kept below this many pixels (the focal length is reduced to fit).
  std::size_t max_pixels = std::size_t{1} << 22;

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless focal_px is finite and >= 0, pixel_density is finite and > 0, and max_pixels >= 16.
  void validate() const;
  void validate(const std::string& path) const;
};

struct OrganisedProjection {
  PointCloud cloud;                     // organised; per pixel the nearest of its points, NaN if none
  std::vector<std::uint32_t> source;    // per pixel: position (into the input indices) shown, or kNone
  std::vector<std::uint32_t> pixel_of;  // per input position: its pixel, or kNone (invalid, z <= 0)
  double focal_px = 0.0, cx = 0.0, cy = 0.0;  // u = focal x / z + cx, v = focal y / z + cy
  Reason reason = Reason::ok;  // too_few_points: fewer than 3 points in front of the camera
  std::string message;
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  bool ok() const { return reason == Reason::ok; }
};

// Projects the given points of `cloud` (points with z <= 0 or invalid get no pixel). Throws
// InvalidArgument when params.validate() does or an index is out of range.
void organise_by_projection(const PointCloud& cloud, const Indices& indices, const ProjectionParams& params,
                            OrganisedProjection& out);

}  // namespace pose6d::segment
