#include "pose6d/evaluate/vsd.hpp"

#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::evaluate {

namespace {

// misc.depth_im_to_dist_im_fast: the distance from the camera centre of the point seen at each
// pixel, sqrt(X^2 + Y^2 + Z^2) with X = (u - cx) Z / fx, Y = (v - cy) Z / fy; 0 where Z = 0.
std::vector<double> distance_image(const Image<float>& depth_m, const CameraIntrinsics& camera) {
  std::vector<double> dist(depth_m.data.size());
  for (int v = 0; v < depth_m.height; ++v) {
    const double y = (v - camera.cy) / camera.fy;
    for (int u = 0; u < depth_m.width; ++u) {
      const double x = (u - camera.cx) / camera.fx;
      const double z = depth_m.at(u, v);
      dist[static_cast<std::size_t>(v) * depth_m.width + u] = std::sqrt((x * z) * (x * z) + (y * z) * (y * z) + z * z);
    }
  }
  return dist;
}

}  // namespace

void VsdParams::validate() const {
  require_param(std::isfinite(delta_m) && delta_m >= 0.0, "VsdParams.delta_m", "finite and >= 0", delta_m);
  require_positive_list(taus, "VsdParams.taus");
}

std::vector<double> vsd_errors(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt,
                               const Image<float>& depth_test_m, const CameraIntrinsics& camera,
                               const TriangleMesh& mesh, double diameter_m, synth::Renderer& renderer,
                               const VsdParams& params) {
  if (depth_test_m.width != camera.width || depth_test_m.height != camera.height) {
    throw InvalidArgument("vsd_errors: the depth image is " + std::to_string(depth_test_m.width) + "x" +
                          std::to_string(depth_test_m.height) + ", the camera " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height));
  }
  if (!(diameter_m > 0.0)) throw InvalidArgument("vsd_errors: the diameter must be > 0");
  params.validate();

  Image<float> depth;
  renderer.render_depth(camera, synth::RenderObject{&mesh, T_est, std::nullopt}, depth);
  const std::vector<double> dist_est = distance_image(depth, camera);
  renderer.render_depth(camera, synth::RenderObject{&mesh, T_gt, std::nullopt}, depth);
  const std::vector<double> dist_gt = distance_image(depth, camera);
  const std::vector<double> dist_test = distance_image(depth_test_m, camera);

  // visibility.py, visib_mode "bop19": missing depth counts as visible.
  long union_count = 0;
  long inter_count = 0;
  std::vector<double> dists;  // |D_gt - D_est| / diameter on the intersection
  for (std::size_t i = 0; i < dist_test.size(); ++i) {
    const bool visib_gt = (dist_gt[i] - dist_test[i] <= params.delta_m || dist_test[i] == 0.0) && dist_gt[i] > 0.0;
    const bool visib_est =
        ((dist_est[i] - dist_test[i] <= params.delta_m || dist_test[i] == 0.0) && dist_est[i] > 0.0) ||
        (visib_gt && dist_est[i] > 0.0);
    if (visib_gt || visib_est) ++union_count;
    if (visib_gt && visib_est) {
      ++inter_count;
      dists.push_back(std::abs(dist_gt[i] - dist_est[i]) / diameter_m);
    }
  }
  std::vector<double> errors;
  for (double tau : params.taus) {
    if (union_count == 0) {
      errors.push_back(1.0);
      continue;
    }
    long costs = 0;
    for (double d : dists) costs += d >= tau ? 1 : 0;  // the "step" cost
    errors.push_back(static_cast<double>(costs + union_count - inter_count) / static_cast<double>(union_count));
  }
  return errors;
}

bool sphere_projections_overlap(double radius, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  if (p1.z() == 0.0 || p2.z() == 0.0) return false;
  const Eigen::Vector2d proj1 = p1.head<2>() / p1.z();
  const Eigen::Vector2d proj2 = p2.head<2>() / p2.z();
  return (proj1 - proj2).norm() < radius * (1.0 / p1.z() + 1.0 / p2.z());
}

}  // namespace pose6d::evaluate
