#pragma once
// Point-to-plane ICP: refines an object's pose T_cam_obj so that its model's surface points lie on
// the measured surface. [MixedDL] refines its RANSAC pose this way ("simple ICP with the
// point-to-plane metric"); this is the refine stage's version for every estimator and for tracking.
//
// Each iteration pairs the model points p_i (unit normals n_i, model frame) with scene points q_i,
// then takes one Gauss-Newton step on the point-to-plane residuals of the model's own planes,
//     r_i = (R n_i) . (R p_i + t - q_i),
// robustly weighted (IRLS with IcpParams::kernel), and updates the pose by delta = (omega, v): a
// small turn omega about the object's origin t (camera axes) and a move v of that origin,
//     p -> R_omega (p - t) + t + v.
// With p' = R p + t, n' = R n, turning both p' and n' by omega gives the Jacobian
//     dr/d(omega, v) = ((q - t) x n', n').
// (Turning about the object's origin rather than the camera's keeps the turn and the move nearly
// independent, which both conditions the system and makes the covariance readable.)
// The model's normals are exact (face normals of its surface samples) and need no scene normals, so
// a frame costs no normal estimation.
//
// Pairing (data association), two variants:
//   icp_projective  an organised cloud from a depth image: p' is projected with the camera and
//                   paired with the scene point at that pixel (KinectFusion's projective
//                   association). Where that point is farther than the level's max distance (or
//                   missing), the scene point nearest p' in a window around the pixel is taken
//                   instead (half-width: the level's distance in pixels, at most
//                   projective_window_px; 0 = the pixel alone). That matters at an object's
//                   silhouette: a model point that has slid past the object's edge projects onto the
//                   background, where the pixel alone gives no pair and nothing pulls it back (LM-O's
//                   holepuncher slid 0.3 d off from 1 cm starts that way); the window finds the
//                   edge. At most 49 + 8 log2(spacing) more pixels are read for such a point (a 7 x 7
//                   grid, then its 8 neighbours at half the spacing, a quarter, ..., one pixel).
//   icp_kdtree      any cloud: p' is paired with its nearest scene point (geometry::KdTree).
// Model points whose normal faces away from the camera (n' . p' >= 0) are left out by default: the
// camera sees only the front, and a back point would pair with the front surface; so are points the
// model hides itself (IcpParams::self_occlusion).
// A pair farther apart than the level's max_distance_m is rejected.
//
// Coarse to fine: IcpParams::levels run in turn, each on every point_stride-th model point with its
// own rejection distance and iteration limit; a level ends early when an update moves less than
// the convergence steps. The coarse levels are cheap and tolerate a large initial error, the last
// one fits all the points tightly.
//
// Covariance: from the final Gauss-Newton system H = sum w J^T J over the final pairs,
//     Cov(delta) = sigma^2 H^-1,  sigma^2 = sum w r^2 / (N - 6),  N = sum w
// ([HZ] ch. 5: the covariance of a least-squares estimate is (J^T Sigma^-1 J)^-1): the uncertainty
// of the pose in delta's coordinates (the turn about the object's origin, camera axes, rad; then
// the origin's position, camera frame, m), shrinking as 1/N with more pairs of the same noise.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/geometry/kdtree.hpp"

namespace pose6d::refine {

enum class RobustKernel {
  none,   // least squares: every pair within the level's distance weighs 1
  huber,  // w = 1 for |r| <= c, c / |r| beyond (quadratic near 0, linear in the tails)
  tukey,  // Tukey's biweight: w = (1 - (r / c)^2)^2 for |r| < c, 0 beyond (outliers count nothing)
};
const char* robust_kernel_name(RobustKernel kernel);  // "none", "huber", "tukey"

struct IcpLevel {
  int point_stride = 1;          // every point_stride-th model point is used; >= 1
  double max_distance_m = 0.01;  // pairs with |p' - q| above this are rejected, metres; > 0
  int max_iterations = 10;       // Gauss-Newton steps at most; >= 1
};

struct IcpParams {
  // Coarse to fine. The defaults reach poses 2 cm and 20 degrees off (a 4 cm first distance covers
  // the 2 cm plus the turn of a point 10 cm from the centre) and end on every model point within
  // 1 cm (a few times the Kinect's noise at 1 m, and LINEMOD's model-to-depth offset); 20 steps in
  // all. More steps (10, 10, 15) widened the basin by nothing measurable on the rendered LM-O
  // frames (bench/eval_icp_basin, docs/benchmarks.md) at 1.7 times the time.
  std::vector<IcpLevel> levels{{4, 0.04, 8}, {2, 0.02, 6}, {1, 0.01, 6}};
  RobustKernel kernel = RobustKernel::tukey;
  // The kernel's c as a fraction of the level's max_distance_m (so that it shrinks with the levels);
  // in (0, 10]. 0.5: a pair half the rejection distance off the plane already counts little.
  double kernel_scale_rel = 0.5;
  bool visible_only = true;  // leave out model points facing away from the camera (see above)
  // icp_projective's largest search half-width, pixels; 0..64 (see above). 24: the 4 cm of the
  // first default level at 0.9 m with f = 572 px is 25 px.
  int projective_window_px = 24;
  // Leave out model points the model itself hides at the current pose (under a handle, in a
  // concavity), by the model's own z-buffer on a grid of cells occlusion_cell_m wide (> 0) at the
  // object's depth: a point more than occlusion_tolerance_m (>= 0) plus its slope's span behind its
  // cell's nearest point. Facing the camera is not enough for a concave object: started at its
  // true pose with a 4 cm pair distance, LM-O's holepuncher drifted up to 0.027 d without it (8
  // Kinect views, tests/refine/test_icp.cpp), 0.013 d with it, pulled by the hidden points under its
  // lever paired with the lever (0.15 d with the pixel-alone association).
  bool self_occlusion = true;
  // icp_projective: leave out a model point whose own pixel holds a scene point nearer than it by
  // more than the level's max_distance_m (something in front hides it); it is not a candidate
  // either, so the inlier fraction counts the unhidden points only. Without it the window search
  // pairs a hidden point with the visible part of the object beside the occluder, up to the
  // level's distance away: under a box passing in front, LM-O's ape slid 0.36 d off in one frame
  // (bench/eval_track_clutter, docs/benchmarks.md). Off by default, so that the detection's
  // hypotheses keep their measured ranking; registration::Tracker turns it on.
  bool skip_occluded = false;
  double occlusion_cell_m = 0.01;       // 1 cm: a few of the 2048 surface samples of an LM-O model per cell
  double occlusion_tolerance_m = 0.005;
  // A level ends when an update turns by less than this, radians (0.01 degree), and moves by less
  // than min_translation_step_m (0.02 mm): far below the pose's own noise; both finite and >= 0.
  double min_rotation_step_rad = 2e-4;
  double min_translation_step_m = 2e-5;
  // Fewer pairs than this in an iteration ends the ICP with IcpStatus::too_few_pairs; >= 6 (the
  // pose has 6 degrees of freedom).
  int min_pairs = 30;
  // Throws InvalidArgument naming IcpParams, the field (levels[k].field for a level) and its range.
  void validate() const;
};

enum class IcpStatus {
  converged,       // the last level ended on a step below the convergence steps
  max_iterations,  // the last level used all its iterations (the pose may still be good)
  too_few_pairs,   // an iteration found fewer than min_pairs pairs: the pose is not refined further
  degenerate,      // the normal equations were singular (e.g. one plane seen: it slides along itself)
};
const char* icp_status_name(IcpStatus status);  // "converged", "max_iterations", ...

struct IcpResult {
  IcpStatus status = IcpStatus::too_few_pairs;
  // T_cam_obj refined: the pose after the last successful step (the initial pose when none was).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  int iterations = 0;          // Gauss-Newton steps taken over all levels
  std::size_t pairs = 0;       // pairs of the final system
  std::size_t candidates = 0;  // model points the final system looked at (visible, in the image)
  double inlier_fraction = 0.0;  // pairs / candidates of the final system
  double rms_m = 0.0;            // RMS of the final pairs' point-to-plane residuals, metres
  // sigma^2 H^-1 of the final system, order (omega_x, omega_y, omega_z, v_x, v_y, v_z): rad^2, m^2
  // (the turn about the object's origin and the origin's move, both on the camera axes);
  // valid when has_covariance (a final system with at least min_pairs pairs, not singular).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_covariance = false;
  bool ok() const { return status == IcpStatus::converged || status == IcpStatus::max_iterations; }
};

// Projective association. model: points with unit normals (nx, ny, nz), model frame, metres (e.g.
// model::ObjectModel::surface); scene: the organised cloud of a depth image (depth_to_cloud), camera
// frame, of the camera's size. Throws InvalidArgument for a model without normals or with a
// non-finite point or normal, an empty model, a scene that is not organised or not of the camera's
// size, an invalid camera, an initial pose that is not rigid, or bad params.
IcpResult icp_projective(const PointCloud& model, const PointCloud& scene, const CameraIntrinsics& camera,
                         const Eigen::Isometry3d& T_init, const IcpParams& params = {});

// Nearest-neighbour association in any scene cloud (camera frame), with the caller's tree over it
// (geometry::KdTree(scene), kept for frame after frame of a static scene). A scene without valid
// points gives IcpStatus::too_few_pairs. Throws as above (the scene may be unorganised), and for a
// tree of a different size than the scene's valid points.
IcpResult icp_kdtree(const PointCloud& model, const PointCloud& scene, const geometry::KdTree& scene_tree,
                     const Eigen::Isometry3d& T_init, const IcpParams& params = {});
// The same, building the tree.
IcpResult icp_kdtree(const PointCloud& model, const PointCloud& scene, const Eigen::Isometry3d& T_init,
                     const IcpParams& params = {});

}  // namespace pose6d::refine
