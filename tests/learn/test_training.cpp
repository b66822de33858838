// Training the classifier: the loss goes down, checkpoints resume exactly, the CLI.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pose6d/core/error.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/learn/classifier.hpp"
#include "pose6d/learn/training.hpp"
#include "learn_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::learn;
using pose6d::learn::test::tiny;
using pose6d::test::expect_contains;
using pose6d::test::expect_error;
using pose6d::test::read_text;
using pose6d::test::run_cli;
using pose6d::test::TempDir;
namespace fs = std::filesystem;

namespace {

std::size_t lines(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

}  // namespace

TEST(Training, ATinyRunLowersTheLossAndResumesExactly) {
  TempDir dir;
  int steps = 0;
  const TrainSummary full = train_classifier(tiny(dir.file("full"), 6), [&](const TrainProgress&) { ++steps; });
  ASSERT_EQ(full.epochs.size(), 6u);
  // Steps of 16 samples, a last one of fewer (but at least two) included.
  const int m = full.train_samples;
  EXPECT_GE(m, 60);
  EXPECT_EQ(steps, 6 * (m / 16 + (m % 16 >= 2 ? 1 : 0)));
  // The loss goes down: the last epoch's mean training loss (with the regulariser) at least 10 %
  // under the first's, which starts near ln 7 = 1.95 for seven classes.
  EXPECT_GT(full.epochs.front().train_loss, 1.5);
  EXPECT_LT(full.epochs.back().train_loss, 0.9 * full.epochs.front().train_loss);
  EXPECT_EQ(lines(read_text(dir.file("full/training_log.csv"))), 1u + 6u);  // header + a row per epoch
  // The learning curves beside the log: a PNG of two 640 x 480 panels side by side.
  const ColorImage curves = io::read_color(dir.file("full/training_curves.png"));
  EXPECT_EQ(curves.width, 1280);
  EXPECT_EQ(curves.height, 480);

  // Three epochs, then --resume to six: the same losses and weights as the uninterrupted run, bit for bit.
  train_classifier(tiny(dir.file("split"), 3));
  TrainParams more = tiny(dir.file("split"), 6);
  more.resume = true;
  const TrainSummary rest = train_classifier(more);
  EXPECT_EQ(rest.first_epoch, 4);
  ASSERT_EQ(rest.epochs.size(), 3u);
  EXPECT_EQ(rest.epochs.back().train_loss, full.epochs.back().train_loss);
  EXPECT_EQ(lines(read_text(dir.file("split/training_log.csv"))), 1u + 6u);
  SampleSourceParams probe_params = tiny("", 1).data;
  probe_params.points = 64;
  std::vector<ObjectPoints> in;
  for (const PrimitiveSample& s : make_primitive_samples(probe_params, Split::test, 7).samples) in.push_back(s.points);
  ASSERT_FALSE(in.empty());
  const auto a = PointNetClassifier::load(dir.file("full")).classify(in);
  const auto b = PointNetClassifier::load(dir.file("split")).classify(in);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].probabilities, b[i].probabilities);
}

TEST(Training, RefusesToOverwriteAModelAndAResumeWithOtherParameters) {
  TempDir dir;
  train_classifier(tiny(dir.file("m"), 1));
  expect_error<InvalidArgument>([&] { train_classifier(tiny(dir.file("m"), 2)); }, {"holds a model already", "--resume"});
  TrainParams other = tiny(dir.file("m"), 2);
  other.resume = true;
  other.seed = 5;
  expect_error<InvalidArgument>([&] { train_classifier(other); }, {"--resume: seed is 5", "used 4", "training.json"});
  // The per-point width is part of the network: g = 128 had p = 8.
  TrainParams wider = tiny(dir.file("m"), 2);
  wider.resume = true;
  wider.classifier.point_features = 16;
  expect_error<InvalidArgument>([&] { train_classifier(wider); }, {"--resume: point_features is 16", "used 8"});
  wider.classifier.point_features = 8;  // stated, the same as the default g / 16
  EXPECT_EQ(train_classifier(wider).first_epoch, 2);
  TrainParams none = tiny(dir.file("nothing"), 2);
  none.resume = true;
  expect_error<IoError>([&] { train_classifier(none); }, {"nothing"});
  TrainParams bad = tiny(dir.file("b"), 1);
  bad.batch = 1;
  expect_error<InvalidArgument>([&] { train_classifier(bad); }, {"TrainParams.batch", ">= 2"});
}

TEST(TrainCli, TrainsWithProgressAndWritesTheModelFolder) {
  TempDir dir;
  const std::string args = " --points 32 --width 64 --train-frames 28 --val-frames 14 --test-frames 14 --variants 1 "
                           "--epochs 2 --batch 8 --seed 2 --threads 1";
  const auto r = run_cli("train --task classify --synth primitives --out " + dir.file("m") + args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "epoch 2/2");
  expect_contains(r.output, "validation loss");
  expect_contains(r.output, "4/4 steps");  // the progress bar's last state (28 samples in steps of 8)
  expect_contains(r.output, "test: 14 samples");
  for (const char* f : {"model.json", "classifier.pt", "checkpoint.pt", "training.json", "training_log.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(dir.file(std::string("m/") + f))) << f;
  }
  const auto again = run_cli("train --out " + dir.file("m") + args);
  EXPECT_EQ(again.exit_code, 1);
  expect_contains(again.output, "holds a model already");
  const auto resumed = run_cli("train --resume --out " + dir.file("m") + args.substr(0, args.find("--epochs")) +
                               "--epochs 3 --batch 8 --seed 2 --threads 1");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  expect_contains(resumed.output, "epoch 3/3");
  const auto task = run_cli("train --task yaw --out " + dir.file("r"));
  EXPECT_NE(task.exit_code, 0);
  expect_contains(task.output, "--task");
}

// --lr-decay and --lr-decay-epochs set the step schedule: the log's learning_rate column is the
// schedule lr * decay^floor((epoch - 1) / decay_epochs), and a decay outside (0, 1] is refused by name.
TEST(TrainCli, TheLearningRateScheduleComesFromTheCommandLine) {
  TempDir dir;
  const std::string args = " --points 32 --width 64 --train-frames 16 --val-frames 8 --variants 1 --epochs 3 --batch 8 "
                           "--seed 2 --threads 1 --quiet --learning-rate 0.002";
  const auto r = run_cli("train --task classify --out " + dir.file("m") + args + " --lr-decay 0.5 --lr-decay-epochs 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream log(dir.file("m/training_log.csv"));
  std::string line;
  std::getline(log, line);  // the header
  std::vector<double> rates;
  while (std::getline(log, line)) rates.push_back(std::stod(line.substr(line.find(',') + 1)));
  ASSERT_EQ(rates.size(), 3u);
  EXPECT_DOUBLE_EQ(rates[0], 0.002);
  EXPECT_DOUBLE_EQ(rates[1], 0.002);
  EXPECT_DOUBLE_EQ(rates[2], 0.001);
  const auto bad = run_cli("train --task classify --out " + dir.file("b") + args + " --lr-decay 0");
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  expect_contains(bad.output, "lr_decay");
}

TEST(Training, TheConfusionMatrixCountsEachSampleOnceAtItsTrueAndPredictedClass) {
  ClassifierConfig c;
  c.points = 64;
  c.global_features = 64;
  const PointNetClassifier net(c, 3);
  SampleSourceParams p = tiny("", 1).data;
  p.points = 64;
  const std::vector<PrimitiveSample> samples = make_primitive_samples(p, Split::test, 21).samples;
  ASSERT_GE(samples.size(), 14u);
  std::vector<std::vector<int>> confusion;
  std::vector<double> per_class;
  const double accuracy = classification_accuracy(net, samples, &per_class, &confusion);
  // Independently: classify each sample alone and count.
  std::vector<std::vector<int>> expected(7, std::vector<int>(7, 0));
  int right = 0;
  for (const PrimitiveSample& s : samples) {
    const int predicted = net.classify({s.points}).front().label;
    expected[static_cast<std::size_t>(s.label)][static_cast<std::size_t>(predicted)] += 1;
    right += predicted == s.label ? 1 : 0;
  }
  EXPECT_EQ(confusion, expected);
  EXPECT_DOUBLE_EQ(accuracy, static_cast<double>(right) / static_cast<double>(samples.size()));
}
