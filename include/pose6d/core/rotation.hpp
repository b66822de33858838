#pragma once
// Rotation parameterisations used at the human-facing edge (DESIGN.md):
// - Euler X-Y-Z, R = Rx(phi) Ry(theta) Rz(psi), [PointNetGrasp] eq. 2.3-2.5 (angles in radians);
// - unit quaternions (w, x, y, z), [Deep3DPose] eq. 3.15.
#include <Eigen/Core>

namespace pose6d {

// pi to double precision (C++17 has no std::numbers::pi).
inline constexpr double kPi = 3.14159265358979323846;

struct EulerXYZ {
  double phi = 0.0;    // about x, radians
  double theta = 0.0;  // about y, radians, in [-pi/2, pi/2]
  double psi = 0.0;    // about z, radians
};

// [PointNetGrasp] eq. 2.5.
Eigen::Matrix3d rotation_from_euler_xyz(const EulerXYZ& e);
// The inverse of eq. 2.5, with phi, psi in (-pi, pi]. At the singularity theta = +-pi/2 (gimbal
// lock, |R(0,2)| = 1) only phi +- psi is determined: psi is set to 0 and phi carries the rotation.
// Throws InvalidArgument if R is not a rotation (see is_rotation).
EulerXYZ euler_xyz_from_rotation(const Eigen::Matrix3d& R);

// [Deep3DPose] eq. 3.15 for q = (w, x, y, z); q is normalised first. Throws InvalidArgument if q has
// zero or non-finite norm.
Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& wxyz);
// Unit quaternion (w, x, y, z) with w >= 0 (q and -q are the same rotation; this picks one),
// by Shepperd's method (numerically stable for every rotation, including 180 degrees).
// Throws InvalidArgument if R is not a rotation.
Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& R);

// True when R is orthonormal with determinant +1, each entry of R^T R - I within tol.
bool is_rotation(const Eigen::Matrix3d& R, double tol = 1e-6);
// The rotation nearest to M in the Frobenius norm (SVD, determinant forced to +1).
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

// Angle of the relative rotation A^T B, radians in [0, pi] (atan2 of its sine and cosine parts).
double rotation_angle_between(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

}  // namespace pose6d
