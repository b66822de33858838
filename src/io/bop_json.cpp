// The BOP JSON files: scene_camera.json, scene_gt.json, scene_gt_info.json, models_info.json and
// test_targets_bop19.json. Millimetres in the files, metres in the structs.
#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/io/units.hpp"

namespace pose6d::io {

namespace {

using nlohmann::json;
using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Unit conversion at the file boundary, exact in decimal (io/units.hpp).
double mm_to_m(double mm) { return metres_from_millimetres(mm); }
double m_to_mm(double m) { return millimetres_from_metres(m); }

// ---------------------------------------------------------------------------------------------
// Reading: typed access to JSON values with errors naming the file and the entry.

// Where a JSON value sits in its file, e.g. "image 3, instance 1", for error messages.
struct Place {
  const std::string& path;
  std::string name;

  [[noreturn]] void fail(const std::string& problem) const { throw FormatError(path, name + ": " + problem); }
  Place child(const std::string& sub) const { return Place{path, name + ", " + sub}; }
};

const json& member(const json& object, const char* key, const Place& at) {
  const auto it = object.find(key);
  if (it == object.end()) at.fail(std::string("missing key \"") + key + "\"");
  return *it;
}

void require_object(const json& value, const Place& at) {
  if (!value.is_object()) at.fail(std::string("expected a JSON object, found ") + value.type_name());
}

void require_array(const json& value, const std::string& what, const Place& at) {
  if (!value.is_array()) at.fail(what + " must be a list, found " + value.type_name());
}

double to_double(const json& value, const std::string& what, const Place& at) {
  if (!value.is_number()) at.fail(what + " must be a number, found " + json_excerpt(value));
  const double d = value.get<double>();
  // JSON has no NaN or infinity, and parse_json refuses a literal beyond the double range; a value
  // built in code may still hold one.
  if (!std::isfinite(d)) at.fail(what + " " + json_excerpt(value) + " is not a finite double");
  return d;
}

int to_int(const json& value, const std::string& what, const Place& at) {
  if (!value.is_number_integer()) at.fail(what + " must be an integer, found " + json_excerpt(value));
  const double d = value.get<double>();  // covers the signed and the unsigned JSON integers
  if (d < INT_MIN || d > INT_MAX) at.fail(what + " " + json_excerpt(value) + " does not fit an int");
  return value.get<int>();
}

std::string quoted(const char* key) { return std::string("\"") + key + "\""; }

double number(const json& object, const char* key, const Place& at) {
  return to_double(member(object, key, at), quoted(key), at);
}

int integer(const json& object, const char* key, const Place& at) {
  return to_int(member(object, key, at), quoted(key), at);
}

// The list under key, checked to hold exactly n values.
const json& list_of(const json& object, const char* key, std::size_t n, const Place& at) {
  const json& list = member(object, key, at);
  require_array(list, quoted(key), at);
  if (list.size() != n) {
    at.fail(quoted(key) + " has " + std::to_string(list.size()) + " values, expected " + std::to_string(n));
  }
  return list;
}

// A list of exactly n numbers, e.g. cam_K (n = 9).
std::vector<double> numbers(const json& object, const char* key, std::size_t n, const Place& at) {
  std::vector<double> values;
  for (const json& v : list_of(object, key, n, at)) values.push_back(to_double(v, quoted(key) + " value", at));
  return values;
}

// bbox_obj, bbox_visib: x, y, width, height.
std::array<int, 4> box(const json& object, const char* key, const Place& at) {
  const json& list = list_of(object, key, 4, at);
  std::array<int, 4> values{};
  for (std::size_t i = 0; i < 4; ++i) values[i] = to_int(list[i], quoted(key) + " value", at);
  return values;
}

Eigen::Vector3d vector3(const std::vector<double>& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// Why R is not a rotation (within kBopRotationTolerance), or "" when it is one.
std::string rotation_problem(const Eigen::Matrix3d& R) {
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  // Written so that a NaN fails too.
  if (error <= kBopRotationTolerance && det > 0.0) return "";
  return "is not a rotation: max |R^T R - I| = " + std::to_string(error) + " (tolerance " +
         std::to_string(kBopRotationTolerance) + "), det = " + std::to_string(det);
}

Eigen::Matrix3d rotation(const json& object, const char* key, const Place& at) {
  const std::vector<double> v = numbers(object, key, 9, at);
  const Eigen::Matrix3d R = Eigen::Map<const RowMajor3d>(v.data());
  const std::string problem = rotation_problem(R);
  if (!problem.empty()) at.fail(quoted(key) + " " + problem);
  return R;
}

// x_a = R x_b + t with R from r_key and t from t_key (mm).
Eigen::Isometry3d pose(const json& object, const char* r_key, const char* t_key, const Place& at) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation(object, r_key, at);
  T.translation() = vector3(numbers(object, t_key, 3, at)).unaryExpr(&mm_to_m);
  return T;
}

// Ids are JSON object keys: "3" -> 3. A key that is not an integer is an error.
int parse_id(const std::string& key, const std::string& id_name, const std::string& path) {
  int id = 0;
  const char* end = key.data() + key.size();
  const auto [stop, error] = std::from_chars(key.data(), end, id);
  if (key.empty() || error != std::errc() || stop != end) {
    throw FormatError(path, id_name + " id key \"" + key + "\" is not an integer");
  }
  return id;
}

// The files keyed by image or object id: {"3": entry, "8": entry, ...}.
template <class T, class ParseEntry>
std::map<int, T> read_id_map(const json& doc, const std::string& path, const std::string& id_name,
                             ParseEntry parse_entry) {
  if (!doc.is_object()) {
    throw FormatError(path,
                      std::string("expected a JSON object keyed by ") + id_name + " id, found " + doc.type_name());
  }
  std::map<int, T> entries;
  for (const auto& item : doc.items()) {
    const int id = parse_id(item.key(), id_name, path);
    // "3" and "03" would otherwise silently overwrite each other.
    if (entries.count(id) != 0) throw FormatError(path, id_name + " id " + std::to_string(id) + " appears twice");
    entries.emplace(id, parse_entry(item.value(), Place{path, id_name + " " + item.key()}));
  }
  return entries;
}

// The per-image lists of scene_gt.json and scene_gt_info.json: [instance 0, instance 1, ...].
template <class T, class ParseInstance>
std::vector<T> read_instances(const json& list, const Place& at, ParseInstance parse_instance) {
  require_array(list, "the image's entry", at);
  std::vector<T> instances;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const Place instance = at.child("instance " + std::to_string(i));
    require_object(list[i], instance);
    instances.push_back(parse_instance(list[i], instance));
  }
  return instances;
}

SceneCamera parse_scene_camera(const json& entry, const Place& at) {
  require_object(entry, at);
  const std::vector<double> K = numbers(entry, "cam_K", 9, at);
  // CameraIntrinsics has no skew; refuse a K it cannot represent rather than drop terms.
  if (K[1] != 0.0 || K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0) {
    at.fail("\"cam_K\" is not [fx 0 cx 0 fy cy 0 0 1] (skew and a last row other than 0 0 1 are not supported)");
  }
  SceneCamera scene;
  scene.camera.fx = K[0];
  scene.camera.cx = K[2];
  scene.camera.fy = K[4];
  scene.camera.cy = K[5];
  scene.camera.width = 0;  // not part of scene_camera.json: taken from the image
  scene.camera.height = 0;
  scene.camera.depth_scale = number(entry, "depth_scale", at);
  try {
    scene.camera.validate();
  } catch (const InvalidArgument& e) {
    at.fail(e.what());
  }
  const bool has_R = entry.contains("cam_R_w2c");
  if (has_R != entry.contains("cam_t_w2c")) at.fail("\"cam_R_w2c\" and \"cam_t_w2c\" must come together");
  if (has_R) scene.T_cam_world = pose(entry, "cam_R_w2c", "cam_t_w2c", at);
  if (entry.contains("view_level")) scene.view_level = integer(entry, "view_level", at);
  return scene;
}

GtPose parse_gt_pose(const json& instance, const Place& at) {
  GtPose gt;
  gt.obj_id = integer(instance, "obj_id", at);
  gt.T_cam_obj = pose(instance, "cam_R_m2c", "cam_t_m2c", at);
  return gt;
}

GtInfo parse_gt_info(const json& instance, const Place& at) {
  GtInfo info;
  info.bbox_obj = box(instance, "bbox_obj", at);
  info.bbox_visib = box(instance, "bbox_visib", at);
  info.px_count_all = integer(instance, "px_count_all", at);
  info.px_count_valid = integer(instance, "px_count_valid", at);
  info.px_count_visib = integer(instance, "px_count_visib", at);
  info.visib_fract = number(instance, "visib_fract", at);
  return info;
}

// A 4x4 row-major model-frame transform with its translation in mm.
Eigen::Isometry3d parse_discrete_symmetry(const json& value, const Place& at) {
  require_array(value, "the symmetry", at);
  if (value.size() != 16) at.fail("has " + std::to_string(value.size()) + " values, expected 16 (4x4)");
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = to_double(value[static_cast<std::size_t>(i)], "value", at);
  // Same slack as the rotation: the files print these rows as integers, computed ones may not.
  if (!((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() <= kBopRotationTolerance)) {
    at.fail("last row is not 0 0 0 1");
  }
  const std::string problem = rotation_problem(M.topLeftCorner<3, 3>());
  if (!problem.empty()) at.fail("its 3x3 part " + problem);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = M.topLeftCorner<3, 3>();
  T.translation() = M.topRightCorner<3, 1>().unaryExpr(&mm_to_m);
  return T;
}

ContinuousSymmetry parse_continuous_symmetry(const json& value, const Place& at) {
  require_object(value, at);
  ContinuousSymmetry symmetry;
  symmetry.axis = vector3(numbers(value, "axis", 3, at));
  if (symmetry.axis.norm() == 0.0) at.fail("\"axis\" is the zero vector");
  symmetry.offset = vector3(numbers(value, "offset", 3, at)).unaryExpr(&mm_to_m);
  return symmetry;
}

// One of the optional symmetry lists of a models_info entry.
template <class T, class ParseSymmetry>
std::vector<T> read_symmetries(const json& entry, const char* key, const Place& at, ParseSymmetry parse_symmetry) {
  std::vector<T> symmetries;
  if (!entry.contains(key)) return symmetries;
  const json& list = entry.at(key);
  require_array(list, quoted(key), at);
  for (std::size_t i = 0; i < list.size(); ++i) {
    symmetries.push_back(parse_symmetry(list[i], at.child(std::string(key) + "[" + std::to_string(i) + "]")));
  }
  return symmetries;
}

ModelInfo parse_model_info(const json& entry, const Place& at) {
  require_object(entry, at);
  ModelInfo info;
  info.diameter = mm_to_m(number(entry, "diameter", at));
  // The diameter scales every BOP threshold (e.g. ADD < 0.1 d): a non-positive one is no model.
  if (info.diameter <= 0.0) at.fail("\"diameter\" must be > 0, found " + json_excerpt(entry.at("diameter")));
  info.min = Eigen::Vector3d(number(entry, "min_x", at), number(entry, "min_y", at), number(entry, "min_z", at))
                 .unaryExpr(&mm_to_m);
  info.size = Eigen::Vector3d(number(entry, "size_x", at), number(entry, "size_y", at), number(entry, "size_z", at))
                  .unaryExpr(&mm_to_m);
  info.symmetries_discrete =
      read_symmetries<Eigen::Isometry3d>(entry, "symmetries_discrete", at, parse_discrete_symmetry);
  info.symmetries_continuous =
      read_symmetries<ContinuousSymmetry>(entry, "symmetries_continuous", at, parse_continuous_symmetry);
  return info;
}

Target parse_target(const json& entry, const Place& at) {
  require_object(entry, at);
  Target target;
  target.scene_id = integer(entry, "scene_id", at);
  target.im_id = integer(entry, "im_id", at);
  target.obj_id = integer(entry, "obj_id", at);
  target.inst_count = integer(entry, "inst_count", at);
  return target;
}

// ---------------------------------------------------------------------------------------------
// Writing, in the layout of the BOP toolkit's save_json: one id (or list element) per line,
// keys sorted, numbers in nlohmann's shortest round-trip form.

json row_major(const Eigen::Matrix3d& R) {
  json list = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) list.push_back(R(r, c));
  }
  return list;
}

json mm_list(const Eigen::Vector3d& metres) {
  return json::array({m_to_mm(metres.x()), m_to_mm(metres.y()), m_to_mm(metres.z())});
}

// Refuses to write what the readers would reject (a NaN would be written as null, a bad rotation
// would make the file unreadable here).
void require_writable_rotation(const Eigen::Matrix3d& R, const std::string& path, const std::string& where) {
  const std::string problem = rotation_problem(R);
  if (!problem.empty()) throw InvalidArgument(path + ": " + where + ": R " + problem);
}

void require_finite(const json& value, const std::string& path, const std::string& where) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    throw InvalidArgument(path + ": " + where + ": cannot write a non-finite number");
  }
  if (!value.is_structured()) return;
  for (const auto& item : value.items()) require_finite(item.value(), path, where + "/" + item.key());
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open file for writing");
  out << text;
  out.flush();
  if (!out) throw IoError(path, "write failed");
}

// {"3": entry, "8": entry} with ids in numeric order (std::map's), one per line.
template <class T, class ToJson>
void write_id_map(const std::string& path, const std::map<int, T>& entries, const std::string& id_name,
                  ToJson to_json) {
  std::string text = "{";
  const char* separator = "\n";
  for (const auto& [id, value] : entries) {
    const std::string where = id_name + " " + std::to_string(id);
    const json entry = to_json(value, where);
    require_finite(entry, path, where);
    text += separator;
    text += "  \"" + std::to_string(id) + "\": " + entry.dump();
    separator = ",\n";
  }
  text += "\n}\n";
  write_text(path, text);
}

template <class T, class ToJson>
json instances_json(const std::vector<T>& instances, const std::string& where, ToJson to_json) {
  json list = json::array();
  for (std::size_t i = 0; i < instances.size(); ++i) {
    list.push_back(to_json(instances[i], where + ", instance " + std::to_string(i)));
  }
  return list;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

namespace {
std::map<int, SceneCamera> read_scene_camera_json(const json& doc, const std::string& path) {
  return read_id_map<SceneCamera>(doc, path, "image", parse_scene_camera);
}
}  // namespace

std::map<int, SceneCamera> read_scene_camera(const std::string& path) {
  return read_scene_camera_json(read_json_file(path), path);
}

std::map<int, SceneCamera> read_scene_camera_from_memory(std::string_view json_text, const std::string& source) {
  return read_scene_camera_json(parse_json(json_text, source), source);
}

void write_scene_camera(const std::string& path, const std::map<int, SceneCamera>& cameras) {
  write_id_map(path, cameras, "image", [&path](const SceneCamera& scene, const std::string& where) {
    try {
      scene.camera.validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(path + ": " + where + ": " + e.what());
    }
    const CameraIntrinsics& c = scene.camera;
    json entry = {{"cam_K", {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0}}, {"depth_scale", c.depth_scale}};
    if (scene.T_cam_world) {
      require_writable_rotation(scene.T_cam_world->linear(), path, where);
      entry["cam_R_w2c"] = row_major(scene.T_cam_world->linear());
      entry["cam_t_w2c"] = mm_list(scene.T_cam_world->translation());
    }
    if (scene.view_level) entry["view_level"] = *scene.view_level;
    return entry;
  });
}

namespace {
std::map<int, std::vector<GtPose>> read_scene_gt_json(const json& doc, const std::string& path) {
  return read_id_map<std::vector<GtPose>>(doc, path, "image", [](const json& list, const Place& at) {
    return read_instances<GtPose>(list, at, parse_gt_pose);
  });
}
}  // namespace

std::map<int, std::vector<GtPose>> read_scene_gt(const std::string& path) {
  return read_scene_gt_json(read_json_file(path), path);
}

std::map<int, std::vector<GtPose>> read_scene_gt_from_memory(std::string_view json_text, const std::string& source) {
  return read_scene_gt_json(parse_json(json_text, source), source);
}

void write_scene_gt(const std::string& path, const std::map<int, std::vector<GtPose>>& gt) {
  const auto gt_json = [&path](const GtPose& pose, const std::string& where) {
    require_writable_rotation(pose.T_cam_obj.linear(), path, where);
    return json{{"cam_R_m2c", row_major(pose.T_cam_obj.linear())},
                {"cam_t_m2c", mm_list(pose.T_cam_obj.translation())},
                {"obj_id", pose.obj_id}};
  };
  write_id_map(path, gt, "image", [&gt_json](const std::vector<GtPose>& poses, const std::string& where) {
    return instances_json(poses, where, gt_json);
  });
}

namespace {
std::map<int, std::vector<GtInfo>> read_scene_gt_info_json(const json& doc, const std::string& path) {
  return read_id_map<std::vector<GtInfo>>(doc, path, "image", [](const json& list, const Place& at) {
    return read_instances<GtInfo>(list, at, parse_gt_info);
  });
}
}  // namespace

std::map<int, std::vector<GtInfo>> read_scene_gt_info(const std::string& path) {
  return read_scene_gt_info_json(read_json_file(path), path);
}

std::map<int, std::vector<GtInfo>> read_scene_gt_info_from_memory(std::string_view json_text,
                                                                  const std::string& source) {
  return read_scene_gt_info_json(parse_json(json_text, source), source);
}

void write_scene_gt_info(const std::string& path, const std::map<int, std::vector<GtInfo>>& info) {
  const auto info_json = [](const GtInfo& i, const std::string&) {
    return json{{"bbox_obj", i.bbox_obj},
                {"bbox_visib", i.bbox_visib},
                {"px_count_all", i.px_count_all},
                {"px_count_valid", i.px_count_valid},
                {"px_count_visib", i.px_count_visib},
                {"visib_fract", i.visib_fract}};
  };
  write_id_map(path, info, "image", [&info_json](const std::vector<GtInfo>& infos, const std::string& where) {
    return instances_json(infos, where, info_json);
  });
}

namespace {
std::map<int, ModelInfo> read_models_info_json(const json& doc, const std::string& path) {
  return read_id_map<ModelInfo>(doc, path, "object", parse_model_info);
}
}  // namespace

std::map<int, ModelInfo> read_models_info(const std::string& path) {
  return read_models_info_json(read_json_file(path), path);
}

std::map<int, ModelInfo> read_models_info_from_memory(std::string_view json_text, const std::string& source) {
  return read_models_info_json(parse_json(json_text, source), source);
}

void write_models_info(const std::string& path, const std::map<int, ModelInfo>& info) {
  write_id_map(path, info, "object", [&path](const ModelInfo& model, const std::string& where) {
    if (!(model.diameter > 0.0)) throw InvalidArgument(path + ": " + where + ": diameter must be > 0");
    json entry = {{"diameter", m_to_mm(model.diameter)}, {"min_x", m_to_mm(model.min.x())},
                  {"min_y", m_to_mm(model.min.y())},     {"min_z", m_to_mm(model.min.z())},
                  {"size_x", m_to_mm(model.size.x())},   {"size_y", m_to_mm(model.size.y())},
                  {"size_z", m_to_mm(model.size.z())}};
    // Like the BOP files, the symmetry keys appear only for symmetric objects.
    for (const Eigen::Isometry3d& S : model.symmetries_discrete) {
      require_writable_rotation(S.linear(), path, where + ", symmetries_discrete");
      json matrix = json::array();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) matrix.push_back(S.linear()(r, c));
        matrix.push_back(m_to_mm(S.translation()(r)));
      }
      for (double v : {0.0, 0.0, 0.0, 1.0}) matrix.push_back(v);
      entry["symmetries_discrete"].push_back(matrix);
    }
    for (const ContinuousSymmetry& s : model.symmetries_continuous) {
      if (s.axis.norm() == 0.0) throw InvalidArgument(path + ": " + where + ": continuous symmetry axis is zero");
      entry["symmetries_continuous"].push_back(
          {{"axis", {s.axis.x(), s.axis.y(), s.axis.z()}}, {"offset", mm_list(s.offset)}});
    }
    return entry;
  });
}

namespace {
std::vector<Target> read_targets_json(const json& doc, const std::string& path) {
  if (!doc.is_array())
    throw FormatError(path, std::string("expected a JSON list of targets, found ") + doc.type_name());
  std::vector<Target> targets;
  for (std::size_t i = 0; i < doc.size(); ++i) {
    targets.push_back(parse_target(doc[i], Place{path, "target " + std::to_string(i)}));
  }
  return targets;
}
}  // namespace

std::vector<Target> read_targets(const std::string& path) { return read_targets_json(read_json_file(path), path); }

std::vector<Target> read_targets_from_memory(std::string_view json_text, const std::string& source) {
  return read_targets_json(parse_json(json_text, source), source);
}

void write_targets(const std::string& path, const std::vector<Target>& targets) {
  std::string text = "[";
  const char* separator = "\n";
  for (const Target& t : targets) {
    const json entry = {
        {"im_id", t.im_id}, {"inst_count", t.inst_count}, {"obj_id", t.obj_id}, {"scene_id", t.scene_id}};
    text += separator;
    text += "  " + entry.dump();
    separator = ",\n";
  }
  text += "\n]\n";
  write_text(path, text);
}

}  // namespace pose6d::io
