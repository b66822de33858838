#pragma once
// Clustering what stands on the plane: DBSCAN ([DBSCAN]; [PointNetGrasp] Algorithm 3, [PlaneIso]
// Algorithm 3 line 5)
// returning every cluster, and the split of clusters where the surface breaks (concave creases
// between stacked or touching objects), which none of the seeds does.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/neighbourhood.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct Clusters {
  // Largest first (equal sizes: the one with the smaller first index first); each ascending.
  std::vector<Indices> clusters;
  Indices noise;                 // input points in no cluster, ascending
  Reason reason = Reason::ok;    // too_few_points for an empty input, nothing_found for no cluster
  std::string message;
  bool ok() const { return reason == Reason::ok; }
  std::size_t size() const { return clusters.size(); }
};

struct DbscanParams {
  // epsilon of Algorithm 3: the neighbourhood radius, metres (2 cm in the Open3D/PCL comparison,
  // docs/benchmarks.md).
  double eps_m = 0.02;
  // MinPts of Algorithm 3: a point is a core point when its eps-neighbourhood holds at least this
  // many points, the point itself included (the scikit-learn / Open3D convention). On an organised
  // cloud the neighbourhood is searched in a window of at most (2 max_window_px + 1)^2 pixels, so
  // min_points must not exceed that (25 for the default window) to find anything.
  int min_points = 10;
  // Clusters with fewer points are reported as noise (1 = plain DBSCAN).
  std::size_t min_cluster_points = 1;
  NeighbourhoodParams neighbourhood;  // organised window / unorganised grid (neighbourhood.hpp)
  int threads = 1;                    // core points are found in parallel chunks; same output

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless eps_m is finite and > 0, min_points >= 1, neighbourhood is valid
  // (NeighbourhoodParams::validate, reported as "DbscanParams.neighbourhood.<field>") and
  // threads >= 1. min_cluster_points takes any value.
  void validate() const;
  void validate(const std::string& path) const;
};

// DBSCAN over the given points of `cloud`. Clusters are the connected components of core points
// (core points within eps of each other); a border point (not core, within eps of a core point)
// joins the cluster of its nearest core neighbour (ties: the earlier input position), which makes
// the result independent of the visiting order and of the thread count. Organised clouds: a point's
// neighbours are the points within eps in its (2 max_window_px + 1)^2 pixel window. Unorganised
// clouds: a hash grid of cells eps / sqrt(3) wide (every pair of points in one cell is within eps)
// gives exact DBSCAN in O(n) for bounded density. Throws InvalidArgument when params.validate()
// does or an index is out of range.
void dbscan(const PointCloud& cloud, const Indices& indices, const DbscanParams& params, Clusters& out);
Clusters dbscan(const PointCloud& cloud, const Indices& indices, const DbscanParams& params = {});

struct SurfaceBreakParams {
  // Normals are estimated over about this radius (metres) around each point. Larger is smoother but
  // cuts a wider band at each crease (see the .cpp); 7.5 mm suits Kinect-class sensors at 0.5-1.5 m.
  double normal_radius_m = 0.0075;
  // Two neighbouring pieces of surface whose normals meet at a concave crease sharper than this
  // (the angle between the normals) are cut apart; convex creases (a box's edges) never are.
  double concave_angle_rad = 0.5235987755982988;  // 30 degrees
  // Points more than this apart are never connected (metres).
  double max_gap_m = 0.02;
  // Pieces with fewer points after cutting are not objects but the seam itself: they are given to
  // the neighbouring large piece that reaches them first (growing outwards from all large pieces);
  // what none reaches goes to its cluster's largest piece, and a cluster without a large piece
  // stays whole.
  std::size_t min_piece_points = 150;
  // Colour as a second cue where touching objects meet without a sharp concave crease (a can
  // against a box, boxes of different heights side by side): with use_colour and a cloud that has
  // colour (PointCloud::rgba), an edge is also cut when the judging pair's colours differ by more
  // than min_colour_difference (Euclidean distance of 8-bit RGB, 0-441) AND the geometry shows some
  // break there: a concave crease sharper than colour_crease_rad, or each of the pair lying more
  // than colour_step_m off the other's tangent plane (a step). Colour alone never cuts (a printed
  // label is one object); the conjunction is the idea of [LCCP]'s "sanity" criteria and of
  // colour-supported region growing ([ColourRegionGrowing]), kept to edges where the depth
  // already hesitates. Off by default (and in the plane locator: on the uoc rooms it split more
  // objects than it joined, docs/benchmarks.md "Clutter").
  bool use_colour = false;
  double min_colour_difference = 60.0;
  double colour_crease_rad = 0.17453292519943295;  // 10 degrees
  double colour_step_m = 0.004;
  // Colour as evidence against a cut (join_same_colour): where the cloud has colour, two pieces of
  // one cluster that the crease cut apart are joined again when the colours on either side of their
  // shared boundary agree. A composite of one material (a cylinder standing on a cylinder, the two
  // cuboids of [PointNetGrasp] Table C.1) is one colour; two objects stacked usually are not, and
  // geometry alone cannot tell the two apart. Each side's colour is the per-channel median of the
  // pixels 1 to join_band_px grid pixels from the boundary, straight across it (the boundary pixels
  // themselves are left out: a real camera's colour is registered to its depth to a pixel or so).
  // They agree when
  // - the angle between the two medians as RGB vectors is at most join_max_colour_angle_rad: a hue
  //   and saturation test, since shading multiplies every channel by the same gain, so the top and
  //   the side faces of one object differ in brightness, not in angle. The seven primitive colours
  //   of the synthetic scenes are 9.7-70.7 degrees apart and the pieces of one rendered primitive
  //   within 0.4 degree; the one join of two real objects on the mOSD frames (two bluish-grey boxes
  //   of test55) was at 5.5 degrees;
  // - the brighter median is at most join_max_brightness_ratio times the darker (a dark object on a
  //   pale one of the same hue stays cut; shading gave up to 1.5 on the rendered rooms);
  // - both sides are brighter than 24 of 255 in some channel (below, the hue is noise).
  // Pieces also face each other across a hole in the depth: at most join_hole_px grid pixels
  // without depth between them on a row or column, and at most join_max_hole_m apart in space (of
  // any clusters: the D435 leaves a hole beside every occluding edge, such as the far side of a small
  // cylinder standing on a larger one, and DBSCAN does not bridge it; 0 pixels: touching pieces
  // only). Set on the rooms' seed 1 (precision / recall: touching pieces only 0.723 / 0.802, holes
  // of 2 cm 0.734 / 0.805, 3 cm 0.746 / 0.810, 5 cm 0.781 / 0.825, 8 cm 0.817 / 0.841), kept at 5 cm
  // because at 8 cm two real objects of the mOSD frame test55 were joined.
  // Off by default here (the full-resolution chain of the mOSD tests keeps its cuts); on in the
  // plane locator (estimate::LocateParams::default_segment; docs/benchmarks.md "In rooms: colour
  // across the crease"). Without colour it changes nothing.
  bool join_same_colour = false;
  double join_max_colour_angle_rad = 0.06981317007977318;  // 4 degrees
  double join_max_brightness_ratio = 2.0;
  int join_band_px = 3;
  int join_hole_px = 3;
  double join_max_hole_m = 0.05;
  NeighbourhoodParams neighbourhood;
  int threads = 1;

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless normal_radius_m and max_gap_m are finite and > 0, concave_angle_rad is in (0, pi],
  // neighbourhood is valid ("SurfaceBreakParams.neighbourhood.<field>") and threads >= 1; with
  // use_colour, min_colour_difference >= 0, colour_crease_rad in (0, pi] and colour_step_m finite
  // and > 0; with join_same_colour, join_max_colour_angle_rad in [0, pi], join_max_brightness_ratio
  // finite and >= 1, join_band_px in [1, 16], join_hole_px in [0, 16] and join_max_hole_m finite and
  // > 0. min_piece_points takes any value.
  void validate() const;
  void validate(const std::string& path) const;
};

// Splits each cluster of `in` where its surface has a concave crease (stacked boxes, a can lying
// on a box, a box on a book), keeping the points of every cluster (noise is copied through). Pieces
// never cross clusters of `in`. The crease test is the convexity criterion of [LCCP]
// on the organised grid, judged from normals a normal step away on either side of each edge (see
// surface_breaks.cpp). Unorganised clouds are put on a virtual pixel grid first
// (organise_by_projection: exact for a depth camera's cloud with its NaNs dropped). Throws
// InvalidArgument when params.validate() does or an index is out of range.
void split_surface_breaks(const PointCloud& cloud, const Clusters& in, const SurfaceBreakParams& params,
                          Clusters& out);
Clusters split_surface_breaks(const PointCloud& cloud, const Clusters& in, const SurfaceBreakParams& params = {});

struct OcclusionMergeParams {
  // A cluster's dominant plane: RANSAC (fit_plane) with this inlier distance, metres.
  double plane_distance_m = 0.005;
  // Both parts need at least this many points, and this fraction of their points, on the shared
  // plane (a plane that merely crosses a large surface holds a thin strip of it).
  std::size_t min_plane_points = 300;
  double min_plane_fraction = 0.25;
  // A pixel between the parts hides the plane when it is at least this much nearer to the sensor
  // than the plane is along its ray, metres.
  double occluder_margin_m = 0.01;
  // At least this many hiding pixels must lie between the parts (pixels of the sampled line).
  std::size_t min_occluder_pixels = 3;
  NeighbourhoodParams neighbourhood;  // only use_organisation is read
  std::uint64_t seed = 0;             // for the RANSAC of each cluster's plane

  // Throws InvalidArgument naming the struct, the field, the allowed range and the value given
  // unless plane_distance_m and occluder_margin_m are finite and > 0 and neighbourhood is valid
  // ("OcclusionMergeParams.neighbourhood.<field>"). min_plane_points, min_plane_fraction,
  // min_occluder_pixels and seed take any value.
  void validate() const;
  void validate(const std::string& path) const;
};

// Joins clusters that are one surface cut in two by something in front of it (a box with a can
// lying across it, seen on both sides of the can): two clusters are joined when the dominant plane
// of one holds at least min_plane_points and min_plane_fraction of each, and along the image line between the two parts'
// on-plane points every pixel belongs to one of them, lies on the plane, or hides it (nearer to the
// sensor); a pixel behind the plane means the surface does not continue there. Needs the pixel
// grid: unorganised clouds are projected (organise_by_projection). Clusters keep the order rules
// of Clusters. Throws InvalidArgument when params.validate() does or an index is out of range.
void merge_occluded_parts(const PointCloud& cloud, const Clusters& in, const OcclusionMergeParams& params,
                          Clusters& out);

}  // namespace pose6d::segment
