#include "pose6d/evaluate/box_error.hpp"

#include <algorithm>
#include <cmath>

namespace pose6d {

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

}  // namespace pose6d
