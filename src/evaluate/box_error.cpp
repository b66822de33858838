#include "pose6d/evaluate/box_error.hpp"

#include <algorithm>
#include <cmath>

#include "pose6d/core/error.hpp"

namespace pose6d::evaluate {

RestingFootprint resting_footprint(const Eigen::Isometry3d& T_frame_obj, const Eigen::Vector3d& size_m,
                                   const Eigen::Vector3d& up) {
  const Eigen::Matrix3d R = T_frame_obj.linear();
  int vertical = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(R.col(a).dot(up)) > std::abs(R.col(vertical).dot(up))) vertical = a;
  const int a = (vertical + 1) % 3, b = (vertical + 2) % 3;
  const int longer = size_m[a] >= size_m[b] ? a : b, shorter = longer == a ? b : a;
  RestingFootprint f;
  f.length_axis = R.col(longer);
  f.length = size_m[longer];
  f.width = size_m[shorter];
  f.height = size_m[vertical];
  return f;
}

double footprint_yaw_error_deg(const Eigen::Vector3d& estimated_x, const RestingFootprint& truth, const Eigen::Vector3d& up,
                               double square_tolerance_m) {
  const Eigen::Vector3d e = (estimated_x - estimated_x.dot(up) * up).normalized();
  const Eigen::Vector3d g = (truth.length_axis - truth.length_axis.dot(up) * up).normalized();
  const double angle = std::atan2(e.cross(g).dot(up), e.dot(g)) * 180.0 / M_PI;  // (-180, 180]
  const double period = std::abs(truth.length - truth.width) <= square_tolerance_m ? 90.0 : 180.0;
  const double folded = std::fmod(std::abs(angle), period);
  return std::min(folded, period - folded);
}

double plane_normal_error_deg(const Eigen::Vector3d& estimated_normal, const Eigen::Vector3d& true_normal) {
  // atan2(|a x b|, |a . b|) rather than acos(|a . b|): acos is ill-conditioned near 1, and a float
  // unit normal's dot product can exceed 1, which a clamp then reports as exactly 0.
  const Eigen::Vector3d a = estimated_normal.normalized(), b = true_normal.normalized();
  return std::atan2(a.cross(b).norm(), std::abs(a.dot(b))) * 180.0 / M_PI;
}

std::vector<BoxMatch> match_boxes(const std::vector<Eigen::Isometry3d>& located, const std::vector<TruthBox>& truth,
                                  const Eigen::Vector3d& up_cam) {
  if (truth.empty()) throw InvalidArgument("match_boxes: no ground-truth box to match against");
  std::vector<BoxMatch> matches;
  for (const Eigen::Isometry3d& T : located) {
    BoxMatch m;
    m.centre_error_m = 1e300;
    for (std::size_t g = 0; g < truth.size(); ++g) {
      const double d = (truth[g].T_cam_obj.translation() - T.translation()).norm();
      if (d < m.centre_error_m) m.centre_error_m = d, m.truth = g;
    }
    const RestingFootprint f = resting_footprint(truth[m.truth].T_cam_obj, truth[m.truth].size_m, up_cam);
    m.yaw_error_deg = footprint_yaw_error_deg(T.linear().col(0), f, up_cam);
    matches.push_back(m);
  }
  return matches;
}

}  // namespace pose6d::evaluate
