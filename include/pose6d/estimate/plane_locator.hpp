#pragma once
// The fast path: objects standing on a plane, from one depth frame ([PlaneIso] Alg. 3, generalised
// to every object on the plane, with [PointNetGrasp]'s preprocessing, section 3.3).
//
//   depth -> organised cloud (every decimation-th pixel) -> segment::preprocess: RANSAC plane
//   (subset) -> drop the plane's points -> [ROI / mask] -> [radius filter] -> DBSCAN -> split where
//   the surface breaks -> [join occluded parts] -> per cluster (or per given label): its
//   pixels at full resolution, projected onto the plane, footprint rectangle (yaw sweep with the
//   find-segment algorithm when the size is known, minimum-area rectangle otherwise), height above
//   the plane -> T_cam_obj (and T_world_obj)
//
// Which plane: a room holds a floor, tables, walls and chairs. The chain fits up to
// segment.planes.max_planes planes (sequential RANSAC, each with its extent on the image) and takes
// the one the objects stand on (segment.workspace.choice, default supporting: the plane with the
// most object-like points standing inside its extent, among those facing T_world_cam's up when it
// is given); objects are then only what stands inside that plane's extent (with a margin), no
// higher than 0.6 m, at least 5 mm high and with a footprint of at most 0.6 m
// (segment::WorkspaceParams). The other planes are reported in LocateResult::planes.
//
// Why decimate: finding the plane and the clusters needs far fewer points than a 640x480 frame
// has (a 2000-point subset already pins the plane's inlier ratio to ~1 %), and every stage after
// the plane fit is linear in the points. Segmenting every 2nd pixel of each row and column costs a
// quarter; the pose, whose accuracy is set by the number of points on the object's edges, then
// goes back to the full-resolution pixels of each cluster.
//
// The object frame: origin at the centre of the object's box (the footprint's centre raised by
// half the height along the plane normal), z along the plane normal (away from the plane, towards
// the camera's side), x along the footprint's length, y = z x x. A box has a half-turn symmetry
// about z, so yaw is reported in [0, pi) in the plane frame.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/estimate/containers.hpp"
#include "pose6d/estimate/footprint.hpp"
#include "pose6d/estimate/frame.hpp"
#include "pose6d/estimate/object_flags.hpp"
#include "pose6d/estimate/world_frame.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "pose6d/segment/plane.hpp"

namespace pose6d::estimate {

struct LocateParams {
  // Organised inputs: the plane and the clusters are found on every decimation-th pixel of each
  // row and column (1 = every pixel); each cluster's pose uses all of its full-resolution pixels.
  // Unorganised clouds are never decimated.
  int decimation = 2;
  geometry::DeprojectParams depth;  // z-range clip at deprojection ([PointNetGrasp]'s z-clip), metres
  // The segmentation chain (segment::preprocess) run on the decimated frame: RANSAC plane
  // ([PlaneIso] Alg. 1: 1 cm, <= 1000 iterations, 2000-point subset, adaptive stop, least-squares
  // refit on 20,000 of the inliers: its normal is then good to ~0.01 degree), plane removal (1 cm),
  // the radius outlier filter ([PointNetGrasp] Alg. 2), DBSCAN (eps 2 cm, min_points 10,
  // [PointNetGrasp] Alg. 3), the split at surface breaks, the join of occluded parts. Its clip is
  // off (the deprojection clips) and its min_object_points is set from min_object_points below.
  // Its plane set is on: up to 4 planes, each with an extent of >= 3 % of the points, the
  // supporting one chosen (its standing points counted on 160 columns, workspace.choice_grid_width)
  // and refitted, only its workspace searched (segment::PlaneSetParams, WorkspaceParams;
  // workspace.up is set from T_world_cam per frame).
  segment::PreprocessParams segment = default_segment();
  std::size_t min_object_points = 50;  // smaller objects (full-resolution points) are not reported
  // Approximate length and width of the object (metres, length >= width), [PlaneIso]'s "approximate
  // length and width". Unset: the minimum-area rectangle, with measured extents.
  std::optional<Eigen::Vector2f> size_m;
  YawSweepParams sweep;
  // With a size: when the points' measured extents at the swept yaw are within this of the given
  // length and width, the footprint is wholly in view and its measured middle is the centre;
  // otherwise the centre of the sweep's segments ([PlaneIso]). 0 = always the segments.
  float size_match_tolerance_m = 0.02f;
  // Without a size: the extents (and the centre) are the range of the points along the
  // minimum-area rectangle's axes with this fraction cut off at each end (flying pixels).
  float extent_trim_fraction = 0.005f;
  // Without a size: the minimum-area rectangle's yaw is refined by the yaw sweep with the measured
  // extents within this angle of it (0 = off; the fast preset skips it).
  float refine_yaw_range_rad = 0.0873f;  // 5 degrees
  // The object's height above the plane: its top surface, the densest slab of top_window_m among
  // the points above half of the height_quantile-th height (the median of the slab's points). The
  // quantile alone sits about two noise sigmas above a noisy flat top (+2.6 mm median on D435 boxes).
  float height_quantile = 0.98f;
  float top_window_m = 0.01f;
  // ... and of those only the points at most top_depth_m below that quantile (metres): a lower
  // surface, such as the shoulder of a small cylinder standing on a larger one, is not the top.
  float top_depth_m = 0.03f;
  // The footprint and the height use at most this many of an object's points: beyond it an evenly
  // strided subset (deterministic, every k-th in pixel order, so it spans the whole object). The
  // hull, the trimmed extents, the yaw sweep and the height quantile cost O(n) to O(n log n) in the
  // object's full-resolution pixels (40k for a large mOSD box); 8000 points keep the 0.5 % trim at
  // 40 points a side and the sweep's 2000-point subset unchanged. point_count is still every
  // point. 0 = all points (the accurate preset).
  std::size_t max_pose_points = 8000;
  // Organised inputs: an object's extents, centre and height are measured on its points moved
  // along their rays to a plane in inverse depth over its own pixels within this many pixels
  // (ray_smoothing.hpp: the depth noise along the rays pushed the footprints' near edges 15-17 mm
  // towards the camera on the D435 rooms); its yaw on the points as measured (the fit rounds the
  // convex vertical edges). 0 = off.
  int ray_smoothing_px = 2;
  // Fill LocateResult::plane_indices with every full-resolution pixel within the removal distance of
  // the plane (a pass over the whole frame; turn off in a loop that does not need them).
  bool report_plane_points = true;
  // Threads for the segment stages (segment.threads is set from this). The result is bit-identical
  // whatever the count (every stage splits its work into fixed chunks and merges them in order). At
  // 640x480 with decimation 2 a frame is ~1 ms and threads barely pay; they do for accurate.
  int threads = 1;
  // How LocatedObject::truncated and occluded are judged (object_flags.hpp); organised inputs only.
  ObjectFlagParams flags;
  // Objects that hold smaller ones (containers.hpp): pieces of a container joined to it, contents
  // reported as held by it. Not applied to a caller's labels (Region::labels).
  ContainerParams containers;

  // The chain's settings for the locator (see `segment` above).
  static segment::PreprocessParams default_segment();
  // Three presets of the speed/accuracy trade-off (docs/benchmarks.md has the measured table).
  // standard (the defaults): decimation 2, RANSAC on a 2000-point subset, refit on 20,000 points,
  // DBSCAN eps 2 cm in a 5 x 5 window, surface-break splitting on.
  static LocateParams standard() { return LocateParams{}; }
  // fast: one object on a clear plane at frame rate: decimation 4, a 500-point subset and at most
  // 200 hypotheses, DBSCAN in the 3 x 3 window, no radius filter, surface-break split or occlusion
  // merge, coarser yaw sweep, no yaw refinement of the minimum-area rectangle, and one plane (the
  // largest, as [PlaneIso]; its workspace still applies): the plane set's search for further
  // planes doubled this preset's time on a clear tabletop.
  static LocateParams fast();
  // accurate: every pixel, a 5000-point subset with 99.999 % confidence, refit on every inlier in
  // three rounds, a finer yaw sweep.
  static LocateParams accurate();
  // The preset called fast, standard or accurate; throws InvalidArgument for another name.
  static LocateParams preset(const std::string& name);

  // Throws InvalidArgument naming the field and its allowed range (and the chain's own fields).
  void validate() const;
};

struct LocatedObject {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  // T_world_cam * T_cam_obj: in the given T_world_cam, or else in the support plane's world frame
  // (LocateResult::world_frame); unset only when neither exists.
  std::optional<Eigen::Isometry3d> T_world_obj;
  float length = 0, width = 0, height = 0;       // metres
  std::size_t point_count = 0;                   // points in the cluster
  segment::Indices indices;                      // the cluster's points (pixels for organised input)
  // Organised inputs (ObjectFlagParams): its pixels touch the image border or the ROI / mask border,
  // so its box is a lower bound of the object's; along its silhouette a nearer surface (an occluder
  // in front) or missing depth hides part of it. Always false for unorganised clouds.
  bool truncated = false;
  bool occluded = false;
  // Containers (containers.hpp): the objects this one holds, and the one that holds it (indices
  // into LocateResult::objects).
  std::vector<std::size_t> contents;
  std::optional<std::size_t> held_by;
};

// Milliseconds per stage. deproject_ms: depth -> (decimated) organised cloud, or the decimation of
// an input cloud; removal_ms includes the full-resolution plane points when they are reported;
// cluster_ms: the radius filter, DBSCAN, the surface-break split and the occlusion merge.
// plane_ms: every plane of the set; choice_ms: the choice of the support among them; workspace_ms:
// keeping what stands in its workspace.
struct LocateTimings {
  double deproject_ms = 0, plane_ms = 0, choice_ms = 0, removal_ms = 0, workspace_ms = 0, cluster_ms = 0,
         pose_ms = 0, total_ms = 0;
};

// One plane of the frame (counts on the decimated grid the planes were found on; `standing` on the
// support choice's grid, every 2nd point of the standard preset's: segment.workspace.choice_grid_width).
struct LocatedPlane {
  segment::Plane plane;            // camera frame, normal towards the camera
  std::size_t inliers = 0;         // its points when it was found (after the planes before it)
  std::size_t extent_points = 0;   // its largest connected piece
  float extent_area_m2 = 0;        // the area of that piece's convex hull
  std::size_t standing = 0;        // object-like points inside its extent (supporting only; else 0)
};

struct LocateResult {
  segment::Reason reason = segment::Reason::ok;  // no_plane_found, nothing_found, too_few_points
  std::string message;
  segment::Plane plane;                 // the support: camera frame, normal towards the camera
  std::vector<LocatedPlane> planes;     // every plane found, the support among them (largest first)
  std::size_t support_index = 0;        // planes[support_index] is `plane`
  segment::Indices plane_indices;       // the plane's points (full resolution; see report_plane_points)
  std::vector<LocatedObject> objects;   // largest first
  // When no T_world_cam was given and a plane was found: the world frame the support plane defines
  // (world_frame.hpp: z up its normal, origin under the camera, x along the optical axis on the
  // plane) with the camera's height, pitch and roll above it; every object's T_world_obj is in it.
  // Unset when T_world_cam was given (the objects are in that frame) or there is no plane.
  std::optional<CameraOnPlane> world_frame;
  LocateTimings timings;
  bool ok() const { return reason == segment::Reason::ok; }
};

// Holds the buffers, so that a frame loop allocates nothing after the first frame.
class PlaneLocator {
 public:
  explicit PlaneLocator(const LocateParams& params = {});
  const LocateParams& params() const { return params_; }

  // Throws InvalidArgument for an invalid camera, a depth image of another size than the camera
  // states, a region (mask, labels) of another size than the image, or bad parameters
  // (LocateParams::validate). The region's ROI and mask restrict where objects are looked for
  // (the plane is fitted on the whole frame); its labels replace the clustering: each label's
  // pixels standing on the plane are one object.
  LocateResult locate(const DepthImage& depth, const CameraIntrinsics& camera,
                      const std::optional<Eigen::Isometry3d>& T_world_cam = std::nullopt, const Region& region = {});
  // The same on a cloud in the camera frame (organised or not; a region needs an organised cloud).
  LocateResult locate(const PointCloud& cloud, const std::optional<Eigen::Isometry3d>& T_world_cam = std::nullopt,
                      const Region& region = {});
  // The same into `out`, reusing its buffers: a frame loop that keeps one LocateResult allocates
  // (and page-faults) nothing for the plane's points after the first frame.
  void locate(const DepthImage& depth, const CameraIntrinsics& camera, const std::optional<Eigen::Isometry3d>& T_world_cam,
              const Region& region, LocateResult& out);
  void locate(const PointCloud& cloud, const std::optional<Eigen::Isometry3d>& T_world_cam, const Region& region,
              LocateResult& out);
  // With the colour image registered to the depth (the same size; null = none): the surface-break
  // split joins the pieces it cut apart again where their colours either side of the cut agree
  // (segment::SurfaceBreakParams::join_same_colour; on in default_segment()), and can also cut at
  // colour edges where the geometry breaks a little (SurfaceBreakParams::use_colour; off in
  // default_segment()); see docs/benchmarks.md. A cloud's own rgba is used by the cloud overloads.
  void locate(const DepthImage& depth, const CameraIntrinsics& camera, const std::optional<Eigen::Isometry3d>& T_world_cam,
              const Region& region, const ColorImage* color, LocateResult& out);

 private:
  template <class Pixels>
  void run(const PointCloud& coarse, std::uint32_t step, const Pixels* full,
           const std::optional<Eigen::Isometry3d>& T_world_cam, const Region& region, LocateResult& result);

  LocateParams params_;
  DepthImage coarse_depth_;  // every decimation-th pixel of the depth frame
  PointCloud cloud_;         // the full-resolution cloud (decimation 1) or the decimated one
  segment::PreprocessResult chain_;  // the segmentation chain's buffers, reused between frames
};

// One cluster's box on a plane: what locate() does per cluster, exposed for callers that segment
// themselves. On an organised cloud the indices are pixels, and the extents, centre and height are
// measured on the points smoothed along their rays (LocateParams::ray_smoothing_px; the yaw on the
// points as they are), as locate() does; the overload on points takes them as they are. Invalid (non-finite) points are skipped; an index outside the cloud or a plane whose
// normal is not a finite unit vector is an InvalidArgument.
LocatedObject box_on_plane(const PointCloud& cloud, const segment::Indices& indices, const segment::Plane& plane,
                           const LocateParams& params);
// The same from the cluster's points themselves (camera frame); indices are left empty.
LocatedObject box_on_plane(const std::vector<Eigen::Vector3f>& points, const segment::Plane& plane,
                           const LocateParams& params);

}  // namespace pose6d::estimate
