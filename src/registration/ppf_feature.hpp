#pragma once
// The point-pair feature of [Drost10] eq. 1 and its rotation angle alpha, shared by the model table
// (ppf_model.cpp) and the scene matcher (ppf_match.cpp) so that both quantise exactly alike.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace pose6d::registration::detail {

constexpr float kPi = 3.14159265358979323846f;

// T moving p to the origin and turning n onto +x (a unit n).
inline Eigen::Isometry3f to_local_frame(const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = Eigen::Quaternionf::FromTwoVectors(n, Eigen::Vector3f::UnitX()).toRotationMatrix();
  T.translation() = -(T.linear() * p);
  return T;
}

// atan2(y, x) to within 1e-5 rad (a minimax polynomial in the octant, then the quadrant's
// symmetry), a tenth of libm's time; the features and alpha are quantised in 12-degree bins, and the
// model and the scene share it, so both sides bin alike.
inline float fast_atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0.0f) return 0.0f;
  const float t = lo / hi, t2 = t * t;
  float a = ((((-0.0134804f * t2 + 0.0574773f) * t2 - 0.1212390f) * t2 + 0.1956359f) * t2 - 0.3329946f) * t2 * t + t;
  if (ay > ax) a = 0.5f * kPi - a;
  if (x < 0.0f) a = kPi - a;
  return y < 0.0f ? -a : a;
}

// alpha: the turn about x that brings v (a pair's second point in its first point's local frame)
// into the half plane {y > 0, z = 0}: R_x(alpha) v = (v_x, |(v_y, v_z)|, 0).
inline float pair_alpha(const Eigen::Vector3f& v_local) { return fast_atan2(-v_local.z(), v_local.y()); }

// The continuous feature in bin units: (|d| / step, three angles / angle step).
struct FeatureBins {
  float f[4];
};

// The angle of two unit vectors from their cosine, as atan2(sin, cos): fast_atan2's accuracy, where
// acosf was a third of the matching's time.
inline float angle_between_unit(float cosine) {
  const float c = std::clamp(cosine, -1.0f, 1.0f);
  return fast_atan2(std::sqrt(1.0f - c * c), c);
}

// d = p2 - p1 with length dist > 0.
inline FeatureBins feature_bins(const Eigen::Vector3f& n1, const Eigen::Vector3f& n2, const Eigen::Vector3f& d,
                                float dist, float inv_distance_step, float inv_angle_step) {
  const Eigen::Vector3f u = d / dist;
  FeatureBins b;
  b.f[0] = dist * inv_distance_step;
  b.f[1] = angle_between_unit(n1.dot(u)) * inv_angle_step;
  b.f[2] = angle_between_unit(n2.dot(u)) * inv_angle_step;
  b.f[3] = angle_between_unit(n1.dot(n2)) * inv_angle_step;
  return b;
}

// The key of integer bins (each in [0, bins of its dimension)).
inline int feature_key(int d, int a1, int a2, int a3, int angle_bins) {
  return ((d * angle_bins + a1) * angle_bins + a2) * angle_bins + a3;
}

}  // namespace pose6d::registration::detail
