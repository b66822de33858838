#pragma once
// A rigid transform T_a_b in a small JSON file, metres:
//   {"R": [9 row-major], "t": [3]}   or   {"matrix": [[4],[4],[4],[4]]}   (last row 0 0 0 1)
// R is checked to be a rotation (orthonormal, det +1, within 1e-6) and rejected otherwise.
// Or an object's pose as a BOP scene_gt.json entry ([BOP]), millimetres:
//   {"cam_R_m2c": [9 row-major], "cam_t_m2c": [3], ...}   (other keys, e.g. obj_id, ignored)
// whose R, stored with a few digits, is checked within io::kBopRotationTolerance and then replaced
// by the nearest rotation.
#include <Eigen/Geometry>
#include <string>
#include <string_view>

namespace pose6d::io {

Eigen::Isometry3d read_pose_json(const std::string& path);
// The same for the file's text in memory; `source` names it in error messages.
Eigen::Isometry3d read_pose_json_from_memory(std::string_view json_text, const std::string& source);
void write_pose_json(const std::string& path, const Eigen::Isometry3d& T);

}  // namespace pose6d::io
