#include "pose6d/learn/training.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>

#include "classifier_impl.hpp"
#include "learning_curves.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "regressor_impl.hpp"
#include "rotation_6d.hpp"

namespace pose6d::learn {
namespace fs = std::filesystem;
namespace {

constexpr const char* kCheckpointFile = "checkpoint.pt";
constexpr const char* kTrainingFile = "training.json";
constexpr const char* kLogFile = "training_log.csv";
constexpr const char* kCurvesFile = "training_curves.png";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What a resumed run must share with the run that made the folder (everything but `epochs`).
// The rotation network's head is among them; a folder trained before there was a choice has
// none, and was the euler head.
nlohmann::json fixed_params(const TrainParams& p, const std::string& task) {
  nlohmann::json j = {{"task", task},
          {"points", p.classifier.points},
          {"global_features", p.classifier.global_features},
          {"classes", p.classifier.classes},
          {"dropout", p.classifier.dropout},
          {"point_features", p.classifier.point_width()},
          {"size_feature", p.classifier.size_feature},
          {"loss", p.loss == RegressionLoss::l1 ? "l1" : "l2"},
          {"fresh_data", p.fresh_data},
          {"top_view", p.data.top_view},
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
  if (task == "rotation") j["rotation_head"] = rotation_head_name(p.rotation_head);
  return j;
}

// The samples as tensors, with every task's targets (pose_metrics.hpp).
struct Tensors {
  torch::Tensor points;       // [M, 3, N]
  torch::Tensor radius;       // [M, 1], detail::radius_tensor
  torch::Tensor labels;       // [M], int64
  torch::Tensor translation;  // [M, 3]: translation_target
  torch::Tensor euler;        // [M, 3]: phi, theta, |psi|
  torch::Tensor euler_mask;   // [M, 3]: 0 for |psi| where the model has a continuous symmetry, else 1
  torch::Tensor sign;         // [M, 1]: 1 where psi > 0
  torch::Tensor sign_mask;    // [M, 1]: psi_sign_defined
  // The 6D head's target and its symmetries (LossSymmetries, pose_metrics.hpp).
  torch::Tensor rotation;     // [M, 3, 3]: R of T_world_obj
  torch::Tensor symmetries;   // [M, S, 3, 3]: each sample's S, padded with its identity to the set's largest count
  torch::Tensor compared;     // [M, 3, 3]: P

  Tensors select(const torch::Tensor& index) const {
    return {points.index_select(0, index),      radius.index_select(0, index),     labels.index_select(0, index),
            translation.index_select(0, index), euler.index_select(0, index),      euler_mask.index_select(0, index),
            sign.index_select(0, index),        sign_mask.index_select(0, index),  rotation.index_select(0, index),
            symmetries.index_select(0, index),  compared.index_select(0, index)};
  }
  Tensors slice(std::int64_t begin, std::int64_t end) const {
    return select(torch::arange(begin, end, torch::kInt64));
  }
};

Tensors to_tensors(const std::vector<PrimitiveSample>& samples, int points) {
  const auto m = static_cast<std::int64_t>(samples.size());
  std::vector<ObjectPoints> objects;
  objects.reserve(samples.size());
  std::vector<std::int64_t> labels;
  Tensors t;
  t.translation = torch::empty({m, 3}, torch::kFloat32);
  t.euler = torch::empty({m, 3}, torch::kFloat32);
  t.euler_mask = torch::ones({m, 3}, torch::kFloat32);
  t.sign = torch::empty({m, 1}, torch::kFloat32);
  t.sign_mask = torch::empty({m, 1}, torch::kFloat32);
  auto tr = t.translation.accessor<float, 2>();
  auto eu = t.euler.accessor<float, 2>();
  auto em = t.euler_mask.accessor<float, 2>();
  auto sg = t.sign.accessor<float, 2>();
  auto sm = t.sign_mask.accessor<float, 2>();
  std::vector<LossSymmetries> symmetries;
  std::size_t most = 1;
  for (const PrimitiveSample& s : samples) {
    symmetries.push_back(s.model ? loss_symmetries(*s.model) : LossSymmetries{});
    most = std::max(most, symmetries.back().rotations.size());
  }
  t.rotation = torch::empty({m, 3, 3}, torch::kFloat32);
  t.symmetries = torch::empty({m, static_cast<std::int64_t>(most), 3, 3}, torch::kFloat32);
  t.compared = torch::empty({m, 3, 3}, torch::kFloat32);
  auto ro = t.rotation.accessor<float, 3>();
  auto sy = t.symmetries.accessor<float, 4>();
  auto co = t.compared.accessor<float, 3>();
  for (std::int64_t i = 0; i < m; ++i) {
    const PrimitiveSample& s = samples[static_cast<std::size_t>(i)];
    objects.push_back(s.points);
    labels.push_back(s.label);
    const Eigen::Vector3d target = translation_target(s.T_cam_obj, s.points);
    const Eigen::Vector3d e = euler_target(s.T_world_obj());
    const bool defined = s.model && psi_sign_defined(*s.model);
    for (int k = 0; k < 3; ++k) tr[i][k] = static_cast<float>(target[k]);
    eu[i][0] = static_cast<float>(e.x());
    eu[i][1] = static_cast<float>(e.y());
    eu[i][2] = static_cast<float>(std::abs(e.z()));
    em[i][2] = defined ? 1.0f : 0.0f;
    sg[i][0] = e.z() > 0 ? 1.0f : 0.0f;
    sm[i][0] = defined ? 1.0f : 0.0f;
    const Eigen::Matrix3d R = s.T_world_obj().linear();
    const LossSymmetries& l = symmetries[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < most; ++k) {
      const Eigen::Matrix3d& S = l.rotations[k < l.rotations.size() ? k : 0];  // the identity pads
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) sy[i][static_cast<std::int64_t>(k)][r][c] = static_cast<float>(S(r, c));
      }
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        ro[i][r][c] = static_cast<float>(R(r, c));
        co[i][r][c] = static_cast<float>(l.compared(r, c));
      }
    }
  }
  t.points = detail::points_tensor(objects, points);
  t.radius = detail::radius_tensor(objects);
  t.labels = torch::tensor(labels, torch::kInt64);
  return t;
}

struct EpochData {
  SampleSet set;
  Tensors tensors;
};

// The seed of epoch `epoch`'s train split under fresh_data (SplitMix64's finaliser, as the splits').
std::uint64_t fresh_data_seed(std::uint64_t seed, int epoch) {
  std::uint64_t x = seed * 0x100000001B3ull + static_cast<std::uint64_t>(epoch) + 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// One sample's score: `value` is the error (cm, degrees) or 1 / 0 for right / wrong; NaN where the
// sample does not count (the sign of a cylinder's psi).
struct Scores {
  double loss = 0;                  // the task's loss alone, mean over the samples
  std::vector<double> value;        // per sample
  double mean() const {
    double sum = 0, n = 0;
    for (double v : value) {
      if (!std::isnan(v)) {
        sum += v;
        n += 1;
      }
    }
    return n > 0 ? sum / n : kNaN;
  }
};

// What differs between the networks; train() below does the rest.
class Trainee {
 public:
  virtual ~Trainee() = default;
  virtual std::shared_ptr<torch::nn::Module> net() = 0;
  // The loss of a training batch (with the regulariser) and its right answers among `counted`.
  virtual torch::Tensor loss(const Tensors& batch, const torch::Tensor& points, double& correct, double& counted) = 0;
  // Evaluation mode: the loss alone and each sample's score.
  virtual Scores score(const Tensors& data, const std::vector<PrimitiveSample>& samples) = 0;
  virtual bool scores_are_errors() const = 0;  // value is an error (else right / wrong)
  virtual void save(const std::string& dir) = 0;
  virtual void load(const std::string& dir) = 0;
};

class ClassifierTrainee : public Trainee {
 public:
  explicit ClassifierTrainee(const TrainParams& p) : params_(p), classifier_(p.classifier, p.seed) {}
  std::shared_ptr<torch::nn::Module> net() override { return classifier_.impl().net.ptr(); }
  torch::Tensor loss(const Tensors& batch, const torch::Tensor& points, double& correct, double& counted) override {
    const detail::ClassifierOutput out = classifier_.impl().net->forward(points, batch.radius);
    correct += out.log_probabilities.argmax(1).eq(batch.labels).sum().item<double>();
    counted += static_cast<double>(batch.labels.size(0));
    return torch::nll_loss(out.log_probabilities, batch.labels) +  // eq. 3.6
           params_.orthogonality_weight * detail::orthogonality_penalty(out.feature_transform);  // eq. 3.4
  }
  Scores score(const Tensors& data, const std::vector<PrimitiveSample>&) override {
    c10::InferenceMode inference;
    auto& net = classifier_.impl().net;
    net->eval();
    Scores s;
    const torch::Tensor logp = net->forward(data.points, data.radius).log_probabilities;
    s.loss = torch::nll_loss(logp, data.labels).item<double>();
    const torch::Tensor right = logp.argmax(1).eq(data.labels).to(torch::kFloat64).contiguous();
    s.value.assign(right.data_ptr<double>(), right.data_ptr<double>() + right.numel());
    return s;
  }
  bool scores_are_errors() const override { return false; }
  void save(const std::string& dir) override { classifier_.save(dir); }
  void load(const std::string& dir) override { classifier_ = PointNetClassifier::load(dir); }
  PointNetClassifier& classifier() { return classifier_; }

 private:
  TrainParams params_;
  PointNetClassifier classifier_;
};

class PoseTrainee : public Trainee {
 public:
  PoseTrainee(PoseTask task, const TrainParams& p) : task_(task), params_(p), regressor_(config(task, p), p.seed) {}
  static RegressorConfig config(PoseTask task, const TrainParams& p) {
    RegressorConfig c;
    c.task = task;
    c.points = p.classifier.points;
    c.global_features = p.classifier.global_features;
    c.point_features = p.classifier.point_features;
    c.classes = p.classifier.classes;
    c.rotation_head = p.rotation_head;
    return c;
  }
  std::shared_ptr<torch::nn::Module> net() override { return regressor_.impl().net.ptr(); }

  torch::Tensor loss(const Tensors& batch, const torch::Tensor& points, double& correct, double& counted) override {
    const detail::RegressorOutput out = forward(batch, points);
    if (task_ == PoseTask::sign) {
      correct += (out.values.gt(0).to(torch::kFloat32).eq(batch.sign).to(torch::kFloat32) * batch.sign_mask)
                     .sum()
                     .item<double>();
      counted += batch.sign_mask.sum().item<double>();
    }
    torch::Tensor l = task_loss(out.values, batch);
    if (out.feature_transform.defined()) {
      l = l + params_.orthogonality_weight * detail::orthogonality_penalty(out.feature_transform);  // eq. 3.4
    }
    return l;
  }

  Scores score(const Tensors& data, const std::vector<PrimitiveSample>& samples) override {
    c10::InferenceMode inference;
    regressor_.impl().net->eval();
    const torch::Tensor values = forward(data, data.points).values;
    Scores s;
    s.loss = task_loss(values, data).item<double>();
    const torch::Tensor v = values.to(torch::kFloat64).contiguous();
    const torch::Tensor rotations = six_d() ? detail::rotation_from_6d(v).contiguous() : torch::Tensor();
    const auto width = static_cast<std::size_t>(v.size(1));
    const double* p = v.data_ptr<double>();
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const PrimitiveSample& sample = samples[i];
      const double* row = p + i * width;
      switch (task_) {
        case PoseTask::translation: {
          const Eigen::Vector3d t = sample.points.centroid.cast<double>() +
                                    static_cast<double>(sample.points.radius_m) * Eigen::Vector3d(row[0], row[1], row[2]);
          s.value.push_back(100.0 * (t - sample.T_cam_obj.translation()).norm());  // cm
          break;
        }
        case PoseTask::rotation: {
          Eigen::Matrix3d R;
          if (six_d()) {
            // The 6D head's own rotation, psi's sign included.
            const double* r = rotations.data_ptr<double>() + 9 * i;
            for (int a = 0; a < 3; ++a) {
              for (int b = 0; b < 3; ++b) R(a, b) = r[3 * a + b];
            }
          } else {
            // Network 2 alone: psi's sign from the truth (network 3 predicts it).
            const bool positive = euler_target(sample.T_world_obj()).z() > 0;
            R = rotation_from_outputs(Eigen::Vector3d(row[0], row[1], row[2]), positive);
          }
          s.value.push_back(rotation_error_rad(R, sample.T_world_obj().linear(), *sample.model) * 180.0 / M_PI);
          break;
        }
        case PoseTask::sign: {
          if (!psi_sign_defined(*sample.model)) {
            s.value.push_back(kNaN);
          } else {
            const bool positive = euler_target(sample.T_world_obj()).z() > 0;
            s.value.push_back((row[0] > 0) == positive ? 1.0 : 0.0);
          }
          break;
        }
      }
    }
    return s;
  }
  bool scores_are_errors() const override { return task_ != PoseTask::sign; }
  void save(const std::string& dir) override { regressor_.save(dir); }
  void load(const std::string& dir) override {
    regressor_ = PointNetRegressor::load(dir);
    if (regressor_.config().task != task_) {
      throw FormatError((fs::path(dir) / kModelInfoFile).string(), std::string("task '") +
                        pose_task_name(regressor_.config().task) + "', not '" + pose_task_name(task_) + "'");
    }
  }

 private:
  detail::RegressorOutput forward(const Tensors& batch, const torch::Tensor& points) {
    // The class as a one-hot vector concatenated to every point ([PointNetGrasp] Fig. 3.4): the truth
    // while training and scoring, the classifier's prediction in use.
    const torch::Tensor one_hot = torch::one_hot(batch.labels, params_.classifier.classes).to(torch::kFloat32);
    const torch::Tensor input =
        torch::cat({points, one_hot.unsqueeze(2).expand({points.size(0), one_hot.size(1), points.size(2)})}, 1);
    return regressor_.impl().net->forward(input);
  }
  bool six_d() const { return task_ == PoseTask::rotation && params_.rotation_head == RotationHead::six_d; }
  // L1 or L2 (eqs. 3.9, 3.10) for networks 1 and 2, over the targets that count; the binary
  // cross-entropy of the sigmoid (eqs. 3.11, 3.12) for network 3, over the samples whose sign is
  // defined; the 6D head: the rotation distance minimised over the symmetries (rotation_6d.hpp).
  torch::Tensor task_loss(const torch::Tensor& values, const Tensors& batch) const {
    if (six_d()) {
      return detail::symmetric_rotation_loss(detail::rotation_from_6d(values), batch.rotation, batch.symmetries,
                                             batch.compared, params_.loss == RegressionLoss::l2);
    }
    if (task_ == PoseTask::sign) {
      const torch::Tensor bce = torch::binary_cross_entropy_with_logits(values, batch.sign, batch.sign_mask, {},
                                                                        at::Reduction::Sum);
      return bce / batch.sign_mask.sum().clamp_min(1.0);
    }
    const torch::Tensor& target = task_ == PoseTask::translation ? batch.translation : batch.euler;
    const torch::Tensor mask = task_ == PoseTask::translation ? torch::ones_like(target) : batch.euler_mask;
    const torch::Tensor d = values - target;
    const torch::Tensor per = params_.loss == RegressionLoss::l1 ? d.abs() : d.pow(2);
    return (per * mask).sum() / mask.sum().clamp_min(1.0);
  }

  PoseTask task_;
  TrainParams params_;
  PointNetRegressor regressor_;
};

// Scores over a whole set, in batches (batch norm in evaluation mode: no batch effects).
Scores score_all(Trainee& trainee, const Tensors& data, const std::vector<PrimitiveSample>& samples) {
  Scores all;
  constexpr std::int64_t kBatch = 64;
  const std::int64_t m = data.points.size(0);
  double loss = 0;
  for (std::int64_t begin = 0; begin < m; begin += kBatch) {
    const std::int64_t end = std::min(m, begin + kBatch);
    const std::vector<PrimitiveSample> part(samples.begin() + begin, samples.begin() + end);
    const Scores s = trainee.score(data.slice(begin, end), part);
    loss += s.loss * static_cast<double>(end - begin);
    all.value.insert(all.value.end(), s.value.begin(), s.value.end());
  }
  all.loss = m > 0 ? loss / static_cast<double>(m) : kNaN;
  return all;
}

void append_log_row(const std::string& path, const EpochReport& r) {
  std::ofstream f(path, std::ios::app);
  if (!f) throw IoError(path, "cannot write the training log");
  char line[256];
  std::snprintf(line, sizeof line, "%d,%.6g,%.6f,%.6f,%.6f,%.6f,%.6f,%.3f\n", r.epoch, r.learning_rate, r.train_loss,
                r.train_accuracy, r.validation_loss, r.validation_accuracy, r.validation_error, r.seconds);
  f << line;
  if (!f) throw IoError(path, "cannot write the training log");
}

// The rows of training_log.csv (every epoch of the run, resumed ones included), for the curves.
std::vector<EpochReport> read_log_rows(const std::string& path) {
  std::ifstream f(path);
  std::vector<EpochReport> rows;
  std::string line;
  std::getline(f, line);  // the header
  while (std::getline(f, line)) {
    EpochReport r;
    char* p = line.data();
    double* fields[] = {&r.learning_rate, &r.train_loss, &r.train_accuracy, &r.validation_loss,
                        &r.validation_accuracy, &r.validation_error, &r.seconds};
    r.epoch = static_cast<int>(std::strtol(p, &p, 10));
    for (double* field : fields) {
      if (*p == ',') ++p;
      *field = std::strtod(p, &p);  // "nan" reads as NaN
    }
    rows.push_back(r);
  }
  return rows;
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
                               std::vector<double>* per_class, std::vector<std::vector<int>>* confusion) {
  const auto k = static_cast<std::size_t>(classifier.config().classes);
  std::vector<double> right(k, 0), total(k, 0);
  if (confusion) confusion->assign(k, std::vector<int>(k, 0));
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
        if (confusion) (*confusion)[label][static_cast<std::size_t>(predictions[i].label)] += 1;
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

namespace {

TrainSummary train(Trainee& trainee, const std::string& task, const TrainParams& params_in,
                   const std::function<void(const TrainProgress&)>& on_step,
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
  if (params.resume) {
    const std::string path = require_model_file(params.out_dir, kTrainingFile);
    const nlohmann::json state = io::read_json_file(path);
    if (!state.contains("params") || !state["params"].is_object()) throw FormatError(path, "key 'params' must be an object");
    const nlohmann::json want = fixed_params(params, task);
    nlohmann::json had = state["params"];
    if (task == "rotation" && !had.contains("rotation_head")) had["rotation_head"] = "euler";
    // A folder trained before the per-point width was recorded had g / 16.
    if (!had.contains("point_features") && had.contains("global_features") && had["global_features"].is_number_integer()) {
      had["point_features"] = had["global_features"].get<int>() / 16;
    }
    for (const auto& [key, value] : want.items()) {
      if (!had.contains(key) || had[key] != value) {
        throw InvalidArgument("--resume: " + key + " is " + value.dump() + ", but the run in " + params.out_dir +
                              " used " + (had.contains(key) ? had[key].dump() : "nothing") +
                              " (" + path + ")");
      }
    }
    done = static_cast<int>(io::json_number(state, "epochs_done", path));
    trainee.load(params.out_dir);
  } else if (fs::exists(dir / kModelInfoFile) || fs::exists(dir / kTrainingFile)) {
    throw InvalidArgument("model folder " + params.out_dir +
                          " holds a model already: pass --resume to go on training it, or choose another folder");
  }
  summary.first_epoch = done + 1;

  // The train samples of an epoch: the one train split, or with fresh_data a train split of its own
  // drawn from (seed, epoch) (its own models and poses), so that a resumed run sees the same data.
  const auto epoch_train_set = [&params](int epoch) {
    SampleSourceParams data = params.data;
    if (params.fresh_data) data.seed = fresh_data_seed(params.seed, epoch);
    EpochData e;
    e.set = make_primitive_samples(data, Split::train, params.train_frames);
    if (e.set.samples.size() >= 2) e.tensors = to_tensors(e.set.samples, params.classifier.points);
    return e;
  };
  const Stopwatch data_clock;
  EpochData train = epoch_train_set(done + 1);
  const SampleSet validation = make_primitive_samples(params.data, Split::validation, params.validation_frames);
  summary.data_seconds = data_clock.seconds();
  summary.train_samples = static_cast<int>(train.set.samples.size());
  summary.validation_samples = static_cast<int>(validation.samples.size());
  summary.skipped_frames = train.set.skipped + validation.skipped;
  if (train.set.samples.size() < 2 || validation.samples.empty()) {
    throw InvalidArgument("train " + task + ": the splits hold " + std::to_string(train.set.samples.size()) +
                          " train and " + std::to_string(validation.samples.size()) +
                          " validation samples; more frames are needed (train >= 2, validation >= 1)");
  }
  const Tensors val_t = to_tensors(validation.samples, params.classifier.points);

  const std::shared_ptr<torch::nn::Module> net = trainee.net();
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
    log << "epoch,learning_rate,train_loss,train_accuracy,validation_loss,validation_accuracy,validation_error,seconds\n";
  }

  std::future<EpochData> next;  // fresh_data: the next epoch's samples, made while this one trains
  for (int epoch = done + 1; epoch <= params.epochs; ++epoch) {
    const Stopwatch clock;
    if (params.fresh_data && epoch > done + 1) {
      train = next.get();
      if (train.set.samples.size() < 2) {
        throw InvalidArgument("train " + task + ": epoch " + std::to_string(epoch) + "'s train split holds " +
                              std::to_string(train.set.samples.size()) + " samples; more frames are needed");
      }
    }
    if (params.fresh_data && epoch < params.epochs) next = std::async(std::launch::async, epoch_train_set, epoch + 1);
    const Tensors& train_t = train.tensors;
    const std::int64_t m = train_t.points.size(0);
    // Steps of `batch` samples; a last step of one sample is dropped (batch norm needs two).
    const std::int64_t steps = m / params.batch + (m % params.batch >= 2 ? 1 : 0);
    EpochReport report;
    report.epoch = epoch;
    report.learning_rate = params.learning_rate * std::pow(params.lr_decay, (epoch - 1) / params.lr_decay_epochs);
    for (auto& group : optimiser.param_groups()) {
      static_cast<torch::optim::AdamOptions&>(group.options()).lr(report.learning_rate);
    }
    torch::manual_seed(params.seed * 1000003ull + static_cast<std::uint64_t>(epoch));
    const torch::Tensor order = torch::randperm(m, torch::kInt64);
    net->train();
    double loss_sum = 0, correct = 0, counted = 0, seen = 0;
    for (std::int64_t s = 0; s < steps; ++s) {
      const torch::Tensor index = order.slice(0, s * params.batch, std::min<std::int64_t>(m, (s + 1) * params.batch));
      const Tensors batch = train_t.select(index);
      torch::Tensor x = batch.points;
      if (params.jitter > 0) x = x + (torch::randn_like(x) * params.jitter).clamp(-5 * params.jitter, 5 * params.jitter);
      const torch::Tensor loss = trainee.loss(batch, x, correct, counted);
      optimiser.zero_grad();
      loss.backward();
      optimiser.step();
      const auto b = static_cast<double>(index.size(0));
      loss_sum += loss.item<double>() * b;
      seen += b;
      if (on_step) on_step({epoch, params.epochs, static_cast<int>(s + 1), static_cast<int>(steps), loss_sum / seen});
    }
    report.train_loss = loss_sum / seen;
    report.train_accuracy = counted > 0 ? correct / counted : kNaN;
    const Scores val = score_all(trainee, val_t, validation.samples);
    report.validation_loss = val.loss;
    report.validation_accuracy = trainee.scores_are_errors() ? kNaN : val.mean();
    report.validation_error = trainee.scores_are_errors() ? val.mean() : kNaN;
    report.seconds = clock.seconds();

    // The checkpoint: weights and model.json, the optimiser, then training.json (the epoch done).
    trainee.save(params.out_dir);
    const std::string checkpoint = (dir / kCheckpointFile).string();
    try {
      torch::save(optimiser, checkpoint);
    } catch (const c10::Error& e) {
      throw IoError(checkpoint, "cannot write the checkpoint (" + std::string(e.what_without_backtrace()) + ")");
    }
    io::write_json_file(training_path, {{"epochs_done", epoch}, {"params", fixed_params(params, task)}});
    append_log_row(log_path, report);
    detail::write_learning_curves((dir / kCurvesFile).string(), read_log_rows(log_path),
                                  task == "translation" ? "validation error (cm)"
                                  : task == "rotation"  ? "validation error (degrees)"
                                                        : "accuracy");
    summary.epochs.push_back(report);
    if (on_epoch) on_epoch(report);
  }
  if (next.valid()) next.wait();

  if (params.test_frames > 0) {
    const SampleSet test = make_primitive_samples(params.data, Split::test, params.test_frames);
    summary.test_samples = static_cast<int>(test.samples.size());
    summary.skipped_frames += test.skipped;
    if (auto* classify = dynamic_cast<ClassifierTrainee*>(&trainee)) {
      summary.test_accuracy =
          classification_accuracy(classify->classifier(), test.samples, &summary.test_class_accuracy, &summary.test_confusion);
    } else if (!test.samples.empty()) {
      const Scores scores = score_all(trainee, to_tensors(test.samples, params.classifier.points), test.samples);
      const auto k = static_cast<std::size_t>(params.classifier.classes);
      std::vector<double> sum(k, 0), n(k, 0);
      for (std::size_t i = 0; i < test.samples.size(); ++i) {
        const auto label = static_cast<std::size_t>(test.samples[i].label);
        if (label < k && !std::isnan(scores.value[i])) {
          sum[label] += scores.value[i];
          n[label] += 1;
        }
      }
      std::vector<double>& per_class = trainee.scores_are_errors() ? summary.test_class_error : summary.test_class_accuracy;
      per_class.assign(k, kNaN);
      for (std::size_t c = 0; c < k; ++c) {
        if (n[c] > 0) per_class[c] = sum[c] / n[c];
      }
      (trainee.scores_are_errors() ? summary.test_error : summary.test_accuracy) = scores.mean();
    }
  }
  return summary;
}

}  // namespace

TrainSummary train_classifier(const TrainParams& params, const std::function<void(const TrainProgress&)>& on_step,
                              const std::function<void(const EpochReport&)>& on_epoch) {
  params.validate();  // before the network is made from params.classifier
  ClassifierTrainee trainee(params);
  return train(trainee, "classify", params, on_step, on_epoch);
}

TrainSummary train_pose_network(PoseTask task, const TrainParams& params,
                                const std::function<void(const TrainProgress&)>& on_step,
                                const std::function<void(const EpochReport&)>& on_epoch) {
  params.validate();
  PoseTrainee trainee(task, params);
  return train(trainee, pose_task_name(task), params, on_step, on_epoch);
}

}  // namespace pose6d::learn
