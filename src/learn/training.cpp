#include "pose6d/learn/training.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "classifier_impl.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/learn/model_folder.hpp"

namespace pose6d::learn {
namespace fs = std::filesystem;
namespace {

constexpr const char* kCheckpointFile = "checkpoint.pt";
constexpr const char* kTrainingFile = "training.json";
constexpr const char* kLogFile = "training_log.csv";

// What a resumed run must share with the run that made the folder (everything but `epochs`).
nlohmann::json fixed_params(const TrainParams& p) {
  return {{"points", p.classifier.points},
          {"global_features", p.classifier.global_features},
          {"classes", p.classifier.classes},
          {"dropout", p.classifier.dropout},
          {"variants", p.data.variants},
          {"sensor", synth::sensor_name(p.data.sensor.kind)},
          {"train_frames", p.train_frames},
          {"validation_frames", p.validation_frames},
          {"batch", p.batch},
          {"learning_rate", p.learning_rate},
          {"lr_decay", p.lr_decay},
          {"lr_decay_epochs", p.lr_decay_epochs},
          {"orthogonality_weight", p.orthogonality_weight},
          {"jitter", p.jitter},
          {"seed", p.seed}};
}

struct Tensors {
  torch::Tensor points;  // [M, 3, N]
  torch::Tensor labels;  // [M], int64
};

Tensors to_tensors(const std::vector<PrimitiveSample>& samples, int points) {
  std::vector<ObjectPoints> objects;
  objects.reserve(samples.size());
  std::vector<std::int64_t> labels;
  for (const PrimitiveSample& s : samples) {
    objects.push_back(s.points);
    labels.push_back(s.label);
  }
  Tensors t;
  t.points = detail::points_tensor(objects, points);
  t.labels = torch::tensor(labels, torch::kInt64);
  return t;
}

// Mean NLL and accuracy of the network in evaluation mode, in batches.
std::pair<double, double> evaluate(detail::PointNetClassifierNet& net, const Tensors& data, int batch) {
  c10::InferenceMode inference;
  net->eval();
  const std::int64_t m = data.points.size(0);
  double loss = 0, correct = 0;
  for (std::int64_t begin = 0; begin < m; begin += batch) {
    const std::int64_t end = std::min<std::int64_t>(m, begin + batch);
    const torch::Tensor logp = net->forward(data.points.slice(0, begin, end)).log_probabilities;
    const torch::Tensor y = data.labels.slice(0, begin, end);
    loss += torch::nll_loss(logp, y, {}, at::Reduction::Sum).item<double>();
    correct += logp.argmax(1).eq(y).sum().item<double>();
  }
  return {loss / static_cast<double>(m), correct / static_cast<double>(m)};
}

void append_log_row(const std::string& path, const EpochReport& r) {
  std::ofstream f(path, std::ios::app);
  if (!f) throw IoError(path, "cannot write the training log");
  char line[256];
  std::snprintf(line, sizeof line, "%d,%.6g,%.6f,%.6f,%.6f,%.6f,%.3f\n", r.epoch, r.learning_rate, r.train_loss,
                r.train_accuracy, r.validation_loss, r.validation_accuracy, r.seconds);
  f << line;
  if (!f) throw IoError(path, "cannot write the training log");
}

}  // namespace

void TrainParams::validate() const {
  classifier.validate();
  data.validate();
  require_param(train_frames >= 1, "TrainParams.train_frames", ">= 1", train_frames);
  require_param(validation_frames >= 1, "TrainParams.validation_frames", ">= 1", validation_frames);
  require_param(test_frames >= 0, "TrainParams.test_frames", ">= 0", test_frames);
  require_param(epochs >= 1, "TrainParams.epochs", ">= 1", epochs);
  require_param(batch >= 2, "TrainParams.batch", ">= 2", batch);
  require_param(std::isfinite(learning_rate) && learning_rate > 0, "TrainParams.learning_rate", "finite and > 0",
                learning_rate);
  require_param(lr_decay > 0 && lr_decay <= 1, "TrainParams.lr_decay", "in (0, 1]", lr_decay);
  require_param(lr_decay_epochs >= 1, "TrainParams.lr_decay_epochs", ">= 1", lr_decay_epochs);
  require_param(std::isfinite(orthogonality_weight) && orthogonality_weight >= 0, "TrainParams.orthogonality_weight",
                "finite and >= 0", orthogonality_weight);
  require_param(std::isfinite(jitter) && jitter >= 0, "TrainParams.jitter", "finite and >= 0", jitter);
  require_param(threads >= 1, "TrainParams.threads", ">= 1", threads);
  if (out_dir.empty()) throw InvalidArgument("TrainParams.out_dir must be a folder name, got an empty one");
}

double classification_accuracy(const PointNetClassifier& classifier, const std::vector<PrimitiveSample>& samples,
                               std::vector<double>* per_class) {
  const auto k = static_cast<std::size_t>(classifier.config().classes);
  std::vector<double> right(k, 0), total(k, 0);
  double correct = 0;
  constexpr std::size_t kBatch = 64;
  for (std::size_t begin = 0; begin < samples.size(); begin += kBatch) {
    std::vector<ObjectPoints> objects;
    for (std::size_t i = begin; i < std::min(samples.size(), begin + kBatch); ++i) objects.push_back(samples[i].points);
    const std::vector<ClassPrediction> predictions = classifier.classify(objects);
    for (std::size_t i = 0; i < predictions.size(); ++i) {
      const auto label = static_cast<std::size_t>(samples[begin + i].label);
      const bool ok = predictions[i].label == samples[begin + i].label;
      correct += ok ? 1 : 0;
      if (label < k) {
        total[label] += 1;
        right[label] += ok ? 1 : 0;
      }
    }
  }
  if (per_class) {
    per_class->assign(k, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t c = 0; c < k; ++c) {
      if (total[c] > 0) (*per_class)[c] = right[c] / total[c];
    }
  }
  return samples.empty() ? 0.0 : correct / static_cast<double>(samples.size());
}

TrainSummary train_classifier(const TrainParams& params_in, const std::function<void(const TrainProgress&)>& on_step,
                              const std::function<void(const EpochReport&)>& on_epoch) {
  TrainParams params = params_in;
  params.data.points = params.classifier.points;
  params.data.seed = params.seed;
  params.data.threads = params.threads;
  params.validate();
  torch::set_num_threads(params.threads);

  const fs::path dir(params.out_dir);
  const std::string training_path = (dir / kTrainingFile).string();
  const std::string log_path = (dir / kLogFile).string();
  TrainSummary summary;
  int done = 0;
  PointNetClassifier classifier(params.classifier, params.seed);
  if (params.resume) {
    const std::string path = require_model_file(params.out_dir, kTrainingFile);
    const nlohmann::json state = io::read_json_file(path);
    if (!state.contains("params") || !state["params"].is_object()) throw FormatError(path, "key 'params' must be an object");
    const nlohmann::json want = fixed_params(params);
    for (const auto& [key, value] : want.items()) {
      if (!state["params"].contains(key) || state["params"][key] != value) {
        throw InvalidArgument("--resume: " + key + " is " + value.dump() + ", but the run in " + params.out_dir +
                              " used " + (state["params"].contains(key) ? state["params"][key].dump() : "nothing") +
                              " (" + path + ")");
      }
    }
    done = static_cast<int>(io::json_number(state, "epochs_done", path));
    classifier = PointNetClassifier::load(params.out_dir);
  } else if (fs::exists(dir / kModelInfoFile) || fs::exists(dir / kTrainingFile)) {
    throw InvalidArgument("model folder " + params.out_dir +
                          " holds a model already: pass --resume to go on training it, or choose another folder");
  }
  summary.first_epoch = done + 1;

  const Stopwatch data_clock;
  const SampleSet train = make_primitive_samples(params.data, Split::train, params.train_frames);
  const SampleSet validation = make_primitive_samples(params.data, Split::validation, params.validation_frames);
  summary.data_seconds = data_clock.seconds();
  summary.train_samples = static_cast<int>(train.samples.size());
  summary.validation_samples = static_cast<int>(validation.samples.size());
  summary.skipped_frames = train.skipped + validation.skipped;
  if (train.samples.size() < 2 || validation.samples.empty()) {
    throw InvalidArgument("train_classifier: the splits hold " + std::to_string(train.samples.size()) + " train and " +
                          std::to_string(validation.samples.size()) +
                          " validation samples; more frames are needed (train >= 2, validation >= 1)");
  }
  const Tensors train_t = to_tensors(train.samples, params.classifier.points);
  const Tensors val_t = to_tensors(validation.samples, params.classifier.points);

  detail::PointNetClassifierNet& net = classifier.impl().net;
  torch::optim::Adam optimiser(net->parameters(), torch::optim::AdamOptions(params.learning_rate));
  if (params.resume && done > 0) {
    const std::string path = require_model_file(params.out_dir, kCheckpointFile);
    try {
      torch::load(optimiser, path);
    } catch (const c10::Error& e) {
      throw FormatError(path, "not an optimiser checkpoint of this network (" +
                        std::string(e.what_without_backtrace()).substr(0, 200) + ")");
    }
  }
  if (!params.resume) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    std::ofstream log(log_path, std::ios::trunc);
    if (!log) throw IoError(log_path, "cannot write the training log");
    log << "epoch,learning_rate,train_loss,train_accuracy,validation_loss,validation_accuracy,seconds\n";
  }

  const std::int64_t m = train_t.points.size(0);
  // Steps of `batch` samples; a last step of one sample is dropped (batch norm needs two).
  const std::int64_t steps = m / params.batch + (m % params.batch >= 2 ? 1 : 0);
  for (int epoch = done + 1; epoch <= params.epochs; ++epoch) {
    const Stopwatch clock;
    EpochReport report;
    report.epoch = epoch;
    report.learning_rate = params.learning_rate * std::pow(params.lr_decay, (epoch - 1) / params.lr_decay_epochs);
    for (auto& group : optimiser.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(report.learning_rate);
    }
    torch::manual_seed(params.seed * 1000003ull + static_cast<std::uint64_t>(epoch));
    const torch::Tensor order = torch::randperm(m, torch::kInt64);
    net->train();
    double loss_sum = 0, correct = 0, seen = 0;
    for (std::int64_t s = 0; s < steps; ++s) {
      const torch::Tensor index = order.slice(0, s * params.batch, std::min<std::int64_t>(m, (s + 1) * params.batch));
      torch::Tensor x = train_t.points.index_select(0, index);
      const torch::Tensor y = train_t.labels.index_select(0, index);
      if (params.jitter > 0) x = x + (torch::randn_like(x) * params.jitter).clamp(-5 * params.jitter, 5 * params.jitter);
      const detail::ClassifierOutput out = net->forward(x);
      const torch::Tensor nll = torch::nll_loss(out.log_probabilities, y);  // eq. 3.6
      const torch::Tensor loss =
          nll + params.orthogonality_weight * detail::orthogonality_penalty(out.feature_transform);  // eq. 3.4
      optimiser.zero_grad();
      loss.backward();
      optimiser.step();
      const auto b = static_cast<double>(index.size(0));
      loss_sum += loss.item<double>() * b;
      correct += out.log_probabilities.argmax(1).eq(y).sum().item<double>();
      seen += b;
      if (on_step) on_step({epoch, params.epochs, static_cast<int>(s + 1), static_cast<int>(steps), loss_sum / seen});
    }
    report.train_loss = loss_sum / seen;
    report.train_accuracy = correct / seen;
    std::tie(report.validation_loss, report.validation_accuracy) = evaluate(net, val_t, 64);
    report.seconds = clock.seconds();

    // The checkpoint: weights and model.json, the optimiser, then training.json (the epoch done).
    classifier.save(params.out_dir);
    const std::string checkpoint = (dir / kCheckpointFile).string();
    try {
      torch::save(optimiser, checkpoint);
    } catch (const c10::Error& e) {
      throw IoError(checkpoint, "cannot write the checkpoint (" + std::string(e.what_without_backtrace()) + ")");
    }
    io::write_json_file(training_path, {{"epochs_done", epoch}, {"params", fixed_params(params)}});
    append_log_row(log_path, report);
    summary.epochs.push_back(report);
    if (on_epoch) on_epoch(report);
  }

  if (params.test_frames > 0) {
    const SampleSet test = make_primitive_samples(params.data, Split::test, params.test_frames);
    summary.test_samples = static_cast<int>(test.samples.size());
    summary.skipped_frames += test.skipped;
    summary.test_accuracy = classification_accuracy(classifier, test.samples, &summary.test_class_accuracy);
  }
  return summary;
}

}  // namespace pose6d::learn
