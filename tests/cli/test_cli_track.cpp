// pose6d track end to end: a rendered depth sequence of a moving LM-O model in a folder, the first
// pose as a BOP scene_gt entry, the poses printed as JSON and written as CSV, against the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lmo_scenes.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/image_io.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_contains;
using pose6d::test::run_cli;
using pose6d::test::shared_data;
using pose6d::test::TempDir;
using pose6d::test::write_text;

namespace {

// A BOP scene_gt entry of T (millimetres), as pose6d track --init reads it.
std::string bop_entry(const Eigen::Isometry3d& T) {
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(T.linear()(r, c));
  const Eigen::Vector3d t = 1000.0 * T.translation();
  return nlohmann::json{{"cam_R_m2c", R}, {"cam_t_m2c", {t.x(), t.y(), t.z()}}, {"obj_id", 8}}.dump();
}

struct Sequence {
  TempDir dir;
  std::vector<Eigen::Isometry3d> truth;
};

// Four frames of the driller moving 1 cm and 3 degrees a frame before a wall, Kinect noise, as
// depth PNGs named so that their name order is the motion's (f_00.png ... f_03.png).
void make_sequence(Sequence& s) {
  const model::ObjectModel& m = test::lmo_models().at(8);
  std::mt19937_64 rng(21);
  Eigen::Isometry3d T = test::random_view(rng);
  std::filesystem::create_directories(s.dir.path() / "depth");
  for (int f = 0; f < 4; ++f) {
    if (f > 0) {
      T.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d(0, 1, 0)).toRotationMatrix() * T.linear();
      T.translation() += Eigen::Vector3d(0.01, 0, 0);
    }
    s.truth.push_back(T);
    io::write_png16(s.dir.file("depth/f_0" + std::to_string(f) + ".png"),
                    test::rendered_depth(m, T, synth::SensorKind::kinect, 50 + static_cast<std::uint64_t>(f)));
  }
  write_text(s.dir.file("init.json"), bop_entry(s.truth[0]));
}

std::string base_args(const Sequence& s) {
  return "track --depth " + s.dir.file("depth") + " --camera " + shared_data("lmo/camera.json") + " --models " +
         shared_data("lmo") + " --obj 8 --init " + s.dir.file("init.json");
}

}  // namespace

// Each JSON line's T_cam_obj is within 0.1 d (ADD, the evaluate stage's) of the rendered truth,
// frames in name order, not re-detected; the CSV holds the same poses.
TEST(CliTrack, TracksARenderedSequenceAndWritesThePoses) {
  POSE6D_REQUIRE_DATA();
  Sequence s;
  make_sequence(s);
  const model::ObjectModel& m = test::lmo_models().at(8);
  const auto r = run_cli(base_args(s) + " --json --quiet --out " + s.dir.file("poses.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::stringstream lines(r.output);
  std::string line;
  int frames = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '{') continue;
    const nlohmann::json j = nlohmann::json::parse(line);
    ASSERT_EQ(j.at("frame").get<int>(), frames);
    EXPECT_EQ(j.at("file").get<std::string>(), "f_0" + std::to_string(frames) + ".png");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 4; ++c) T.matrix()(row, c) = j.at("T_cam_obj")[row][c].get<double>();
    EXPECT_LT(evaluate::add_error(T, s.truth[static_cast<std::size_t>(frames)], m) / m.diameter_m, 0.1) << line;
    EXPECT_FALSE(j.at("redetected").get<bool>());
    EXPECT_GT(j.at("score").get<double>(), 0.5);
    ++frames;
  }
  EXPECT_EQ(frames, 4);
  std::ifstream csv(s.dir.file("poses.csv"));
  std::string header;
  std::getline(csv, header);
  expect_contains(header, "frame,file,score,redetected,lost,ms,r11");
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::stringstream cells(line);
    std::string cell;
    int column = 0;
    while (std::getline(cells, cell, ',')) {
      if (column++ >= 6) v.push_back(std::stod(cell));
    }
    ASSERT_EQ(v.size(), 12u) << line;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 3; ++c) T.linear()(row, c) = v[static_cast<std::size_t>(3 * row + c)];
    T.translation() = Eigen::Vector3d(v[9], v[10], v[11]);
    EXPECT_LT(evaluate::add_error(T, s.truth[static_cast<std::size_t>(rows)], m) / m.diameter_m, 0.1) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  // The text form: one line per frame with its score and whether it was re-detected; the summary
  // on stderr.
  const auto text = run_cli(base_args(s));
  ASSERT_EQ(text.exit_code, 0) << text.output;
  expect_contains(text.output, "f_03.png  score ");
  expect_contains(text.output, "re-detected no");
  expect_contains(text.output, "track: 4 frames, 0 re-detected, 0 lost");
}

// Bad input: a clear error naming the file or folder, exit code 1.
TEST(CliTrack, BadInputNamesTheFile) {
  POSE6D_REQUIRE_DATA();
  Sequence s;
  make_sequence(s);
  // No frames.
  std::filesystem::create_directories(s.dir.path() / "empty");
  auto r = run_cli("track --depth " + s.dir.file("empty") + " --camera " + shared_data("lmo/camera.json") +
                   " --models " + shared_data("lmo") + " --obj 8 --init " + s.dir.file("init.json"));
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "empty");
  // A frame of another size.
  io::write_png16(s.dir.file("depth/f_04.png"), DepthImage(320, 240, 1, 900));
  r = run_cli(base_args(s) + " --quiet");
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "f_04.png: the depth image is 320x240 but the camera");
  std::filesystem::remove(s.dir.file("depth/f_04.png"));
  // A pose file that is not a pose.
  write_text(s.dir.file("init.json"), R"({"cam_R_m2c": [1, 0, 0], "cam_t_m2c": [0, 0, 900]})");
  r = run_cli(base_args(s));
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "init.json");
  expect_contains(r.output, "cam_R_m2c");
  // An object the models do not have.
  write_text(s.dir.file("init.json"), bop_entry(s.truth[0]));
  std::string args = base_args(s);
  args.replace(args.find("--obj 8"), 7, "--obj 99");
  r = run_cli(args);
  EXPECT_EQ(r.exit_code, 1);
  expect_contains(r.output, "--obj 99");
}
