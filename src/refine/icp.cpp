#include "pose6d/refine/icp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"

namespace pose6d::refine {

const char* robust_kernel_name(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::none:
      return "none";
    case RobustKernel::huber:
      return "huber";
    case RobustKernel::tukey:
      return "tukey";
  }
  return "unknown";
}

const char* icp_status_name(IcpStatus status) {
  switch (status) {
    case IcpStatus::converged:
      return "converged";
    case IcpStatus::max_iterations:
      return "max_iterations";
    case IcpStatus::too_few_pairs:
      return "too_few_pairs";
    case IcpStatus::degenerate:
      return "degenerate";
  }
  return "unknown";
}

void IcpParams::validate() const {
  if (levels.empty()) throw InvalidArgument("IcpParams.levels must hold at least one level, got none");
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const std::string prefix = "IcpParams.levels[" + std::to_string(k) + "].";
    require_param(levels[k].point_stride >= 1, (prefix + "point_stride").c_str(), ">= 1", levels[k].point_stride);
    require_param(std::isfinite(levels[k].max_distance_m) && levels[k].max_distance_m > 0.0,
                  (prefix + "max_distance_m").c_str(), "finite and > 0", levels[k].max_distance_m);
    require_param(levels[k].max_iterations >= 1, (prefix + "max_iterations").c_str(), ">= 1",
                  levels[k].max_iterations);
  }
  require_param(kernel == RobustKernel::none || kernel == RobustKernel::huber || kernel == RobustKernel::tukey,
                "IcpParams.kernel", "none, huber or tukey", static_cast<int>(kernel));
  require_param(std::isfinite(kernel_scale_rel) && kernel_scale_rel > 0.0 && kernel_scale_rel <= 10.0,
                "IcpParams.kernel_scale_rel", "in (0, 10]", kernel_scale_rel);
  require_param(std::isfinite(min_rotation_step_rad) && min_rotation_step_rad >= 0.0,
                "IcpParams.min_rotation_step_rad", "finite and >= 0", min_rotation_step_rad);
  require_param(std::isfinite(min_translation_step_m) && min_translation_step_m >= 0.0,
                "IcpParams.min_translation_step_m", "finite and >= 0", min_translation_step_m);
  require_param(std::isfinite(occlusion_cell_m) && occlusion_cell_m > 0.0, "IcpParams.occlusion_cell_m",
                "finite and > 0", occlusion_cell_m);
  require_param(std::isfinite(occlusion_tolerance_m) && occlusion_tolerance_m >= 0.0,
                "IcpParams.occlusion_tolerance_m", "finite and >= 0", occlusion_tolerance_m);
  require_param(projective_window_px >= 0 && projective_window_px <= 64, "IcpParams.projective_window_px",
                "in [0, 64]", projective_window_px);
  require_param(min_pairs >= 6, "IcpParams.min_pairs", ">= 6", min_pairs);
}

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

void check_model(const PointCloud& model, const char* who) {
  if (model.empty()) throw InvalidArgument(std::string(who) + ": the model has no points");
  if (!model.has_normals() || model.nx.size() != model.size() || model.ny.size() != model.size() ||
      model.nz.size() != model.size()) {
    throw InvalidArgument(std::string(who) +
                          ": the model points need unit normals (nx, ny, nz), e.g. model::ObjectModel::surface");
  }
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!model.valid(i) || !std::isfinite(model.nx[i]) || !std::isfinite(model.ny[i]) || !std::isfinite(model.nz[i])) {
      throw InvalidArgument(std::string(who) + ": model point " + std::to_string(i) + " or its normal is not finite");
    }
  }
}

void check_pose(const Eigen::Isometry3d& T, const char* who) {
  if (!T.matrix().allFinite() || !is_rotation(T.linear(), 1e-6)) {
    throw InvalidArgument(std::string(who) + ": the initial pose must be rigid (a rotation and a finite translation)");
  }
}

double kernel_weight(RobustKernel kernel, double r, double c) {
  const double a = std::abs(r);
  switch (kernel) {
    case RobustKernel::none:
      return 1.0;
    case RobustKernel::huber:
      return a <= c ? 1.0 : c / a;
    case RobustKernel::tukey: {
      if (a >= c) return 0.0;
      const double u = 1.0 - (r / c) * (r / c);
      return u * u;
    }
  }
  return 1.0;
}

// The model's own z-buffer at the current pose, on a grid of directions (x / z, y / z) with cells
// `cell_m` wide at the object's depth: the nearest facing model point per cell. A model point is
// hidden by the model itself (under a handle, inside a concavity) when it lies behind its cell's
// nearest point by more than the tolerance plus what its own slope spans across a cell
// (cell_m tan(theta), theta its angle to the ray, tan capped at 3: 72 degrees). All model points
// fill it, whatever the level's stride, so that the front surface covers every cell.
class SelfOcclusion {
 public:
  void build(const PointCloud& model, const Eigen::Isometry3d& T, double cell_m, double tolerance_m) {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    tolerance_m_ = tolerance_m;
    cell_m_ = cell_m;
    cell_ = cell_m / std::max(t.z(), 0.05);  // in x / z units at the object's depth
    points_.clear();
    bool first = true;
    for (std::size_t i = 0; i < model.size(); ++i) {
      const Eigen::Vector3d p = R * Eigen::Vector3d(model.x[i], model.y[i], model.z[i]) + t;
      const Eigen::Vector3d n = R * Eigen::Vector3d(model.nx[i], model.ny[i], model.nz[i]);
      if (!(p.z() > 0.0) || n.dot(p) >= 0.0) continue;
      const long cu = cell_of(p.x() / p.z());
      const long cv = cell_of(p.y() / p.z());
      points_.push_back({cu, cv, p.z()});
      if (first || cu < u0_) u0_ = cu;
      if (first || cv < v0_) v0_ = cv;
      if (first || cu > u1_) u1_ = cu;
      if (first || cv > v1_) v1_ = cv;
      first = false;
    }
    if (first) {
      u0_ = v0_ = 0;
      u1_ = v1_ = -1;
    }
    width_ = u1_ - u0_ + 1;
    nearest_.assign(static_cast<std::size_t>(std::max(0L, width_ * (v1_ - v0_ + 1))),
                    std::numeric_limits<double>::infinity());
    for (const Cell& c : points_) {
      double& z = nearest_[static_cast<std::size_t>((c.v - v0_) * width_ + (c.u - u0_))];
      z = std::min(z, c.z);
    }
  }
  // p, n in the camera frame, n facing the camera.
  bool hidden(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const {
    const long cu = cell_of(p.x() / p.z());
    const long cv = cell_of(p.y() / p.z());
    if (cu < u0_ || cu > u1_ || cv < v0_ || cv > v1_) return false;
    const double nearest = nearest_[static_cast<std::size_t>((cv - v0_) * width_ + (cu - u0_))];
    const double cos_theta = std::abs(n.dot(p)) / p.norm();
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double tan_theta = std::min(3.0, sin_theta / std::max(cos_theta, 1e-6));
    return p.z() > nearest + tolerance_m_ + cell_m_ * tan_theta;
  }

 private:
  struct Cell {
    long u, v;
    double z;
  };
  long cell_of(double a) const { return static_cast<long>(std::floor(a / cell_)); }
  std::vector<Cell> points_;
  std::vector<double> nearest_;
  double cell_ = 1.0, cell_m_ = 0.01, tolerance_m_ = 0.005;
  long u0_ = 0, v0_ = 0, u1_ = -1, v1_ = -1, width_ = 0;
};

// The normal equations of one iteration.
struct System {
  Matrix6d H = Matrix6d::Zero();  // sum w J^T J
  Vector6d g = Vector6d::Zero();  // sum w J^T r
  double weighted_sq = 0.0;       // sum w r^2
  double plain_sq = 0.0;          // sum r^2
  double weight_sum = 0.0;
  std::size_t pairs = 0;
  std::size_t candidates = 0;
};

// The ICP loop, whatever the association: associate(p_cam, q) finds the scene point paired with the
// transformed model point (false: none), and returns through `in_view` whether the point was a
// candidate at all (for the projective variant: inside the image).
template <class Associate>
IcpResult run_icp(const PointCloud& model, const Eigen::Isometry3d& T_init, const IcpParams& params,
                  Associate associate) {
  IcpResult result;
  result.T = T_init;
  Eigen::Isometry3d T = T_init;
  System last;
  bool have_last = false;
  SelfOcclusion occlusion;
  for (const IcpLevel& level : params.levels) {
    const double max_sq = level.max_distance_m * level.max_distance_m;
    const double c = params.kernel_scale_rel * level.max_distance_m;
    bool level_converged = false;
    for (int iteration = 0; iteration < level.max_iterations; ++iteration) {
      const Eigen::Matrix3d R = T.linear();
      const Eigen::Vector3d t = T.translation();  // the object's origin: the centre of the step's turn
      System s;
      if (params.self_occlusion) occlusion.build(model, T, params.occlusion_cell_m, params.occlusion_tolerance_m);
      for (std::size_t i = 0; i < model.size(); i += static_cast<std::size_t>(level.point_stride)) {
        const Eigen::Vector3d p = R * Eigen::Vector3d(model.x[i], model.y[i], model.z[i]) + t;
        const Eigen::Vector3d n = R * Eigen::Vector3d(model.nx[i], model.ny[i], model.nz[i]);
        if (params.visible_only && n.dot(p) >= 0.0) continue;  // faces away from the camera
        if (params.self_occlusion && occlusion.hidden(p, n)) continue;
        Eigen::Vector3d q = Eigen::Vector3d::Zero();  // zero: GCC -O1 (the sanitizer builds) cannot see associate sets it whenever it pairs
        bool in_view = false;
        const bool paired = associate(p, level.max_distance_m, q, in_view);
        if (in_view) ++s.candidates;
        if (!paired) continue;
        const Eigen::Vector3d d = p - q;
        if (d.squaredNorm() > max_sq) continue;
        const double r = n.dot(d);
        const double w = kernel_weight(params.kernel, r, c);
        ++s.pairs;
        s.plain_sq += r * r;
        if (w <= 0.0) continue;
        Vector6d J;
        J.head<3>() = (q - t).cross(n);
        J.tail<3>() = n;
        s.H.selfadjointView<Eigen::Upper>().rankUpdate(J, w);
        s.g += w * r * J;
        s.weighted_sq += w * r * r;
        s.weight_sum += w;
      }
      if (s.pairs < static_cast<std::size_t>(params.min_pairs)) {
        result.status = IcpStatus::too_few_pairs;
        result.T = T;
        result.pairs = s.pairs;
        result.candidates = s.candidates;
        return result;
      }
      s.H = s.H.selfadjointView<Eigen::Upper>();
      const Eigen::LDLT<Matrix6d> ldlt(s.H);
      const Vector6d delta = ldlt.solve(-s.g);
      // Singular: H has a (near) zero pivot, or the step is not finite.
      const double largest = s.H.diagonal().maxCoeff();
      if (ldlt.info() != Eigen::Success || !delta.allFinite() || !(ldlt.vectorD().minCoeff() > 1e-12 * largest)) {
        result.status = IcpStatus::degenerate;
        result.T = T;
        result.pairs = s.pairs;
        result.candidates = s.candidates;
        return result;
      }
      // The step: turn by omega about the object's origin t (the rotation exact, by angle-axis), then
      // move by v: p -> R_omega (p - t) + t + v.
      const Eigen::Vector3d omega = delta.head<3>();
      const double angle = omega.norm();
      Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
      if (angle > 0.0) turn = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
      T.linear() = turn * R;
      T.translation() = t + delta.tail<3>();
      // Keep R orthonormal over many small steps.
      T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
      ++result.iterations;
      last = s;
      have_last = true;
      if (angle < params.min_rotation_step_rad && delta.tail<3>().norm() < params.min_translation_step_m) {
        level_converged = true;
        break;
      }
    }
    result.status = level_converged ? IcpStatus::converged : IcpStatus::max_iterations;
  }
  result.T = T;
  if (have_last) {
    result.pairs = last.pairs;
    result.candidates = last.candidates;
    result.inlier_fraction =
        last.candidates > 0 ? static_cast<double>(last.pairs) / static_cast<double>(last.candidates) : 0.0;
    result.rms_m = std::sqrt(last.plain_sq / static_cast<double>(last.pairs));
    // sigma^2 from the weighted residuals over the effective number of pairs (sum of weights).
    if (last.weight_sum > 6.0) {
      const double sigma_sq = last.weighted_sq / (last.weight_sum - 6.0);
      const Matrix6d inverse = last.H.ldlt().solve(Matrix6d::Identity());
      if (inverse.allFinite()) {
        result.covariance = sigma_sq * 0.5 * (inverse + inverse.transpose());
        result.has_covariance = true;
      }
    }
  }
  return result;
}

}  // namespace

IcpResult icp_projective(const PointCloud& model, const PointCloud& scene, const CameraIntrinsics& camera,
                         const Eigen::Isometry3d& T_init, const IcpParams& params) {
  params.validate();
  camera.validate();
  check_model(model, "icp_projective");
  check_pose(T_init, "icp_projective");
  if (!scene.is_organised() || camera.width <= 0 || camera.height <= 0 ||
      scene.width != static_cast<std::uint32_t>(camera.width) ||
      scene.height != static_cast<std::uint32_t>(camera.height) ||
      scene.size() != static_cast<std::size_t>(scene.width) * scene.height) {
    throw InvalidArgument("icp_projective: the scene must be an organised cloud of the camera's size (" +
                          std::to_string(camera.width) + " x " + std::to_string(camera.height) + "), got " +
                          std::to_string(scene.width) + " x " + std::to_string(scene.height));
  }
  const double fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  const int width = camera.width, height = camera.height;
  const int window_px = params.projective_window_px;
  return run_icp(model, T_init, params,
                 [&](const Eigen::Vector3d& p, double max_distance_m, Eigen::Vector3d& q, bool& in_view) {
    if (!(p.z() > 0.0)) return false;
    // Pixel centres are at integer coordinates (depth_projection.hpp): the nearest pixel.
    const double uf = std::floor(fx * p.x() / p.z() + cx + 0.5);
    const double vf = std::floor(fy * p.y() / p.z() + cy + 0.5);
    if (!(uf >= 0.0 && vf >= 0.0 && uf < width && vf < height)) return false;
    const int u = static_cast<int>(uf), v = static_cast<int>(vf);
    if (params.skip_occluded) {  // a nearer surface at the point's own pixel hides it (NaN: no measurement, not hidden)
      const float own_z = scene.z[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
      if (own_z < static_cast<float>(p.z() - max_distance_m)) return false;
    }
    in_view = true;
    // The valid scene point nearest to p among the pixels of the window, sampled on a grid of at
    // most 7 x 7, then refined around the best by its 8 neighbours at half the grid's spacing, a
    // quarter, ..., one pixel.
    const int radius = std::min(window_px, static_cast<int>(std::ceil(fx * max_distance_m / p.z())));
    const int step = std::max(1, (radius + 2) / 3);
    const Eigen::Vector3f pf = p.cast<float>();
    float best = std::numeric_limits<float>::infinity();
    int best_u = -1, best_v = -1;
    auto pixel = [&](int a, int b) {
      return static_cast<std::size_t>(b) * static_cast<std::size_t>(width) + static_cast<std::size_t>(a);
    };
    auto visit = [&](int a, int b) {
      if (a < 0 || b < 0 || a >= width || b >= height) return;
      const std::size_t index = pixel(a, b);
      const float dx = scene.x[index] - pf.x(), dy = scene.y[index] - pf.y(), dz = scene.z[index] - pf.z();
      const float d = dx * dx + dy * dy + dz * dz;  // NaN for an invalid point: never < best
      if (!(d < best)) return;
      best = d;
      best_u = a;
      best_v = b;
    };
    // The pixel itself first: inside the object's silhouette it is near enough, and the search is
    // only needed where it is not (past the silhouette, in a hole).
    visit(u, v);
    if (!(best <= static_cast<float>(max_distance_m * max_distance_m))) {
      for (int dv = -(radius / step) * step; dv <= radius; dv += step) {
        for (int du = -(radius / step) * step; du <= radius; du += step) visit(u + du, v + dv);
      }
      if (best_u < 0) return false;
      for (int fine = step / 2; fine >= 1; fine /= 2) {  // 8 neighbours at half the spacing, ..., 1 px
        const int cu = best_u, cv = best_v;
        for (int dv = -fine; dv <= fine; dv += fine) {
          for (int du = -fine; du <= fine; du += fine) visit(cu + du, cv + dv);
        }
      }
    }
    if (best_u < 0) return false;
    const std::size_t index = pixel(best_u, best_v);
    q = Eigen::Vector3d(scene.x[index], scene.y[index], scene.z[index]);
    return true;
  });
}

IcpResult icp_kdtree(const PointCloud& model, const PointCloud& scene, const geometry::KdTree& scene_tree,
                     const Eigen::Isometry3d& T_init, const IcpParams& params) {
  params.validate();
  check_model(model, "icp_kdtree");
  check_pose(T_init, "icp_kdtree");
  const std::size_t valid = scene.count_valid();
  if (scene_tree.size() != valid) {
    throw InvalidArgument("icp_kdtree: the tree indexes " + std::to_string(scene_tree.size()) +
                          " points but the scene has " + std::to_string(valid) +
                          " valid points (build it as KdTree(scene))");
  }
  if (valid == 0) {
    IcpResult none;
    none.T = T_init;
    return none;  // too_few_pairs: nothing to pair with
  }
  return run_icp(model, T_init, params, [&](const Eigen::Vector3d& p, double, Eigen::Vector3d& q, bool& in_view) {
    in_view = true;
    const geometry::KdTree::Neighbour nearest = scene_tree.nearest(p.cast<float>());
    q = Eigen::Vector3d(scene.x[nearest.index], scene.y[nearest.index], scene.z[nearest.index]);
    return true;
  });
}

IcpResult icp_kdtree(const PointCloud& model, const PointCloud& scene, const Eigen::Isometry3d& T_init,
                     const IcpParams& params) {
  params.validate();
  const geometry::KdTree tree(scene);
  return icp_kdtree(model, scene, tree, T_init, params);
}

}  // namespace pose6d::refine
