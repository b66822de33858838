#pragma once
// VSD, the visible surface discrepancy (Hodan, Michel et al., ECCV'18; bop_toolkit_lib/pose_error.py
// vsd with cost_type "step", visibility.py with visib_mode "bop19"). The model is rendered in both
// poses with pose6d's own CPU renderer (synth/renderer.hpp); the toolkit renders with OpenGL, so
// the silhouettes can differ along their borders by the rasterisation rules, and VSD with them.
#include <Eigen/Geometry>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/mesh.hpp"
#include "pose6d/synth/renderer.hpp"

namespace pose6d::evaluate {

// BOP19 parameters (scripts/eval_bop19_pose.py).
struct VsdParams {
  // Tolerance of the visibility test, metres: vsd_deltas is 15 mm for LM-O and every BOP19 dataset
  // except ITODD (5 mm).
  double delta_m = 0.015;
  // Misalignment tolerances tau, fractions of the object diameter: np.arange(0.05, 0.51, 0.05).
  std::vector<double> taus{0.05, 0.1, 0.15000000000000002, 0.2, 0.25, 0.3, 0.35000000000000003, 0.4, 0.45, 0.5};

  // Throws InvalidArgument naming the field: delta_m finite and >= 0, taus non-empty with every
  // value finite and > 0.
  void validate() const;
};

// One VSD error per tau, each in [0, 1]. depth_test_m is the test depth image in metres (0 = no
// measurement), of the camera's size; the mesh is in metres in the model frame.
// With the distance images D (distance from the camera centre, from depth and K) of the test image,
// of the model rendered at T_gt and at T_est:
//   visib_gt  = (D_gt - D_test <= delta or D_test = 0) and D_gt > 0
//   visib_est = ((D_est - D_test <= delta or D_test = 0) and D_est > 0) or (visib_gt and D_est > 0)
//   e(tau)    = (#{inter : |D_gt - D_est| / diameter >= tau} + #union - #inter) / #union, 1 if the
//               union is empty.
// Throws InvalidArgument for a depth image whose size is not the camera's, a diameter not > 0, what
// params.validate() rejects, and whatever Renderer::render_depth refuses (a pose that is not a rotation within 0.02, ...).
std::vector<double> vsd_errors(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt,
                               const Image<float>& depth_test_m, const CameraIntrinsics& camera,
                               const TriangleMesh& mesh, double diameter_m, synth::Renderer& renderer,
                               const VsdParams& params);

// misc.overlapping_sphere_projections: whether the image discs of two spheres of the given radius
// centred at p1 and p2 (camera frame) overlap, approximately: false when either centre has z = 0,
// else |pi(p1) - pi(p2)| < radius (1 / z1 + 1 / z2) in normalised image coordinates. The toolkit
// skips VSD (error 1 at every tau) for estimates where this is false.
bool sphere_projections_overlap(double radius, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

}  // namespace pose6d::evaluate
