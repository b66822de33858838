#pragma once
// The 2D part of the plane locator ([PlaneIso] section 2.4): an object's points projected onto the
// support plane, and the rectangle that is its footprint there.
//
// - find_segment: [PlaneIso] Alg. 2, the window of at most a given length holding the most values.
// - fit_footprint_with_size: [PlaneIso]'s rotation sweep: turn the projected points about the plane
//   normal in steps, and at each angle find the segment of the object's length along x and of its
//   width along y; the angle whose two segments hold the most points is the yaw, the centre of
//   the segments the position. A finer sweep around the best step refines it. Its resolution is
//   set by the edge noise: about noise / width radians (1 degree for 2 mm on a 12 cm side); over
//   many yaws the median error is about 0.3-0.45 of that, the worst 2.5 times (test_footprint).
// - fit_footprint_min_area: without an approximate size, the minimum-area rectangle around the
//   points (convex hull + rotating calipers), its extents measured.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace pose6d::estimate {

struct Segment {
  float begin = 0.0f;       // smallest value in the window
  float end = 0.0f;         // largest value in the window (end - begin <= max_length)
  std::size_t count = 0;    // values inside [begin, end]
};

// [PlaneIso] Alg. 2. Sorts `values` in place (O(n log n)), then one two-pointer pass (O(n)).
// Ties are broken towards the window whose centre is nearest the median, so that a symmetric
// spread of points gives the central window. An empty input gives count 0.
Segment find_segment(std::vector<float>& values, float max_length);

// A rectangle on the plane: centre, yaw of its x axis (radians, in [0, pi): a rectangle is the
// same after a half turn), extents along its own x and y.
struct Footprint {
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  float yaw = 0.0f;
  float length = 0.0f;  // along the rectangle's x axis (the longer side for the min-area fit)
  float width = 0.0f;   // along its y axis
  std::size_t support = 0;  // points inside the rectangle
};

struct YawSweepParams {
  float coarse_step_rad = 0.0174533f;  // 1 degree: [PlaneIso] sweeps in discrete steps
  float fine_step_rad = 0.00087266f;   // 0.05 degree, within +-1 coarse step of the best one
  float bin_m = 0.0001f;               // histogram bin of the fine sweep's window counts (0.1 mm)
  std::size_t max_sweep_points = 4000;  // the fine sweep scores an evenly strided subset of this size
  // The coarse sweep only has to land within a step of the best yaw: it scores a smaller subset
  // on coarser bins (0.2 mm).
  std::size_t coarse_max_points = 1000;
  float coarse_bin_m = 0.0002f;
  // The coarse sweep covers [centre - half_range, centre + half_range); a half range of pi / 2 or
  // more is the whole half turn (the default, no prior). A known approximate yaw narrows it.
  float search_centre_rad = 0.0f;
  float search_half_range_rad = 1.5707964f;

  // Throws InvalidArgument naming the field: steps, bins and the half range > 0, point counts >= 1,
  // the centre finite.
  void validate() const;
};

// Sweep with a known approximate size (metres). Throws InvalidArgument for sizes <= 0 or steps <= 0.
Footprint fit_footprint_with_size(const std::vector<Eigen::Vector2f>& points, float length, float width,
                                  const YawSweepParams& params = {});
// The same sweep's yaw alone (fit_footprint_with_size(...).yaw, to the bit), without the centre and
// the support, which take two more passes over every point: the locator's yaw refinement of the
// minimum-area rectangle uses only the yaw. 0 for no points.
float fit_yaw_with_size(const std::vector<Eigen::Vector2f>& points, float length, float width,
                        const YawSweepParams& params = {});

// Minimum-area bounding rectangle; yaw along its longer side. Fewer than 3 distinct points give
// a degenerate rectangle (zero width and/or length), not an error.
Footprint fit_footprint_min_area(const std::vector<Eigen::Vector2f>& points);

}  // namespace pose6d::estimate
