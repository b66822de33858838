#pragma once
// A model folder: what `pose6d train --out DIR` writes and the estimators load.
//
//   DIR/model.json        {"format": "pose6d-learn", "version": 4, "task": "classify",
//                          "classifier": {"points", "global_features", "classes", "dropout",
//                          "point_features", "size_feature"},
//                          "class_names": [...]}: written last, so a folder without it is incomplete
//                         or, for a pose network, "task": "translation" | "rotation" | "sign" and
//                         "regressor": {"points", "global_features", "classes", "point_features"}
//                         (pose_regressor.hpp),
//                         with "rotation_head": "euler" | "6d" for the rotation network
//   DIR/classifier.pt     the classifier's weights (torch::save of its parameters and buffers), or
//   DIR/<task>.pt         a pose network's
//   DIR/checkpoint.pt     (training only) the optimiser's state, for --resume
//   DIR/training.json     (training only) the epochs done, the parameters that must match on --resume
//   DIR/training_log.csv  (training only) one row per epoch: losses, accuracies, validation error, seconds
//   DIR/training_curves.png (training only) the log's curves: loss; accuracy or validation error
//
// A folder of another format version is refused with a FormatError naming model.json: weights of
// another layout would load into the wrong layers or fail deep inside libtorch. Version 2 (before
// the rotation head was recorded) is read too: its rotation network is the euler head, the only
// one there was; versions 2 and 3 (before the classifier's per-point width was recorded) have
// point_features g / 16.
#include <string>
#include <vector>

#include "pose6d/learn/classifier.hpp"
#include "pose6d/learn/pose_regressor.hpp"

namespace pose6d::learn {

inline constexpr const char* kModelFormat = "pose6d-learn";
inline constexpr int kModelFormatVersion = 4;  // 2: the classifier's size feature; 3: the rotation head;
                                               // 4: the networks' per-point width
inline constexpr int kOldestModelFormatVersion = 2;  // still read (rotation head euler)
inline constexpr const char* kModelInfoFile = "model.json";
inline constexpr const char* kClassifierWeightsFile = "classifier.pt";

struct ModelInfo {
  int version = kModelFormatVersion;
  std::string task = "classify";
  ClassifierConfig classifier;  // task "classify"
  RegressorConfig regressor;    // the other tasks (regressor.task is the task)
  std::vector<std::string> class_names;  // classifier.classes names, in label order
};

// Throws IoError when DIR/model.json is missing or unreadable, FormatError naming it for another
// format or version, a missing or mistyped key, or a classifier config that does not validate.
ModelInfo read_model_info(const std::string& dir);
// Throws IoError when it cannot be written.
void write_model_info(const std::string& dir, const ModelInfo& info);
// DIR/name, after checking that it is there: throws IoError "model folder DIR: missing NAME".
std::string require_model_file(const std::string& dir, const std::string& name);

// The names of the seven primitive classes, in synth::kPrimitiveKinds order.
std::vector<std::string> primitive_class_names();

}  // namespace pose6d::learn
