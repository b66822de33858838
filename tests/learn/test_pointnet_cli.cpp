// `pose6d locate --classify` and `pose6d estimate --method pointnet` from the command line: pose6d
// hands them to pose6d-learn, which labels each located object (--json, the text, the overlay) and
// names a bad model folder or a sequence it does not take.
#include <gtest/gtest.h>

#include <filesystem>

#include "pose6d/io/image_io.hpp"
#include "pose6d/learn/classifier.hpp"
#include "pose6d/learn/pose_regressor.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::learn;
using pose6d::test::expect_contains;
using pose6d::test::run_cli;
using pose6d::test::TempDir;
namespace fs = std::filesystem;

TEST(PointNetCli, LocateClassifyLabelsEachObjectAndRefusesWhatItCannotTake) {
  TempDir dir;
  ClassifierConfig c;
  c.points = 64;
  c.global_features = 64;
  PointNetClassifier(c, 1).save(dir.file("m/classify"));
  for (PoseTask task : {PoseTask::translation, PoseTask::rotation, PoseTask::sign}) {
    RegressorConfig r;
    r.task = task;
    r.points = 64;
    r.global_features = 64;
    PointNetRegressor(r, 2).save(dir.file(std::string("m/") + pose_task_name(task)));
  }
  io::write_png16(dir.file("box.png"), synth::make_box_scene({}).depth);  // the D435 camera, locate's default

  const auto json = run_cli("locate --depth " + dir.file("box.png") + " --classify " + dir.file("m") + " --json --overlay " +
                            dir.file("o.png"));
  ASSERT_EQ(json.exit_code, 0) << json.output;
  expect_contains(json.output, "\"class\": \"");
  expect_contains(json.output, "\"class_probability\": ");
  EXPECT_TRUE(fs::is_regular_file(dir.file("o.png")));
  // Without --classify no class: pose6d runs it itself.
  const auto plain = run_cli("locate --depth " + dir.file("box.png") + " --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(plain.output.find("\"class\""), std::string::npos);

  const auto missing = run_cli("locate --depth " + dir.file("box.png") + " --classify " + dir.file("nothing"));
  EXPECT_EQ(missing.exit_code, 1);
  expect_contains(missing.output, dir.file("nothing"));
  fs::create_directories(dir.file("seq"));
  fs::copy_file(dir.file("box.png"), dir.file("seq/000.png"));
  const auto sequence = run_cli("locate --depth " + dir.file("seq") + " --classify " + dir.file("m"));
  EXPECT_EQ(sequence.exit_code, 1);
  expect_contains(sequence.output, "one frame at a time");
  // estimate --method pointnet goes to pose6d-learn too, which knows the method and its --model.
  const auto help = run_cli("estimate --method pointnet --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  expect_contains(help.output, "--model");
}
