// The model's surface points at a pose against the organised depth (depth_check.hpp).
#include "pose6d/registration/depth_check.hpp"

#include <algorithm>
#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/registration/register_object.hpp"

namespace pose6d::registration {

void DepthCheckParams::validate() const {
  require_param(std::isfinite(noise_at_1m_m) && noise_at_1m_m > 0.0, "DepthCheckParams.noise_at_1m_m", "finite and > 0",
                noise_at_1m_m);
  require_param(std::isfinite(tolerance_sigmas) && tolerance_sigmas > 0.0, "DepthCheckParams.tolerance_sigmas",
                "finite and > 0", tolerance_sigmas);
  require_param(std::isfinite(min_tolerance_m) && min_tolerance_m >= 0.0, "DepthCheckParams.min_tolerance_m",
                "finite and >= 0", min_tolerance_m);
  require_param(outline_window_px >= 0 && outline_window_px <= 8, "DepthCheckParams.outline_window_px", "in [0, 8]",
                outline_window_px);
}

namespace {

// Whether some measured pixel within `r` of (u, v) is at depth z_max or nearer.
bool nearer_within(const PointCloud& cloud, int u, int v, int r, float z_max) {
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  for (int b = std::max(0, v - r); b <= std::min(h - 1, v + r); ++b)
    for (int a = std::max(0, u - r); a <= std::min(w - 1, u + r); ++a) {
      const float z = cloud.z[static_cast<std::size_t>(b) * w + a];
      if (z <= z_max) return true;  // false for NaN (no measurement)
    }
  return false;
}

}  // namespace

DepthCheck check_depth(const PointCloud& model_points, const Eigen::Isometry3d& T_cam_obj, const RegistrationScene& scene,
                       const DepthCheckParams& params) {
  params.validate();
  if (!scene.camera || !scene.cloud.is_organised()) {
    throw InvalidArgument("check_depth: the scene is not a depth frame's (no camera or not organised)");
  }
  if (!model_points.has_normals() || model_points.nx.size() != model_points.size()) {
    throw InvalidArgument("check_depth: the model points have no normals");
  }
  const CameraIntrinsics& cam = *scene.camera;
  const PointCloud& cloud = scene.cloud;
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  const double k = params.tolerance_sigmas * params.noise_at_1m_m;
  const Eigen::Matrix3d R = T_cam_obj.linear();
  const Eigen::Vector3d t = T_cam_obj.translation();

  DepthCheck out;
  for (std::size_t i = 0; i < model_points.size(); ++i) {
    const Eigen::Vector3d p = R * Eigen::Vector3d(model_points.x[i], model_points.y[i], model_points.z[i]) + t;
    const Eigen::Vector3d n = R * Eigen::Vector3d(model_points.nx[i], model_points.ny[i], model_points.nz[i]);
    if (!(p.z() > 0.0) || n.dot(p) >= 0.0) continue;
    const int u = static_cast<int>(std::lround(cam.fx * p.x() / p.z() + cam.cx));
    const int v = static_cast<int>(std::lround(cam.fy * p.y() / p.z() + cam.cy));
    if (u < 0 || v < 0 || u >= w || v >= h) continue;
    ++out.front;
    const std::size_t idx = static_cast<std::size_t>(v) * w + u;
    const float zm = cloud.z[idx];
    if (!std::isfinite(zm)) {
      ++out.unknown;
      continue;
    }
    const double tol = std::max(params.min_tolerance_m, k * p.z() * p.z());
    const double e = zm - p.z();
    if (e < -tol) {
      ++out.occluded;
      continue;
    }
    if (e > tol) {
      const float reach = static_cast<float>(p.z() + tol);
      if (params.outline_window_px > 0 && nearer_within(cloud, u, v, params.outline_window_px, reach))
        ++out.outline;
      else
        ++out.violation;
      continue;
    }
    ++out.agree;
  }
  return out;
}

}  // namespace pose6d::registration
