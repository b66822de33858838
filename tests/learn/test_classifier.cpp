// The PointNet classifier: inference, model folders, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>

#include "pose6d/core/error.hpp"
#include "pose6d/learn/classifier.hpp"
#include "pose6d/io/json_file.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::learn;
using pose6d::test::expect_error;
using pose6d::test::TempDir;
namespace fs = std::filesystem;

namespace {

ClassifierConfig tiny() {
  ClassifierConfig c;
  c.points = 32;
  c.global_features = 64;
  return c;
}

// Points on a sphere of radius 1, a different pattern per object (deterministic).
std::vector<ObjectPoints> objects(int count, int points) {
  std::vector<ObjectPoints> out(static_cast<std::size_t>(count));
  for (int o = 0; o < count; ++o) {
    for (int i = 0; i < points; ++i) {
      const double t = 0.37 * (i + 1) * (o + 1), u = 0.11 * i + o;
      out[static_cast<std::size_t>(o)].xyz.insert(out[static_cast<std::size_t>(o)].xyz.end(),
                                                  {static_cast<float>(std::cos(t) * std::sin(u)),
                                                   static_cast<float>(std::sin(t) * std::sin(u)),
                                                   static_cast<float>(std::cos(u))});
    }
  }
  return out;
}

}  // namespace

TEST(Classifier, InferenceIsDeterministicAndGivesProbabilities) {
  const PointNetClassifier net(tiny(), 5);
  const std::vector<ObjectPoints> in = objects(3, 32);
  const std::vector<ClassPrediction> a = net.classify(in);
  const std::vector<ClassPrediction> b = net.classify(in);
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].probabilities.size(), 7u);
    EXPECT_EQ(a[i].probabilities, b[i].probabilities);  // bit for bit
    EXPECT_NEAR(std::accumulate(a[i].probabilities.begin(), a[i].probabilities.end(), 0.0), 1.0, 1e-5);
    EXPECT_EQ(a[i].probability, *std::max_element(a[i].probabilities.begin(), a[i].probabilities.end()));
    EXPECT_EQ(a[i].probabilities[static_cast<std::size_t>(a[i].label)], a[i].probability);
  }
  // An object's result does not depend on the others in the batch (evaluation mode).
  const std::vector<ClassPrediction> alone = net.classify({in[1]});
  for (std::size_t k = 0; k < 7; ++k) EXPECT_NEAR(alone[0].probabilities[k], a[1].probabilities[k], 1e-6);
  EXPECT_TRUE(net.classify({}).empty());
}

TEST(Classifier, SaveAndLoadGiveIdenticalOutputs) {
  TempDir dir;
  const PointNetClassifier net(tiny(), 9);
  net.save(dir.file("m"));
  EXPECT_TRUE(fs::is_regular_file(dir.file("m/model.json")));
  EXPECT_TRUE(fs::is_regular_file(dir.file("m/classifier.pt")));
  const PointNetClassifier back = PointNetClassifier::load(dir.file("m"));
  EXPECT_EQ(back.config().points, 32);
  EXPECT_EQ(back.config().global_features, 64);
  const std::vector<ObjectPoints> in = objects(4, 32);
  const auto a = net.classify(in), b = back.classify(in);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].probabilities, b[i].probabilities);
  // Another seed is another network: the round trip is not trivially equal.
  const auto other = PointNetClassifier(tiny(), 10).classify(in);
  EXPECT_NE(other[0].probabilities, a[0].probabilities);
  const ModelInfo info = read_model_info(dir.file("m"));
  EXPECT_EQ(info.class_names.front(), "cube");
  EXPECT_EQ(info.class_names.back(), "cuboid_cylinder");
}

TEST(Classifier, AWrongPointCountIsRefusedNamingTheObject) {
  const PointNetClassifier net(tiny());
  std::vector<ObjectPoints> in = objects(3, 32);
  in[2].xyz.resize(3 * 20);
  expect_error<InvalidArgument>([&] { net.classify(in); }, {"object 2", "20 points", "takes 32"});
  in[2].xyz.resize(3 * 32 + 1);  // not whole points
  expect_error<InvalidArgument>([&] { net.classify(in); }, {"object 2", "97 coordinates"});
}

TEST(Classifier, BadConfigNamesTheField) {
  ClassifierConfig c = tiny();
  c.global_features = 100;
  expect_error<InvalidArgument>([&] { PointNetClassifier{c}; }, {"ClassifierConfig.global_features", "multiple of 16", "100"});
  c = tiny();
  c.points = 4;
  expect_error<InvalidArgument>([&] { PointNetClassifier{c}; }, {"ClassifierConfig.points", "[16, 8192]"});
  c = tiny();
  c.dropout = 1.0;
  expect_error<InvalidArgument>([&] { PointNetClassifier{c}; }, {"ClassifierConfig.dropout"});
  c = tiny();
  c.point_features = 2;
  expect_error<InvalidArgument>([&] { PointNetClassifier{c}; }, {"ClassifierConfig.point_features", "[4, global_features]", "2"});
  c.point_features = 128;  // wider than g = 64
  expect_error<InvalidArgument>([&] { PointNetClassifier{c}; }, {"ClassifierConfig.point_features", "128"});
}

TEST(Classifier, ThePerPointWidthIsRecordedAndOlderFoldersHaveGOver16) {
  TempDir dir;
  ClassifierConfig wide = tiny();
  wide.point_features = 24;
  const PointNetClassifier net(wide, 3);
  EXPECT_EQ(net.config().point_width(), 24);
  EXPECT_EQ(tiny().point_width(), 4);  // g / 16 by default
  net.save(dir.file("w"));
  nlohmann::json info = io::read_json_file(dir.file("w/model.json"));
  EXPECT_EQ(info["version"], 4);
  EXPECT_EQ(info["classifier"]["point_features"], 24);
  const PointNetClassifier back = PointNetClassifier::load(dir.file("w"));
  EXPECT_EQ(back.config().point_width(), 24);
  const std::vector<ObjectPoints> in = objects(3, 32);
  const auto a = net.classify(in), b = back.classify(in);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].probabilities, b[i].probabilities);
  // The width is the layers' shape: the same weights under another stated width do not load.
  info["classifier"]["point_features"] = 8;
  io::write_json_file(dir.file("w/model.json"), info);
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("w")); }, {"classifier.pt"});

  // A folder of format version 3 has no point_features: its width was g / 16, and it still loads.
  const PointNetClassifier old(tiny(), 4);
  old.save(dir.file("v3"));
  nlohmann::json v3 = io::read_json_file(dir.file("v3/model.json"));
  v3["version"] = 3;
  v3["classifier"].erase("point_features");
  io::write_json_file(dir.file("v3/model.json"), v3);
  const PointNetClassifier old_back = PointNetClassifier::load(dir.file("v3"));
  EXPECT_EQ(old_back.config().point_features, 0);
  EXPECT_EQ(old_back.config().point_width(), 4);
  const auto c = old.classify(in), d = old_back.classify(in);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_EQ(c[i].probabilities, d[i].probabilities);
  // Version 4 must state it.
  v3["version"] = 4;
  io::write_json_file(dir.file("v3/model.json"), v3);
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("v3")); }, {"model.json", "point_features"});
}

TEST(Classifier, BadModelFoldersAreRefusedNamingTheFile) {
  TempDir dir;
  expect_error<IoError>([&] { PointNetClassifier::load(dir.file("none")); }, {"none", "not a folder"});
  PointNetClassifier(tiny()).save(dir.file("m"));
  const std::string info = pose6d::test::read_text(dir.file("m/model.json"));

  fs::remove(dir.file("m/classifier.pt"));
  expect_error<IoError>([&] { PointNetClassifier::load(dir.file("m")); }, {"without classifier.pt"});
  fs::remove(dir.file("m/model.json"));
  expect_error<IoError>([&] { PointNetClassifier::load(dir.file("m")); }, {"without model.json"});

  PointNetClassifier(tiny()).save(dir.file("v"));
  std::string v2 = info;
  v2.replace(v2.find("\"version\": 4"), 12, "\"version\": 1");
  pose6d::test::write_text(dir.file("v/model.json"), v2);
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("v")); },
                            {"model.json", "version 1", "reads versions 2 to 4"});
  std::string other = info;
  other.replace(other.find("pose6d-learn"), 12, "something-el");
  pose6d::test::write_text(dir.file("v/model.json"), other);
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("v")); }, {"model.json", "not a pose6d model file"});
  std::string wide = info;
  wide.replace(wide.find("\"global_features\": 64"), 21, "\"global_features\": 128");
  pose6d::test::write_text(dir.file("v/model.json"), wide);
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("v")); }, {"classifier.pt", "do not fit", "global_features 128"});
  pose6d::test::write_text(dir.file("v/model.json"), info);
  pose6d::test::write_text(dir.file("v/classifier.pt"), "not a torch archive");
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("v")); }, {"classifier.pt"});
  std::string bad = info;
  bad.replace(bad.find("\"points\": 32"), 12, "\"points\": -1");
  pose6d::test::write_text(dir.file("v/model.json"), bad);
  expect_error<FormatError>([&] { PointNetClassifier::load(dir.file("v")); }, {"model.json", "ClassifierConfig.points"});
}
