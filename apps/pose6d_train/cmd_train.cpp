// pose6d train: trains a network of the learn stage and writes its model folder. Compiled into
// pose6d-train (main.cpp here), which `pose6d train` runs.
#include <cmath>
#include <cstdint>
#include <cstdio>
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
  std::string synth = "primitives";
  std::string out;
  int epochs = 20;
  int batch = 32;
  int points = 256;
  int width = 256;
  int train_frames = 1400;
  int val_frames = 350;
  int test_frames = 0;
  int variants = 16;
  double learning_rate = 1e-3;
  std::uint64_t seed = 0;
  int threads = 1;
  bool resume = false;
  bool quiet = false;
};

void run_train(const TrainOptions& o) {
  if (o.task != "classify") {
    throw InvalidArgument("--task " + o.task + ": this build trains only 'classify' (the PointNet classifier) so far");
  }
  learn::TrainParams params;
  params.classifier.points = o.points;
  params.classifier.global_features = o.width;
  params.data.variants = o.variants;
  params.train_frames = o.train_frames;
  params.validation_frames = o.val_frames;
  params.test_frames = o.test_frames;
  params.epochs = o.epochs;
  params.batch = o.batch;
  params.learning_rate = o.learning_rate;
  params.seed = o.seed;
  params.threads = o.threads;
  params.out_dir = o.out;
  params.resume = o.resume;

  std::printf("pose6d train: task classify, %d points, width %d, %d epochs of batch %d, seed %llu, %d thread(s)%s\n",
              o.points, o.width, o.epochs, o.batch, static_cast<unsigned long long>(o.seed), o.threads,
              o.resume ? ", resumed" : "");
  std::fflush(stdout);
  std::unique_ptr<ProgressBar> bar;
  const learn::TrainSummary s = learn::train_classifier(
      params,
      [&](const learn::TrainProgress& p) {
        if (p.step == 1) {
          bar = std::make_unique<ProgressBar>("epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs), p.steps,
                                              "steps", !o.quiet);
        }
        char note[64];
        std::snprintf(note, sizeof note, "loss %.4f", p.loss);
        bar->update(p.step, note);
      },
      [&](const learn::EpochReport& r) {
        std::printf("epoch %d/%d  lr %.3g  train loss %.4f acc %.4f  validation loss %.4f acc %.4f  %.1f s\n", r.epoch,
                    o.epochs, r.learning_rate, r.train_loss, r.train_accuracy, r.validation_loss, r.validation_accuracy,
                    r.seconds);
        std::fflush(stdout);
      });
  std::printf("  data: %d train, %d validation samples (%d frame(s) skipped: too few points) in %.1f s\n",
              s.train_samples, s.validation_samples, s.skipped_frames, s.data_seconds);
  if (s.test_accuracy >= 0) {
    std::printf("  test: %d samples, accuracy %.4f; per class:", s.test_samples, s.test_accuracy);
    const std::vector<std::string> names = learn::primitive_class_names();
    for (std::size_t c = 0; c < s.test_class_accuracy.size(); ++c) {
      std::printf(" %s %.3f", c < names.size() ? names[c].c_str() : "?", s.test_class_accuracy[c]);
    }
    std::printf("\n");
  }
  std::printf("  model folder: %s (model.json, classifier.pt, checkpoint.pt, training.json, training_log.csv)\n",
              o.out.c_str());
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
  cmd->add_option("--task", o->task, "classify: the PointNet classifier of [PointNetGrasp] section 3.4")
      ->check(CLI::IsMember({"classify", "translation", "rotation", "sign", "all"}))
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
                  "global feature width g ([PointNet]: 1024); every layer is a fixed fraction of it, a multiple of 16")
      ->capture_default_str();
  cmd->add_option("--train-frames", o->train_frames, "frames of the train split")->capture_default_str();
  cmd->add_option("--val-frames", o->val_frames, "frames of the validation split")->capture_default_str();
  cmd->add_option("--test-frames", o->test_frames, "frames of the test split, scored once after training (0: none)")
      ->capture_default_str();
  cmd->add_option("--variants", o->variants, "models per class, each with its own Table C.1 sizes")->capture_default_str();
  cmd->add_option("--learning-rate", o->learning_rate, "Adam's step size at epoch 1")->capture_default_str();
  cmd->add_option("--seed", o->seed, "the splits' data, the initial weights, the shuffles")->capture_default_str();
  cmd->add_option("--threads", o->threads, "torch and data threads")->check(CLI::Range(1, 256))->capture_default_str();
  cmd->add_flag("--resume", o->resume, "go on from the model folder's last checkpoint (the same options but --epochs)");
  cmd->add_flag("--quiet", o->quiet, "no progress bar (the epoch lines stay)");
  cmd->callback([o] { run_train(*o); });
}

}  // namespace pose6d::cli
