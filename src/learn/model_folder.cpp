#include "pose6d/learn/model_folder.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "pose6d/core/error.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/synth/primitives.hpp"

namespace pose6d::learn {
namespace fs = std::filesystem;

std::string require_model_file(const std::string& dir, const std::string& name) {
  if (!fs::is_directory(dir)) throw IoError(dir, "not a folder (a model folder was expected)");
  const std::string path = (fs::path(dir) / name).string();
  if (!fs::is_regular_file(path)) {
    throw IoError(dir, "model folder without " + name + " (incomplete, or not a model folder)");
  }
  return path;
}

ModelInfo read_model_info(const std::string& dir) {
  const std::string path = require_model_file(dir, kModelInfoFile);
  const nlohmann::json j = io::read_json_file(path);
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() || j["format"] != kModelFormat) {
    throw FormatError(path, std::string("not a pose6d model file (key 'format' must be \"") + kModelFormat + "\")");
  }
  ModelInfo info;
  info.version = static_cast<int>(io::json_number(j, "version", path));
  if (info.version < kOldestModelFormatVersion || info.version > kModelFormatVersion) {
    throw FormatError(path, "model format version " + std::to_string(info.version) + ", this build reads versions " +
                                std::to_string(kOldestModelFormatVersion) + " to " + std::to_string(kModelFormatVersion) +
                                " (re-train the model with this build's `pose6d train`)");
  }
  if (!j.contains("task") || !j["task"].is_string()) throw FormatError(path, "key 'task' must be a string");
  info.task = j["task"].get<std::string>();
  const std::string key = info.task == "classify" ? "classifier" : "regressor";
  if (!j.contains(key) || !j[key].is_object()) throw FormatError(path, "key '" + key + "' must be an object");
  const nlohmann::json& c = j[key];
  try {
    if (info.task == "classify") {
      info.classifier.points = static_cast<int>(io::json_number(c, "points", path));
      info.classifier.global_features = static_cast<int>(io::json_number(c, "global_features", path));
      info.classifier.classes = static_cast<int>(io::json_number(c, "classes", path));
      info.classifier.dropout = io::json_number(c, "dropout", path);
      // Version 4 records the per-point width; before, it was g / 16 (point_features 0).
      if (info.version >= 4) info.classifier.point_features = static_cast<int>(io::json_number(c, "point_features", path));
      if (!c.contains("size_feature") || !c["size_feature"].is_boolean()) {
        throw FormatError(path, "key 'classifier.size_feature' must be true or false");
      }
      info.classifier.size_feature = c["size_feature"].get<bool>();
      info.classifier.validate();
    } else {
      info.regressor.task = pose_task_from_name(info.task);
      info.regressor.points = static_cast<int>(io::json_number(c, "points", path));
      info.regressor.global_features = static_cast<int>(io::json_number(c, "global_features", path));
      info.regressor.classes = static_cast<int>(io::json_number(c, "classes", path));
      if (info.version >= 4) info.regressor.point_features = static_cast<int>(io::json_number(c, "point_features", path));
      // Version 2 had the euler head only and did not say so.
      info.regressor.rotation_head = RotationHead::euler;
      if (info.regressor.task == PoseTask::rotation && info.version >= 3) {
        if (!c.contains("rotation_head") || !c["rotation_head"].is_string()) {
          throw FormatError(path, "key 'regressor.rotation_head' must be \"euler\" or \"6d\"");
        }
        info.regressor.rotation_head = rotation_head_from_name(c["rotation_head"].get<std::string>());
      }
      info.regressor.validate();
    }
  } catch (const InvalidArgument& e) {
    throw FormatError(path, e.what());
  }
  if (j.contains("class_names")) {
    if (!j["class_names"].is_array()) throw FormatError(path, "key 'class_names' must be an array of strings");
    for (const nlohmann::json& name : j["class_names"]) {
      if (!name.is_string()) throw FormatError(path, "key 'class_names' must be an array of strings");
      info.class_names.push_back(name.get<std::string>());
    }
  }
  const int classes = info.task == "classify" ? info.classifier.classes : info.regressor.classes;
  if (info.class_names.size() != static_cast<std::size_t>(classes)) {
    throw FormatError(path, "'class_names' holds " + std::to_string(info.class_names.size()) + " names for " +
                      std::to_string(classes) + " classes");
  }
  return info;
}

void write_model_info(const std::string& dir, const ModelInfo& info) {
  nlohmann::json j;
  j["format"] = kModelFormat;
  j["version"] = info.version;
  j["task"] = info.task;
  if (info.task == "classify") {
    j["classifier"] = {{"points", info.classifier.points},
                       {"global_features", info.classifier.global_features},
                       {"classes", info.classifier.classes},
                       {"dropout", info.classifier.dropout},
                       {"point_features", info.classifier.point_width()},
                       {"size_feature", info.classifier.size_feature}};
  } else {
    j["regressor"] = {{"points", info.regressor.points},
                      {"global_features", info.regressor.global_features},
                      {"classes", info.regressor.classes},
                      {"point_features", info.regressor.point_width()}};
    if (info.regressor.task == PoseTask::rotation) {
      j["regressor"]["rotation_head"] = rotation_head_name(info.regressor.rotation_head);
    }
  }
  j["class_names"] = info.class_names;
  io::write_json_file((fs::path(dir) / kModelInfoFile).string(), j);
}

std::vector<std::string> primitive_class_names() {
  std::vector<std::string> names;
  for (synth::PrimitiveKind kind : synth::kPrimitiveKinds) names.emplace_back(synth::primitive_name(kind));
  return names;
}

}  // namespace pose6d::learn
