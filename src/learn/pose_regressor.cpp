#include "pose6d/learn/pose_regressor.hpp"

#include <cmath>
#include <filesystem>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "regressor_impl.hpp"
#include "rotation_6d.hpp"
#include "weights_file.hpp"

namespace pose6d::learn {
namespace fs = std::filesystem;

const char* pose_task_name(PoseTask task) {
  switch (task) {
    case PoseTask::translation: return "translation";
    case PoseTask::rotation: return "rotation";
    case PoseTask::sign: return "sign";
  }
  return "?";
}

PoseTask pose_task_from_name(const std::string& name) {
  for (PoseTask t : {PoseTask::translation, PoseTask::rotation, PoseTask::sign}) {
    if (name == pose_task_name(t)) return t;
  }
  throw InvalidArgument("pose task '" + name + "': expected translation, rotation or sign");
}

const char* rotation_head_name(RotationHead head) { return head == RotationHead::euler ? "euler" : "6d"; }

RotationHead rotation_head_from_name(const std::string& name) {
  for (RotationHead h : {RotationHead::euler, RotationHead::six_d}) {
    if (name == rotation_head_name(h)) return h;
  }
  throw InvalidArgument("rotation head '" + name + "': expected euler or 6d");
}

void RegressorConfig::validate() const {
  require_param(points >= 16 && points <= 8192, "RegressorConfig.points", "in [16, 8192]", points);
  require_param(global_features >= 64 && global_features <= 2048 && global_features % 16 == 0,
                "RegressorConfig.global_features", "a multiple of 16 in [64, 2048]", global_features);
  require_param(classes >= 1, "RegressorConfig.classes", ">= 1", classes);
  require_param(point_features == 0 || (point_features >= 4 && point_features <= global_features),
                "RegressorConfig.point_features", "0 (g / 16) or in [4, global_features]", point_features);
}

PointNetRegressor::PointNetRegressor(const RegressorConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = config;
  torch::manual_seed(seed);  // the initial weights
  impl_->net = detail::PoseNet(config);
}

PointNetRegressor::~PointNetRegressor() = default;
PointNetRegressor::PointNetRegressor(PointNetRegressor&&) noexcept = default;
PointNetRegressor& PointNetRegressor::operator=(PointNetRegressor&&) noexcept = default;

const RegressorConfig& PointNetRegressor::config() const { return impl_->config; }

std::vector<PoseOutput> PointNetRegressor::predict(const std::vector<ObjectPoints>& objects,
                                                   const std::vector<int>& labels) const {
  std::vector<PoseOutput> out;
  if (objects.empty() && labels.empty()) return out;
  const RegressorConfig& c = impl_->config;
  const torch::Tensor input = detail::point_rows(objects, c.points);
  // The folded network (folded_net.hpp), which takes the class as a per-object bias.
  const std::lock_guard<std::mutex> lock(impl_->fold_mutex);
  c10::InferenceMode inference;
  const torch::Tensor values =
      detail::pose_values(impl_->inference_net(), input, labels).to(torch::kFloat64).contiguous();
  const double* v = values.data_ptr<double>();
  const auto width = static_cast<std::size_t>(values.size(1));
  // The 6D head's rotations: Gram-Schmidt in double, [B, 3, 3] row-major.
  torch::Tensor rotations;
  if (c.task == PoseTask::rotation && c.rotation_head == RotationHead::six_d) {
    rotations = detail::rotation_from_6d(values).contiguous();
  }
  for (std::size_t b = 0; b < objects.size(); ++b) {
    PoseOutput p;
    const double* row = v + b * width;
    switch (c.task) {
      case PoseTask::translation:
        // Back from the unit sphere (eq. 3.8): t = centroid + r * prediction.
        p.translation_m = objects[b].centroid.cast<double>() +
                          static_cast<double>(objects[b].radius_m) * Eigen::Vector3d(row[0], row[1], row[2]);
        break;
      case PoseTask::rotation:
        if (c.rotation_head == RotationHead::euler) {
          p.euler_rad = Eigen::Vector3d(row[0], row[1], std::abs(row[2]));
        } else {
          const double* R = rotations.data_ptr<double>() + 9 * b;
          for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) p.rotation(i, j) = R[3 * i + j];
          }
        }
        break;
      case PoseTask::sign: p.psi_positive = 1.0 / (1.0 + std::exp(-row[0])); break;  // eq. 3.11
    }
    out.push_back(p);
  }
  return out;
}

void PointNetRegressor::save(const std::string& dir) const {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw IoError(dir, "cannot create the model folder (" + ec.message() + ")");
  const std::string task = pose_task_name(impl_->config.task);
  detail::save_weights(impl_->net.ptr(), (fs::path(dir) / (task + ".pt")).string());
  ModelInfo info;  // model.json last: a folder with it is complete
  info.task = task;
  info.regressor = impl_->config;
  info.class_names = primitive_class_names();
  if (info.class_names.size() != static_cast<std::size_t>(info.regressor.classes)) {
    info.class_names.clear();
    for (int k = 0; k < info.regressor.classes; ++k) info.class_names.push_back("class" + std::to_string(k));
  }
  write_model_info(dir, info);
}

PointNetRegressor PointNetRegressor::load(const std::string& dir) {
  const ModelInfo info = read_model_info(dir);
  if (info.task == "classify") {
    throw FormatError((fs::path(dir) / kModelInfoFile).string(),
                      "task 'classify', not a pose network (task 'translation', 'rotation' or 'sign')");
  }
  const std::string weights = require_model_file(dir, info.task + ".pt");
  PointNetRegressor regressor(info.regressor);
  detail::load_weights(regressor.impl_->net.ptr(), weights,
                       "task " + info.task +
                           (info.regressor.task == PoseTask::rotation
                                ? std::string(" (head ") + rotation_head_name(info.regressor.rotation_head) + ")"
                                : std::string()) +
                           ", points " + std::to_string(info.regressor.points) +
                           ", global_features " + std::to_string(info.regressor.global_features) + " and classes " +
                           std::to_string(info.regressor.classes));
  return regressor;
}

}  // namespace pose6d::learn
