#include "pose6d/learn/classifier.hpp"

#include <filesystem>

#include "classifier_impl.hpp"
#include "weights_file.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/learn/model_folder.hpp"

namespace pose6d::learn {
namespace fs = std::filesystem;

void ClassifierConfig::validate() const {
  require_param(points >= 16 && points <= 8192, "ClassifierConfig.points", "in [16, 8192]", points);
  require_param(global_features >= 64 && global_features <= 2048 && global_features % 16 == 0,
                "ClassifierConfig.global_features", "a multiple of 16 in [64, 2048]", global_features);
  require_param(point_features == 0 || (point_features >= 4 && point_features <= global_features),
                "ClassifierConfig.point_features", "0 (g / 16) or in [4, global_features]", point_features);
  require_param(classes >= 2, "ClassifierConfig.classes", ">= 2", classes);
  require_param(dropout >= 0.0 && dropout < 1.0, "ClassifierConfig.dropout", "in [0, 1)", dropout);
}

PointNetClassifier::PointNetClassifier(const ClassifierConfig& config, std::uint64_t seed)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->config = config;
  torch::manual_seed(seed);  // the initial weights
  impl_->net = detail::PointNetClassifierNet(config);
}

PointNetClassifier::~PointNetClassifier() = default;
PointNetClassifier::PointNetClassifier(PointNetClassifier&&) noexcept = default;
PointNetClassifier& PointNetClassifier::operator=(PointNetClassifier&&) noexcept = default;

const ClassifierConfig& PointNetClassifier::config() const { return impl_->config; }

std::vector<ClassPrediction> PointNetClassifier::classify(const std::vector<ObjectPoints>& objects) const {
  std::vector<ClassPrediction> out;
  if (objects.empty()) return out;
  const torch::Tensor input = detail::point_rows(objects, impl_->config.points);
  const torch::Tensor radius = detail::radius_tensor(objects);
  // The folded network (folded_net.hpp): the modules' evaluation-mode function at a fraction of
  // their per-operator cost.
  const std::lock_guard<std::mutex> lock(impl_->fold_mutex);
  c10::InferenceMode inference;
  const torch::Tensor probabilities =
      detail::log_probabilities(impl_->inference_net(), input, radius).exp().contiguous();
  const float* p = probabilities.data_ptr<float>();
  const auto k = static_cast<std::size_t>(impl_->config.classes);
  for (std::size_t b = 0; b < objects.size(); ++b) {
    ClassPrediction c;
    c.probabilities.assign(p + b * k, p + (b + 1) * k);
    const auto best = std::max_element(c.probabilities.begin(), c.probabilities.end());
    c.label = static_cast<int>(best - c.probabilities.begin());
    c.probability = *best;
    out.push_back(std::move(c));
  }
  return out;
}

void PointNetClassifier::save(const std::string& dir) const {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw IoError(dir, "cannot create the model folder (" + ec.message() + ")");
  detail::save_weights(impl_->net.ptr(), (fs::path(dir) / kClassifierWeightsFile).string());
  // model.json last: a folder with it is complete.
  ModelInfo info;
  info.classifier = impl_->config;
  info.class_names = primitive_class_names();
  if (info.class_names.size() != static_cast<std::size_t>(info.classifier.classes)) {
    info.class_names.clear();
    for (int c = 0; c < info.classifier.classes; ++c) info.class_names.push_back("class" + std::to_string(c));
  }
  write_model_info(dir, info);
}

PointNetClassifier PointNetClassifier::load(const std::string& dir) {
  const ModelInfo info = read_model_info(dir);
  if (info.task != "classify") {
    throw FormatError((fs::path(dir) / kModelInfoFile).string(), "task '" + info.task +
                      "', not a classifier (task 'classify')");
  }
  const std::string weights = require_model_file(dir, kClassifierWeightsFile);
  PointNetClassifier classifier(info.classifier);
  detail::load_weights(classifier.impl_->net.ptr(), weights,
                       "points " + std::to_string(info.classifier.points) + ", global_features " +
                           std::to_string(info.classifier.global_features) + ", classes " +
                           std::to_string(info.classifier.classes) + " and size_feature " +
                           (info.classifier.size_feature ? "true" : "false"));
  return classifier;
}

}  // namespace pose6d::learn
