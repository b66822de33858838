#pragma once
// The support plane: RANSAC on a random subset of the points ([PlaneIso] Algorithm 1, itself
// [PointNetGrasp] Algorithm 1 with the scoring restricted to a subset), a least-squares refit on the
// inliers, and the removal of the points near the plane ([PlaneIso] Algorithm 3 line 4,
// [PointNetGrasp] section 3.3.1).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct PlaneFitParams {
  // t of Algorithm 1: a point is an inlier of a hypothesis when its distance to the plane is at
  // most this. 1 cm is the threshold of the Open3D/PCL comparison (docs/benchmarks.md).
  double distance_threshold_m = 0.01;
  // k of Algorithm 1: hypotheses (3 random points of the subset) at most.
  int max_iterations = 1000;
  // Adaptive stopping ([HZ]): stop once, with this confidence, a hypothesis made of
  // three inliers has been drawn, given the best inlier ratio so far; at least min_iterations are
  // drawn. confidence >= 1 disables it (always max_iterations).
  double confidence = 0.999;
  int min_iterations = 32;
  // [PlaneIso] Algorithm 1 line 1: hypotheses are drawn from and scored on a random subset of this
  // many points (with replacement); 0 = score on every point. Scoring dominates RANSAC's cost, and
  // 2000 points estimate an inlier ratio to within about 1 %.
  std::size_t sample_size = 2000;
  // The least-squares refit (total least squares: the normal of the inliers' covariance) runs on
  // this many random points (0 = on every point, DESIGN.md's "refinement on all"). Each of
  // refit_rounds rounds selects the inliers of the current plane (the first: of the best
  // hypothesis) and fits them; 0 rounds returns the hypothesis itself.
  std::size_t refit_sample_size = 0;
  int refit_rounds = 2;
  // d of Algorithm 1: the plane must hold at least this fraction of the scoring subset, otherwise
  // the result is no_plane_found.
  double min_inlier_fraction = 0.1;
  // Optional prior on the orientation (e.g. "the floor is horizontal" from T_world_cam): when axis
  // is non-zero, hypotheses whose normal is more than max_axis_angle_rad from +-axis are rejected.
  Eigen::Vector3f axis = Eigen::Vector3f::Zero();
  double max_axis_angle_rad = 3.14159265358979323846;
  std::uint64_t seed = 0;  // same seed + input = same plane, whatever `threads` is
  int threads = 1;         // hypotheses are scored in parallel chunks of 16

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless: distance_threshold_m finite and > 0; max_iterations >= 1; min_iterations >= 0;
  // confidence > 0 (not NaN; >= 1 disables adaptive stopping); refit_rounds >= 0;
  // min_inlier_fraction in [0, 1]; axis finite; max_axis_angle_rad not NaN; threads >= 1.
  // sample_size, refit_sample_size and seed take any value.
  void validate() const;
  void validate(const std::string& path) const;
};

struct PlaneFitResult {
  Plane plane;                     // oriented towards the cloud's origin (the sensor)
  Reason reason = Reason::ok;      // too_few_points (< 3 valid points), no_plane_found
  std::string message;
  int iterations = 0;              // hypotheses drawn (adaptive stopping makes it < max_iterations)
  std::size_t sample_size = 0;     // points in the scoring subset
  std::size_t sample_inliers = 0;  // inliers of the best hypothesis in that subset
  std::size_t refit_inliers = 0;   // inliers used by the last least-squares refit
  float rms_m = 0.0f;              // RMS distance of those inliers to the returned plane
  bool ok() const { return reason == Reason::ok; }
};

// Fits the dominant plane to the valid points of `cloud`, or to the given points. Throws
// InvalidArgument when params.validate() does or an index is out of range.
PlaneFitResult fit_plane(const PointCloud& cloud, const PlaneFitParams& params = {});
PlaneFitResult fit_plane(const PointCloud& cloud, const Indices& indices, const PlaneFitParams& params = {});

// Least-squares (total least squares) plane through the given points, oriented towards the origin.
// Returns false (and leaves `plane` alone) for fewer than 3 points or collinear points.
bool fit_plane_least_squares(const PointCloud& cloud, const Indices& indices, Plane& plane);
// The same on those of the given points within max_distance_m of `near` (one pass, no index list
// of them); `used` gets their count and `rms_m` their RMS distance to the new plane. Returns false
// (and leaves `plane`, `used` and `rms_m` alone) as above.
bool fit_plane_least_squares_near(const PointCloud& cloud, const Indices& indices, const Plane& near,
                                  float max_distance_m, Plane& plane, std::size_t& used, float& rms_m);

struct PlaneRemovalParams {
  // Points with |signed distance| <= distance_m are the plane's points (Algorithm 3 line 4:
  // "remove all points that are closer to the plane than ...").
  double distance_m = 0.01;
  // Points beyond the plane (signed distance < -distance_m) are behind the support surface as
  // seen from the sensor (the floor past a table's edge) and are dropped unless keep_below is set.
  bool keep_below = false;
  // Points higher above the plane than this are dropped too (e.g. a shelf above the table).
  double max_height_m = std::numeric_limits<double>::infinity();
  int threads = 1;  // the points are classified in parallel chunks; the output order is the same

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless distance_m is finite and >= 0, max_height_m is not NaN and >= distance_m (infinite is
  // fine), and threads >= 1.
  void validate() const;
  void validate(const std::string& path) const;
};

struct PlaneRemovalResult {
  Indices plane;                // the plane's points, in input order
  Indices rest;                 // what stands on it (kept), in input order
  std::size_t dropped = 0;      // valid points below the plane (unless keep_below) or above max_height_m
  Reason reason = Reason::ok;   // nothing_found when `rest` is empty
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// Splits the valid points of `cloud` (or the given ones) by their distance to `plane`. Throws
// InvalidArgument when params.validate() does, the plane's normal is not a finite unit vector or
// its d is not finite, or an index is out of range.
PlaneRemovalResult remove_plane(const PointCloud& cloud, const Plane& plane, const PlaneRemovalParams& params = {});
// The same into `out`, reusing its buffers (a frame loop).
void remove_plane(const PointCloud& cloud, const Plane& plane, const PlaneRemovalParams& params, PlaneRemovalResult& out);
void remove_plane(const PointCloud& cloud, const Indices& indices, const Plane& plane,
                  const PlaneRemovalParams& params, PlaneRemovalResult& out);

}  // namespace pose6d::segment
