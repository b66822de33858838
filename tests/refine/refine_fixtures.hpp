#pragma once
// Shared inputs of the refine tests: the LM-O models (loaded once per test program), seeded random
// rotations and perturbations, and the test's own pose errors (computed here, not by the code under
// test).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>

#include "lmo_scenes.hpp"  // lmo_models, lmo_camera, random_rotation, random_view, rendered_depth

namespace pose6d::test {

inline Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v(g(rng), g(rng), g(rng));
  return v.normalized();
}

// T turned by `angle_rad` about a random axis through its own origin and moved by `shift_m` in a
// random direction.
inline Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, double angle_rad, double shift_m, std::mt19937_64& rng) {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(angle_rad, random_unit(rng)).toRotationMatrix() * T.linear();
  out.translation() += shift_m * random_unit(rng);
  return out;
}

// The angle of R_a^T R_b in degrees, from the trace.
inline double angle_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a.transpose() * b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

}  // namespace pose6d::test
