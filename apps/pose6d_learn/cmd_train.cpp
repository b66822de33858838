// pose6d train: trains a network of the learn stage and writes its model folder. Compiled into
// pose6d-learn (main.cpp here), which `pose6d train` runs.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "progress.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "pose6d/learn/training.hpp"
#include "train_command.hpp"

namespace pose6d::cli {

namespace {

struct TrainOptions {
  std::string task = "classify";
  std::string loss = "l1";
  std::string rotation_head = "euler";  // the one that measured better (docs/learn.md)
  std::string synth = "primitives";
  std::string out;
  int epochs = 20;
  int batch = 32;
  int points = 256;
  int width = 256;
  int point_width = 0;
  int train_frames = 1400;
  int val_frames = 350;
  int test_frames = 0;
  int variants = 16;
  double learning_rate = 1e-3;
  double lr_decay = 0.7;
  int lr_decay_epochs = 20;
  std::uint64_t seed = 0;
  int threads = 1;
  bool resume = false;
  bool quiet = false;
  bool fresh_data = false;
  bool no_size_feature = false;
  bool no_top_view = false;
};

// The test split's confusion matrix: a row per true class, a column per predicted class.
void print_confusion(const std::vector<std::vector<int>>& confusion) {
  const std::vector<std::string> names = learn::primitive_class_names();
  auto name = [&](std::size_t c) { return c < names.size() ? names[c] : "class" + std::to_string(c); };
  std::printf("  confusion (rows: true class, columns: predicted, in this order):\n");
  for (std::size_t r = 0; r < confusion.size(); ++r) {
    std::printf("    %-16s", name(r).c_str());
    for (const int n : confusion[r]) std::printf(" %5d", n);
    std::printf("\n");
  }
}

// One network: `task` into `out`.
void train_one(const TrainOptions& o, const std::string& task, const std::string& out) {
  learn::TrainParams params;
  params.classifier.points = o.points;
  params.classifier.global_features = o.width;
  params.classifier.point_features = o.point_width;
  params.classifier.size_feature = !o.no_size_feature;
  params.loss = o.loss == "l2" ? learn::RegressionLoss::l2 : learn::RegressionLoss::l1;
  params.rotation_head = learn::rotation_head_from_name(o.rotation_head);
  params.fresh_data = o.fresh_data;
  params.data.variants = o.variants;
  params.data.top_view = !o.no_top_view;
  params.train_frames = o.train_frames;
  params.validation_frames = o.val_frames;
  params.test_frames = o.test_frames;
  params.epochs = o.epochs;
  params.batch = o.batch;
  params.learning_rate = o.learning_rate;
  params.lr_decay = o.lr_decay;
  params.lr_decay_epochs = o.lr_decay_epochs;
  params.seed = o.seed;
  params.threads = o.threads;
  params.out_dir = out;
  params.resume = o.resume;

  const std::string head = task == "rotation" ? " (" + o.rotation_head + " head)" : "";
  const std::string point_width = ", per-point width " + std::to_string(params.classifier.point_width());
  std::printf("pose6d train: task %s%s, %d points, width %d%s, %d epochs of batch %d, seed %llu, %d thread(s)%s%s\n",
              task.c_str(), head.c_str(), o.points, o.width, point_width.c_str(), o.epochs, o.batch, static_cast<unsigned long long>(o.seed), o.threads,
              o.fresh_data ? ", fresh data every epoch" : "", o.resume ? ", resumed" : "");
  std::fflush(stdout);
  std::unique_ptr<ProgressBar> bar;
  const auto on_step = [&](const learn::TrainProgress& p) {
    if (p.step == 1) {
      bar = std::make_unique<ProgressBar>("epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs), p.steps,
                                          "steps", !o.quiet);
    }
    char note[64];
    std::snprintf(note, sizeof note, "loss %.4f", p.loss);
    bar->update(p.step, note);
  };
  const char* unit = task == "translation" ? "cm" : "deg";
  const auto on_epoch = [&](const learn::EpochReport& r) {
    std::printf("epoch %d/%d  lr %.3g  train loss %.4f", r.epoch, o.epochs, r.learning_rate, r.train_loss);
    if (!std::isnan(r.train_accuracy)) std::printf(" acc %.4f", r.train_accuracy);
    std::printf("  validation loss %.4f", r.validation_loss);
    if (!std::isnan(r.validation_accuracy)) std::printf(" acc %.4f", r.validation_accuracy);
    if (!std::isnan(r.validation_error)) std::printf(" error %.3f %s", r.validation_error, unit);
    std::printf("  %.1f s\n", r.seconds);
    std::fflush(stdout);
  };
  const learn::TrainSummary s = task == "classify"
                                    ? learn::train_classifier(params, on_step, on_epoch)
                                    : learn::train_pose_network(learn::pose_task_from_name(task), params, on_step, on_epoch);
  std::printf("  data: %d train, %d validation samples (%d frame(s) skipped: too few points) in %.1f s\n",
              s.train_samples, s.validation_samples, s.skipped_frames, s.data_seconds);
  const std::vector<std::string> names = learn::primitive_class_names();
  const auto per_class = [&](const std::vector<double>& values) {
    std::printf("; per class:");
    for (std::size_t c = 0; c < values.size(); ++c) {
      std::printf(" %s %.3f", c < names.size() ? names[c].c_str() : "?", values[c]);
    }
    std::printf("\n");
  };
  if (s.test_accuracy >= 0) {
    std::printf("  test: %d samples, accuracy %.4f%s", s.test_samples, s.test_accuracy,
                task == "sign" ? " (where psi's sign is defined)" : "");
    per_class(s.test_class_accuracy);
    if (task == "classify") print_confusion(s.test_confusion);
  }
  if (s.test_error >= 0) {
    std::printf("  test: %d samples, mean %s error %.3f %s%s", s.test_samples, task.c_str(), s.test_error, unit,
                task != "rotation"      ? ""
                : o.rotation_head == "6d" ? " (modulo the symmetries, the 6D head's own sign of psi)"
                                          : " (modulo the symmetries, psi's sign from the truth)");
    per_class(s.test_class_error);
  }
  std::printf("  model folder: %s (model.json, %s.pt, checkpoint.pt, training.json, training_log.csv, training_curves.png)\n", out.c_str(),
              task == "classify" ? "classifier" : task.c_str());
}

void run_train(const TrainOptions& o) {
  if (o.task != "all") return train_one(o, o.task, o.out);
  // All four networks, one model folder each under --out.
  for (const char* task : {"classify", "translation", "rotation", "sign"}) {
    train_one(o, task, (std::filesystem::path(o.out) / task).string());
  }
}

}  // namespace

void add_train_options(CLI::App* cmd) {
  auto o = std::make_shared<TrainOptions>();
  cmd->description(
      "Trains a network of the learn stage on [PointNetGrasp]'s primitives (made on the fly: the single-object\n"
      "layout of `synth` with the D435 noise, radius filter, DBSCAN, FPS, unit-sphere normalisation) and writes\n"
      "a model folder: model.json, the weights, a checkpoint per epoch (--resume goes on from it) and\n"
      "training_log.csv. Deterministic on one thread for the same options.\n"
      "Example: pose6d train --task classify --synth primitives --out model --epochs 10 --threads 1");
  cmd->add_option("--task", o->task,
                  "classify: the PointNet classifier of [PointNetGrasp] section 3.4; translation, rotation (phi, theta,\n"
                  "|psi|), sign (of psi): its PointNet-like networks 1-3 of section 3.5; all: the four, into\n"
                  "OUT/classify, OUT/translation, OUT/rotation, OUT/sign")
      ->check(CLI::IsMember({"classify", "translation", "rotation", "sign", "all"}))
      ->capture_default_str();
  cmd->add_option("--rotation-head", o->rotation_head,
                  "rotation: 6d ([Zhou19]'s six numbers made a rotation by Gram-Schmidt, trained on the rotation\n"
                  "distance minimised over the part's symmetries; psi's sign included, so the sign network is not\n"
                  "needed for it) or euler ((phi, theta, |psi|) with --loss, [PointNetGrasp] Fig. C.2)")
      ->check(CLI::IsMember({"6d", "euler"}))
      ->capture_default_str();
  cmd->add_option("--loss", o->loss,
                  "translation and rotation: l1 or l2 ([PointNetGrasp] eqs. 3.9-3.10; the 6D head: the square root of\n"
                  "its rotation distance, or the distance itself)")
      ->check(CLI::IsMember({"l1", "l2"}))
      ->capture_default_str();
  cmd->add_option("--synth", o->synth, "the training data: primitives ([PointNetGrasp] Tables C.1 / C.2)")
      ->check(CLI::IsMember({"primitives"}))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "the model folder (created; one holding a model needs --resume)")->required();
  cmd->add_option("--epochs", o->epochs, "epochs in all (a resumed run counts the earlier ones)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--batch", o->batch, "samples per step (>= 2)")->check(CLI::Range(2, 100000))->capture_default_str();
  cmd->add_option("--points", o->points, "points per object (FPS), the network's input size")->capture_default_str();
  cmd->add_option("--width", o->width,
                  "global feature width g ([PointNet]: 1024), a multiple of 16; the fully connected layers are g / 2, g / 4")
      ->capture_default_str();
  cmd->add_option("--point-width", o->point_width,
                  "per-point feature width p ([PointNet]: 64): the point layers are p, p | p, 2p, g; 4 to g; 0: g / 16")
      ->capture_default_str();
  cmd->add_option("--train-frames", o->train_frames, "frames of the train split")->capture_default_str();
  cmd->add_option("--val-frames", o->val_frames, "frames of the validation split")->capture_default_str();
  cmd->add_option("--test-frames", o->test_frames, "frames of the test split, scored once after training (0: none)")
      ->capture_default_str();
  cmd->add_option("--variants", o->variants, "models per class, each with its own Table C.1 sizes")->capture_default_str();
  cmd->add_option("--learning-rate", o->learning_rate, "Adam's step size at epoch 1")->capture_default_str();
  // The step schedule of [PointNet]'s script by default; a long run wants a slower one (docs/learn.md).
  cmd->add_option("--lr-decay", o->lr_decay, "the step size is multiplied by this every --lr-decay-epochs epochs, in (0, 1]")
      ->capture_default_str();
  cmd->add_option("--lr-decay-epochs", o->lr_decay_epochs, "epochs between two decays of the step size (>= 1)")
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "the splits' data, the initial weights, the shuffles")->capture_default_str();
  cmd->add_option("--threads", o->threads, "torch and data threads")->check(CLI::Range(1, 256))->capture_default_str();
  cmd->add_flag("--resume", o->resume, "go on from the model folder's last checkpoint (the same options but --epochs)");
  cmd->add_flag("--quiet", o->quiet, "no progress bar (the epoch lines stay)");
  cmd->add_flag("--fresh-data", o->fresh_data,
                "a new train split every epoch (new models and poses, seeded by the seed and the epoch), made by a\n"
                "background thread while the epoch before trains");
  cmd->add_flag("--no-top-view", o->no_top_view,
                "Table C.2's angles in the camera frame (the camera sees each part's underside) instead of a camera\n"
                "looking down at the part's top");
  cmd->add_flag("--no-size-feature", o->no_size_feature,
                "leave the object's radius out of the classifier (the unit-sphere points alone, as [PointNetGrasp])");
  cmd->callback([o] { run_train(*o); });
}

}  // namespace pose6d::cli
