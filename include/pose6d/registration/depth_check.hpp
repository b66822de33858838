#pragma once
// The model's surface points at a pose, checked against the organised depth they project into: the
// counts that the registration score (register_object.hpp, score_hypothesis) is made of.
//
// Each model point p with its unit normal n (model frame; RegistrationModel::icp_points, 2048
// surface samples of an LM-O model) goes to the camera frame, p' = T p, n' = R n. Points facing away
// from the camera (n' . p' >= 0) and points projecting outside the image are not looked at; the
// rest are the `front` points. At its pixel, z_m the measured depth and z' = p'_z the point's, with
// tol = max(min_tolerance_m, tolerance_sigmas * noise_at_1m_m * z'^2) (the depth noise grows with
// the square of the distance, as VerifyParams's tolerance), a front point is:
//   unknown    no measurement at its pixel
//   occluded   z_m < z' - tol: a nearer surface hides it; neither for nor against the pose
//   violation  z_m > z' + tol at its pixel AND at every measured pixel within outline_window_px:
//              a free-space violation, the camera saw through where the model would stand
//   outline    z_m > z' + tol at its pixel, but some pixel within the window measures z' + tol
//              or nearer: the point sits at a depth edge (the Kinect's outline pixels belong to
//              the background, so a right pose loses its silhouette there); neither for nor against
//   agree      |z_m - z'| <= tol
// Measured and left out (docs/benchmarks.md, "The score: free space, the ICP fit and the votes"):
// a normal-agreement test on the agreeing points and a penalty for points lying on the removed
// support planes, facing as they do, ranked worse on the tuning frames (the plane penalty hit
// right poses too: the glue lying flat has hundreds of its points in a removed plane's band).
// [MixedDL] checks a registered model against the depth the same way (per point), [BOP]'s VSD
// counts hidden parts as neither right nor wrong; verify.hpp renders the mesh for such counts per
// pixel (about 1.4 ms a hypothesis), where this looks up one pixel per point.
#include <Eigen/Geometry>
#include <cstddef>

#include "pose6d/core/point_cloud.hpp"

namespace pose6d::registration {

struct RegistrationScene;

struct DepthCheckParams {
  // Depth noise at 1 m, metres (> 0), sigma(z) = noise_at_1m_m z^2: the Kinect v1's 1.4 mm
  // (Khoshelham & Oude Elberink 2012), as VerifyParams.
  double noise_at_1m_m = 0.0015;
  double tolerance_sigmas = 3.0;   // the tolerance in sigmas (> 0)
  // Its floor, metres (>= 0): a mesh scanned with mm errors, ICP's residual. 5 mm: 1 cm ranked worse
  // on the clutter benchmark's tuning frames (recall 0.862 against 0.884, docs/benchmarks.md).
  double min_tolerance_m = 0.005;
  // Half-width of the window, pixels, in which a nearer measurement turns a violation into an
  // outline point; 0..8 (0: the pixel alone).
  // 2: 4 ranked worse on the tuning frames (recall 0.854 against 0.884), 0 (outline points counted as
  // violations) too (0.877, and the real LM-O frame lost two of its five objects).
  int outline_window_px = 2;
  // Throws InvalidArgument naming DepthCheckParams, the field and its allowed range.
  void validate() const;
};

struct DepthCheck {
  std::size_t front = 0;     // model points facing the camera inside the image
  std::size_t unknown = 0;   // ... without a measurement
  std::size_t occluded = 0;  // ... hidden by a nearer surface
  std::size_t violation = 0, outline = 0, agree = 0;
  // agree + violation: the points the depth can judge (not hidden, measured, off the outlines).
  std::size_t judged() const { return agree + violation; }
};

// The counts for `model_points` (with unit normals, model frame) at T_cam_obj in `scene`, which
// must be a depth frame's (organised, with its camera). Throws InvalidArgument for a scene without
// a camera, model points without normals, or bad params.
DepthCheck check_depth(const PointCloud& model_points, const Eigen::Isometry3d& T_cam_obj, const RegistrationScene& scene,
                       const DepthCheckParams& params = {});

}  // namespace pose6d::registration
