#include "pose6d/core/rotation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "pose6d/core/error.hpp"

namespace pose6d {

namespace {

void require_rotation(const Eigen::Matrix3d& R, const char* where) {
  if (!is_rotation(R, 1e-6)) {
    throw InvalidArgument(std::string(where) + ": matrix is not a rotation (orthonormal, det +1)");
  }
}

}  // namespace

Eigen::Matrix3d rotation_from_euler_xyz(const EulerXYZ& e) {
  // [PointNetGrasp] eq. 2.4: the three elementary rotations, composed as eq. 2.3.
  const double cf = std::cos(e.phi), sf = std::sin(e.phi);
  const double ct = std::cos(e.theta), st = std::sin(e.theta);
  const double cp = std::cos(e.psi), sp = std::sin(e.psi);
  Eigen::Matrix3d R;
  // [PointNetGrasp] eq. 2.5, entry by entry.
  R << ct * cp, -ct * sp, st,                             //
      cf * sp + cp * sf * st, cf * cp - sf * st * sp, -ct * sf,  //
      sf * sp - cf * cp * st, cp * sf + cf * st * sp, cf * ct;
  return R;
}

EulerXYZ euler_xyz_from_rotation(const Eigen::Matrix3d& R) {
  require_rotation(R, "euler_xyz_from_rotation");
  // From eq. 2.5: R02 = sin(theta), R12 = -cos(theta) sin(phi), R22 = cos(theta) cos(phi),
  // R01 = -cos(theta) sin(psi), R00 = cos(theta) cos(psi).
  EulerXYZ e;
  const double s = std::clamp(R(0, 2), -1.0, 1.0);
  e.theta = std::asin(s);
  const double c = std::sqrt(R(1, 2) * R(1, 2) + R(2, 2) * R(2, 2));  // |cos(theta)|
  if (c > 1e-9) {
    e.phi = std::atan2(-R(1, 2), R(2, 2));
    e.psi = std::atan2(-R(0, 1), R(0, 0));
    e.theta = std::atan2(s, c);  // better conditioned than asin near +-pi/2
  } else {
    // Gimbal lock: with cos(theta) = 0, eq. 2.5's second row is (sin(phi + psi), cos(phi + psi), 0)
    // at theta = +pi/2 and (sin(psi - phi), cos(psi - phi), 0) at theta = -pi/2: only the sum or
    // the difference is determined. Choose psi = 0 and solve for phi.
    e.theta = s > 0 ? M_PI / 2 : -M_PI / 2;
    e.psi = 0.0;
    e.phi = std::atan2(s > 0 ? R(1, 0) : -R(1, 0), R(1, 1));
  }
  return e;
}

Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& wxyz) {
  const double norm = wxyz.norm();
  if (!std::isfinite(norm) || norm < 1e-12) {
    throw InvalidArgument("rotation_from_quaternion: quaternion must have finite, non-zero norm");
  }
  // Eigen's conversion is [Deep3DPose] eq. 3.15, the unit quaternion's rotation matrix.
  return Eigen::Quaterniond(wxyz[0] / norm, wxyz[1] / norm, wxyz[2] / norm, wxyz[3] / norm).toRotationMatrix();
}

Eigen::Vector4d quaternion_from_rotation(const Eigen::Matrix3d& R) {
  require_rotation(R, "quaternion_from_rotation");
  // Eigen recovers the largest of |w|, |x|, |y|, |z| from the diagonal first and the others from
  // off-diagonal sums and differences divided by it (Shepperd's method), so it never divides by a
  // small number. The sign is fixed to w >= 0: q and -q are the same rotation.
  const Eigen::Quaterniond q(R);
  Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  if (wxyz[0] < 0) wxyz = -wxyz;
  return wxyz.normalized();
}

bool is_rotation(const Eigen::Matrix3d& R, double tol) {
  if (!R.allFinite()) return false;
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return off <= tol && std::abs(R.determinant() - 1.0) <= 3 * tol;
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  if (!M.allFinite()) throw InvalidArgument("nearest_rotation: matrix has non-finite entries");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

double rotation_angle_between(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  // For M = A^T B: cos(angle) = (trace M - 1) / 2 and sin(angle) = |vee(M - M^T)| / 2. atan2 of
  // the two keeps full precision for small angles, where acos of the trace alone loses half the
  // digits (an angle of 1e-8 rad would read as 0 or 1.5e-8).
  const Eigen::Matrix3d M = A.transpose() * B;
  const double c = (M.trace() - 1.0) / 2.0;
  const double s = 0.5 * Eigen::Vector3d(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1)).norm();
  return std::atan2(s, c);
}

}  // namespace pose6d
