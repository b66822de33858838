#include "pose6d/evaluate/pose_error.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"

namespace pose6d::evaluate {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / M_PI;

// Python's min() over the per-symmetry errors, as the toolkit takes it: the first value stays
// unless a later one is strictly smaller (so a NaN first stays, a NaN later is skipped).
void keep_smaller(double& best, double candidate, bool first) {
  if (first || candidate < best) best = candidate;
}

// numpy's max() over per-point distances: NaN as soon as one distance is NaN.
struct MaxWithNaN {
  double value = 0.0;
  bool nan = false;
  void add(double d) {
    if (std::isnan(d))
      nan = true;
    else
      value = std::max(value, d);
  }
  double result() const { return nan ? kNaN : value; }
};

Eigen::Vector2d project(const CameraIntrinsics& camera, const Eigen::Vector3d& p) {
  return {camera.fx * p.x() / p.z() + camera.cx, camera.fy * p.y() / p.z() + camera.cy};
}

// The estimate's points projected once, reused for every symmetry.
std::vector<Eigen::Vector2d> projected(const Eigen::Isometry3d& T, const CameraIntrinsics& camera,
                                       const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector2d> uv;
  uv.reserve(points.size());
  for (const Eigen::Vector3d& x : points) uv.push_back(project(camera, T * x));
  return uv;
}

// Closest-point distance by trying every estimated point: the definition itself, used when the
// estimate's linear part is too far from a rotation for the k-d tree's bounds to prune well.
double closest_distance_brute_force(const Eigen::Isometry3d& T_est, const std::vector<Eigen::Vector3d>& points,
                                    const Eigen::Vector3d& p) {
  double best2 = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& y : points) best2 = std::min(best2, (T_est * y - p).squaredNorm());
  return std::sqrt(best2);
}

}  // namespace

double add_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model) {
  // T_est x - T_gt x = (R_est - R_gt) x + (t_est - t_gt): one product per point.
  const Eigen::Matrix3d D = T_est.linear() - T_gt.linear();
  const Eigen::Vector3d d = T_est.translation() - T_gt.translation();
  double sum = 0.0;
  for (const Eigen::Vector3d& x : model.eval_points) sum += (D * x + d).norm();
  return sum / static_cast<double>(model.eval_points.size());
}

double adds_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model) {
  const Eigen::Vector3d s = T_est.linear().jacobiSvd().singularValues();  // descending
  if (s(2) > 0.5 * s(0)) return model.eval_tree->mean_closest_distance(T_est, T_gt);
  double sum = 0.0;
  for (const Eigen::Vector3d& x : model.eval_points) sum += closest_distance_brute_force(T_est, model.eval_points, T_gt * x);
  return sum / static_cast<double>(model.eval_points.size());
}

double add_s_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model) {
  return model.symmetric() ? adds_error(T_est, T_gt, model) : add_error(T_est, T_gt, model);
}

double mssd_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const model::ObjectModel& model) {
  double best = kNaN;
  for (std::size_t k = 0; k < model.symmetry_transforms.size(); ++k) {
    const Eigen::Isometry3d T_gt_sym = T_gt * model.symmetry_transforms[k];
    const Eigen::Matrix3d D = T_est.linear() - T_gt_sym.linear();
    const Eigen::Vector3d d = T_est.translation() - T_gt_sym.translation();
    double max2 = 0.0;
    for (const Eigen::Vector3d& x : model.eval_points) max2 = std::max(max2, (D * x + d).squaredNorm());
    keep_smaller(best, std::sqrt(max2), k == 0);
  }
  return best;
}

double mspd_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const CameraIntrinsics& camera,
                  const model::ObjectModel& model) {
  camera.validate();  // fx = 0 would project every point onto the principal point: MSPD 0 for any pose
  const std::vector<Eigen::Vector2d> uv_est = projected(T_est, camera, model.eval_points);
  double best = kNaN;
  for (std::size_t k = 0; k < model.symmetry_transforms.size(); ++k) {
    const Eigen::Isometry3d T_gt_sym = T_gt * model.symmetry_transforms[k];
    MaxWithNaN max;
    for (std::size_t i = 0; i < model.eval_points.size(); ++i) {
      max.add((uv_est[i] - project(camera, T_gt_sym * model.eval_points[i])).norm());
    }
    keep_smaller(best, max.result(), k == 0);
  }
  return best;
}

double projection_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const CameraIntrinsics& camera,
                        const model::ObjectModel& model) {
  camera.validate();  // fx = 0 would project every point onto the principal point: MSPD 0 for any pose
  const std::vector<Eigen::Vector2d> uv_est = projected(T_est, camera, model.eval_points);
  double best = kNaN;
  for (std::size_t k = 0; k < model.symmetry_transforms.size(); ++k) {
    const Eigen::Isometry3d T_gt_sym = T_gt * model.symmetry_transforms[k];
    double sum = 0.0;
    for (std::size_t i = 0; i < model.eval_points.size(); ++i) {
      sum += (uv_est[i] - project(camera, T_gt_sym * model.eval_points[i])).norm();
    }
    keep_smaller(best, sum / static_cast<double>(model.eval_points.size()), k == 0);
  }
  return best;
}

double rotation_error_deg(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt) {
  return rotation_angle_between(R_gt, R_est) * kRadToDeg;
}

double translation_error_m(const Eigen::Vector3d& t_est, const Eigen::Vector3d& t_gt) { return (t_est - t_gt).norm(); }

RotationTranslationError rotation_translation_error(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt,
                                                    const std::vector<Eigen::Isometry3d>& symmetries) {
  if (symmetries.empty()) throw InvalidArgument("rotation_translation_error: the symmetry list is empty");
  RotationTranslationError best;
  for (std::size_t k = 0; k < symmetries.size(); ++k) {
    const Eigen::Isometry3d T_gt_sym = T_gt * symmetries[k];
    const double rotation = rotation_error_deg(T_est.linear(), T_gt_sym.linear());
    if (k == 0 || rotation < best.rotation_deg) {
      best = {rotation, translation_error_m(T_est.translation(), T_gt_sym.translation())};
    }
  }
  return best;
}

bool meets_cm_deg(const RotationTranslationError& error, const CmDegCriterion& criterion) {
  return error.translation_m < criterion.max_translation_m && error.rotation_deg < criterion.max_rotation_deg;
}

}  // namespace pose6d::evaluate
