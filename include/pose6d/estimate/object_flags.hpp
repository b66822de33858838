#pragma once
// Whether a located object is seen whole: `truncated` (cut by the image or the search region, so
// its box is a lower bound) and `occluded` (something in front of it along its silhouette). Both
// are judged on the full-resolution pixel grid from the object's own pixels, the way BOP's
// calc_gt_info judges visibility ([BOP] visib_fract): a silhouette pixel is hidden where the first
// measured surface next to it is nearer to the sensor than the object by more than a tolerance.
//
// Missing depth next to an object is not an occluder: a stereo camera (the D435) leaves a band
// without depth beside every silhouette on one side of its baseline, where the background is seen
// by one imager only, so counting it as hidden flagged most objects of real frames. Such pixels are
// "unknown" (ObjectFlags::unknown_pixels); the probe looks past the band for the first measured
// surface, so that an occluder whose own shadow falls on the object still counts.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "pose6d/estimate/frame.hpp"
#include "pose6d/segment/plane.hpp"

namespace pose6d::estimate {

struct ObjectFlagParams {
  // An object pixel this close to the image border (pixels: 1 = the first and last row and
  // column), or with a 4-neighbour outside the ROI / mask, marks the object truncated.
  int border_margin_px = 1;
  // From each silhouette pixel, up to this many pixels are looked at outwards (along each side
  // where the neighbour is not the object's) for the first valid depth: the object's own edge
  // pixels are often invalid or flying, and an occluder 10 cm in front of an object 0.9 m away
  // casts a D435 shadow of about 4 px on it (617 px x 50 mm x (1/0.8 - 1/0.9) m^-1), so the very next
  // pixel is not enough; a wider band (a far background) stays unknown.
  int probe_px = 8;
  // That first valid pixel hides the object when it is nearer to the sensor by more than this
  // (metres, along z): calc_gt_info's delta of 15 mm, which D435 noise at 1 m stays within.
  double occluder_margin_m = 0.015;
  // No valid depth within probe_px also hides the object (the surface may continue there unseen).
  // Off: such pixels are unknown, not hidden (the stereo shadow of the header comment).
  bool missing_depth_hides = false;
  // Occluded when at least this many silhouette pixels, and this fraction of them, are hidden (a
  // few noisy edge pixels are not an occluder).
  std::size_t min_hidden_pixels = 10;
  double min_hidden_fraction = 0.1;

  // Throws InvalidArgument naming the field unless border_margin_px >= 0, probe_px >= 1,
  // occluder_margin_m finite and > 0 and min_hidden_fraction in [0, 1].
  void validate() const;
  void validate(const std::string& path) const;
};

struct ObjectFlags {
  bool truncated = false;
  bool occluded = false;
  std::size_t silhouette_pixels = 0;  // object pixels with a 4-neighbour that is not the object's
  std::size_t hidden_pixels = 0;      // of those, hidden by a nearer surface (or, with missing_depth_hides, no depth)
  std::size_t unknown_pixels = 0;     // of those, with no valid depth within probe_px on a side, none hidden
};

// The frame's full-resolution points as the flags need them: false where pixel (u, v) has no valid
// measurement, otherwise true with its camera-frame point (metres) in p.
using PointAt = std::function<bool(std::uint32_t u, std::uint32_t v, Eigen::Vector3f& p)>;

// Flags of every object of one frame. `objects`: each object's pixels (v * width + u) at full
// resolution; `region`: the ROI / mask searched (labels ignored); `plane`: the support, whose
// pixels (within plane_distance_m) never hide an object (the table in front of an object's foot is
// nearer, but no occluder). Throws InvalidArgument when params.validate() does or a pixel is
// outside the image.
std::vector<ObjectFlags> object_flags(const std::vector<const std::vector<std::uint32_t>*>& objects,
                                      std::uint32_t width, std::uint32_t height, const PointAt& point,
                                      const segment::Plane& plane, double plane_distance_m, const Region& region,
                                      const ObjectFlagParams& params);

}  // namespace pose6d::estimate
