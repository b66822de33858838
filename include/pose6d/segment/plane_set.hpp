#pragma once
// Several planes in one frame, and the one the objects stand on.
//
// A room seen by a RealSense holds a floor, a table, walls and chairs; the largest plane is often
// the floor, not the table the objects stand on. fit_planes runs sequential RANSAC ([RANSAC],
// [PlaneIso] Alg. 1 for each plane): fit the dominant plane of the points left, take its inliers
// out, fit again. Each plane carries its inliers and its extent, the convex hull of its large
// connected pieces on the organised grid (each >= 2 % of its inliers), so that "stands on the table" can mean "its foot is on the
// table top", not "somewhere above the table's infinite plane". choose_support_plane then picks the
// plane a person would call the support ([PlaneIso]: objects on a plane), and WorkspaceParams says
// what counts as an object standing on it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/plane.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct PlaneSetParams {
  // Each plane's fit (RANSAC on a subset + least-squares refit). Its seed is replaced by one derived
  // from `seed` and the plane's rank, its min_inlier_fraction by the rules below, its threads by
  // `threads`.
  PlaneFitParams fit;
  int max_planes = 4;  // planes at most (the first is fit_plane's dominant plane)
  // A plane is kept when its extent (its large connected pieces) holds at least this fraction of the
  // cloud's valid points and at least min_extent_points points; the search stops at the first
  // plane that does not. 3 % of a 320 x 240 frame is about 2300 points: a table top, not a box lid.
  double min_extent_fraction = 0.03;
  std::size_t min_extent_points = 200;
  std::uint64_t seed = 0;  // same seed and cloud, same planes, whatever `threads` is
  int threads = 1;

  // Throws InvalidArgument naming the field: max_planes in [1, 32], min_extent_fraction in [0, 1],
  // min_extent_points >= 3, threads >= 1, and fit's own checks.
  void validate() const;
  void validate(const std::string& path) const;
};

// A plane's extent: the convex hull of its large connected pieces, in the plane's own 2-D
// coordinates (origin = the plane's point nearest the camera centre, axes e1, e2).
struct PlaneExtent {
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f e1 = Eigen::Vector3f::UnitX(), e2 = Eigen::Vector3f::UnitY();
  std::vector<Eigen::Vector2f> hull;  // counter-clockwise in (e1, e2)

  // The distance (metres) from the foot of p on the plane to the hull's boundary: > 0 inside,
  // < 0 outside (the largest signed distance to the hull's edge lines, so the hull grown by a margin
  // m is "inside_m(p) >= -m"). -infinity for an empty hull.
  float inside_m(const Eigen::Vector3f& p) const;
  float area_m2() const;
};

struct FoundPlane {
  Plane plane;               // normal towards the sensor
  Indices inliers;           // every point left at its turn within fit.distance_threshold_m, ascending
  std::size_t extent_points = 0;  // in its large pieces (all inliers on an unorganised cloud)
  PlaneExtent extent;
  float rms_m = 0.0f;        // of the least-squares refit
};

struct PlaneSet {
  std::vector<FoundPlane> planes;  // in the order found: largest first
  Reason reason = Reason::ok;      // too_few_points, no_plane_found (not even one plane)
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// Sequential RANSAC on the valid points of `cloud`. On an organised cloud a plane's extent is the
// hull of its 4-connected pieces of inliers on the grid that hold >= 2 % of them each; on an
// unorganised one, all its inliers. Throws InvalidArgument for bad parameters.
PlaneSet fit_planes(const PointCloud& cloud, const PlaneSetParams& params = {});
// The same into `out`, reusing its buffers; with `indices`, on those points only (an index out of
// range is an InvalidArgument).
void fit_planes(const PointCloud& cloud, const PlaneSetParams& params, PlaneSet& out);
void fit_planes(const PointCloud& cloud, const Indices& indices, const PlaneSetParams& params, PlaneSet& out);

enum class PlaneChoice : std::uint8_t {
  supporting,  // the plane with the most object-like points standing on it (WorkspaceParams)
  largest,     // the plane with the most inliers (fit_plane's answer, the only choice before the plane set)
  nearest,     // the plane nearest the camera centre (smallest |d|)
};
const char* to_string(PlaneChoice choice);
// "supporting", "largest" or "nearest"; throws InvalidArgument naming `what` otherwise.
PlaneChoice plane_choice_from_string(const std::string& name, const std::string& what);

// What stands on the support plane, and which plane that is.
struct WorkspaceParams {
  PlaneChoice choice = PlaneChoice::supporting;
  // Object-like points: higher above the plane than the plane band (PlaneRemovalParams::distance_m)
  // and at most max_height_m, with the foot on the plane inside the extent grown by margin_m. A
  // tabletop object is at most 0.6 m high; a table top is 0.4-0.8 m above the floor, so (with the
  // table top itself an inlier of its own plane, not counted) the floor scores only what stands on
  // it directly. The margin keeps an object that overhangs the table's visible edge. A point
  // stands on the nearest plane below it that holds it so (a mug is the table's, not the floor's),
  // and the supporting plane is the one with the most such points. A point under a parallel
  // plane, inside that plane's extent, is not counted (a table's legs and edges are not objects on
  // the floor).
  double max_height_m = 0.6;
  double margin_m = 0.03;
  // supporting only: when `up` is non-zero (the world's up in the camera frame, from T_world_cam),
  // only planes whose normal is within max_up_angle_rad of it compete (all planes when none is).
  Eigen::Vector3f up = Eigen::Vector3f::Zero();
  double max_up_angle_rad = 0.5236;  // 30 degrees
  // supporting only, when `up` is zero (no T_world_cam): only planes whose normal is within this
  // angle of the image's up (the camera frame's -y) compete, all planes when none is. A camera
  // held level at a pitch p below the horizon sees a table top's normal p from the image's up,
  // a wall facing it 90 + p, a wall to its side 90 degrees: in the synthetic rooms (pitch 25-40
  // degrees) a wall facing the camera won in one frame of 40. 80 degrees keeps every pitch up to
  // 80; a camera looking straight down (none passes) has every plane compete, as without the rule.
  double max_image_up_angle_rad = 1.3963;  // 80 degrees
  // A plane found after a larger one, within 45 degrees of it, less than this above it and inside
  // its extent is a face of an object standing on it (a box lid in a stack, the slanted top of a
  // wedge), not a support: it does not compete, and its points count as object-like for the plane
  // below. Tables are higher; walls are steeper. (Parallel planes only, within 10 degrees, let the
  // 13-degree slanted top of a synthetic primitive win over the table in 4 of 120 D435 frames.)
  double min_support_height_m = 0.3;
  // supporting only: a candidate parallel to the plane with the most standing points, at least
  // min_support_height_m above it, with at least this fraction of its standing points, is the
  // support instead (a table over the floor, whose count holds the furniture standing on it; see
  // choose_support_plane). 1 = the most standing points always win (the rule before).
  double min_upper_standing_fraction = 0.1;
  // Objects (the locator's clusters) lower than min_height_m, with a footprint narrower than
  // min_footprint_m or longer than max_footprint_m (metres) are not reported. On the uoc RealSense
  // tables the clusters 12-14 mm high (a top 2-4 mm above the 1 cm plane band) and 3-9 mm wide
  // were the band's ragged edge and flying pixels, never an object; what is longer than 0.6 m is
  // furniture, a wall's foot or a second table, not an object on this one.
  double min_height_m = 0.015;
  double min_footprint_m = 0.01;
  double max_footprint_m = 0.6;
  // The chosen plane refitted on the connected piece the objects stand on (and those coplanar
  // with it), which are then its extent (refit_support_plane): off, the sequential fit's plane and
  // the hull of its whole band.
  bool refit_on_piece = true;
  // The refit's search (the pieces, the standing count, the rounds of least squares) runs on
  // every k-th row and column of the cloud, k = max(1, width / refit_grid_width): 160 keeps the
  // fast preset's 160 x 120 grid whole, and takes every 2nd pixel of the standard preset's 320 x 240
  // and every 4th of a 640 x 480 cloud. Only the last band, the inliers and the extent use every
  // point. A large value (>= the width) searches on every point, as before the coarse grid.
  int refit_grid_width = 160;
  // supporting only: the object-like points are counted on every k-th row and column of an
  // organised cloud, k = max(1, width / choice_grid_width): only which plane holds the most
  // matters, and a quarter of the points tell it as well (the same choice on the nine real frames
  // and the 400 synthetic rooms of docs/benchmarks.md). The default (the largest int) counts every
  // point; the locator's chain counts on 160 columns (LocateParams::default_segment), the refit's
  // grid, where this count had cost a uoc frame 14 million instructions.
  int choice_grid_width = std::numeric_limits<int>::max();
  // Off: no workspace (every point above the chosen plane, anywhere, of any size, is a candidate,
  // as before the plane set); the choice of the plane still uses max_height_m and margin_m.
  bool restrict = true;

  // Throws InvalidArgument naming the field: max_height_m > 0 (may be infinite), margin_m finite
  // and >= 0, up finite, max_up_angle_rad in [0, pi], min_height_m and min_footprint_m finite and
  // >= 0, max_image_up_angle_rad in [0, pi], max_footprint_m > 0 (may be infinite) and
  // >= min_footprint_m, min_support_height_m finite and >= 0, min_upper_standing_fraction in [0, 1],
  // refit_grid_width >= 1, choice_grid_width >= 1.
  void validate() const;
  void validate(const std::string& path) const;
};

struct SupportChoice {
  std::size_t index = 0;                // into PlaneSet::planes
  // per plane: the object-like points standing on it, on the count's grid (supporting only)
  std::vector<std::size_t> standing;
};

// Picks the support plane of a non-empty plane set (see PlaneChoice). `band_m` is the plane band
// (PlaneRemovalParams::distance_m): points within it of a plane are that plane's. Ties go to the
// earlier (larger) plane; when no plane has an object-like point, supporting picks the largest.
// The object-like points are counted on WorkspaceParams::choice_grid_width's grid; `standing`
// holds those counts.
SupportChoice choose_support_plane(const PointCloud& cloud, const PlaneSet& planes, const WorkspaceParams& params,
                                   double band_m);

// The support plane refitted on its own connected piece (WorkspaceParams::refit_on_piece). The
// sequential fit's band holds every surface at the plane's height: in a room, the table top and
// the tops of other tables and furniture beside it, whose least-squares plane is tilted by
// 0.5-2 degrees and offset by 1-5 cm from the top, and whose hull spans all of them. Of the plane's
// large pieces on the grid (as fit_planes takes them), the one with the most object-like points
// standing inside its own hull (as choose_support_plane counts them) is the one the objects stand
// on; the plane is refitted on it by least squares, and twice its band (distance_m, over the
// valid points of `indices` or of the cloud) is taken again and the piece holding most of the
// previous one refitted, with every piece coplanar with the plane (its points' mean distance
// within 3 mm: one table top cut into pieces by the objects on it); last, twice on those points
// within 2 rms of the plane (the band's edges hold object sides and the top's front face). The
// search (the pieces, the count, the two rounds) runs on every k-th row and column
// (WorkspaceParams::refit_grid_width); the last round's band is then taken on every point, each
// point in the kept piece of its grid cell's corners, and the 2-rms fits use all of them.
// planes.planes[index] gets that plane, its band as inliers, and the kept pieces' hull as its
// extent. An unorganised cloud keeps the plane as found. Throws
// InvalidArgument for an index outside the set, distance_m not finite and > 0, or bad params.
void refit_support_plane(const PointCloud& cloud, const WorkspaceParams& params, double band_m, double distance_m,
                         std::size_t index, PlaneSet& planes);
void refit_support_plane(const PointCloud& cloud, const Indices& indices, const WorkspaceParams& params, double band_m,
                         double distance_m, std::size_t index, PlaneSet& planes);

// Keeps the points of `candidates` (standing on `plane`) that lie in its workspace: at most
// params.max_height_m above it with their foot inside the extent grown by params.margin_m (all of
// them when params.restrict is off). `out` may not alias `candidates`.
void workspace_points(const PointCloud& cloud, const Indices& candidates, const FoundPlane& plane,
                      const WorkspaceParams& params, Indices& out);

}  // namespace pose6d::segment
