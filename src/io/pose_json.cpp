#include "pose6d/io/pose_json.hpp"

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/json_file.hpp"

namespace pose6d::io {

namespace {

Eigen::Isometry3d pose_from_json(const nlohmann::json& j, const std::string& path) {
  if (!j.is_object()) {
    throw FormatError(path, "expected a JSON object with \"R\" and \"t\", \"matrix\", or \"cam_R_m2c\" and \"cam_t_m2c\"");
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  if (j.contains("cam_R_m2c")) {
    // A BOP scene_gt.json entry: millimetres, R as stored there (a few digits: checked within BOP's
    // tolerance, then made exactly orthonormal, as every stage's rigid check wants).
    const std::vector<double> r = json_numbers(j, "cam_R_m2c", 9, path);
    const std::vector<double> tv = json_numbers(j, "cam_t_m2c", 3, path);
    R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
    if (!R.allFinite() || !is_rotation(R, kBopRotationTolerance)) {
      throw FormatError(path, "cam_R_m2c is not a rotation (orthonormal with det +1 within " +
                                  std::to_string(kBopRotationTolerance) + ")");
    }
    R = nearest_rotation(R);
    t = Eigen::Map<const Eigen::Vector3d>(tv.data()) * 1e-3;
  } else if (j.contains("matrix")) {
    const nlohmann::json& m = j.at("matrix");
    if (!m.is_array() || m.size() != 4) throw FormatError(path, "key 'matrix' must be 4 rows of 4 numbers");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      if (!m[r].is_array() || m[r].size() != 4) throw FormatError(path, "key 'matrix' must be 4 rows of 4 numbers");
      for (int c = 0; c < 4; ++c) {
        if (!m[r][c].is_number()) throw FormatError(path, "key 'matrix' holds a non-number: " + json_excerpt(m[r][c]));
        M(r, c) = m[r][c].get<double>();
      }
    }
    if (!M.allFinite() || (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
      throw FormatError(path, "the last row of 'matrix' must be 0 0 0 1");
    }
    R = M.topLeftCorner<3, 3>();
    t = M.topRightCorner<3, 1>();
  } else {
    const std::vector<double> r = json_numbers(j, "R", 9, path);
    const std::vector<double> tv = json_numbers(j, "t", 3, path);
    R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
    t = Eigen::Map<const Eigen::Vector3d>(tv.data());
  }
  if (!is_rotation(R, 1e-6)) throw FormatError(path, "R is not a rotation (orthonormal with det +1 within 1e-6)");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

}  // namespace

Eigen::Isometry3d read_pose_json(const std::string& path) { return pose_from_json(read_json_file(path), path); }

Eigen::Isometry3d read_pose_json_from_memory(std::string_view json_text, const std::string& source) {
  return pose_from_json(parse_json(json_text, source), source);
}

void write_pose_json(const std::string& path, const Eigen::Isometry3d& T) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(T.linear()(r, c));
  const Eigen::Vector3d t = T.translation();
  write_json_file(path, {{"R", R}, {"t", {t.x(), t.y(), t.z()}}});
}

}  // namespace pose6d::io
