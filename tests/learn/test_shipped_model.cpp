// The shipped model (models/pointnet, docs/learn.md "The shipped model") loads, takes what it says,
// and on fresh samples of every class (a seed its training never used) reaches the accuracy and
// translation error docs/learn.md states for it, within a small margin. The errors are computed here
// from the samples' ground truth, not by the training code.
#include <gtest/gtest.h>

#include <array>

#include "pose6d/learn/pointnet_method.hpp"
#include "pose6d/learn/primitive_samples.hpp"

using namespace pose6d::learn;

namespace {
// docs/learn.md "The shipped model": measured on its 1400-frame test split.
constexpr double kDocumentedAccuracy = 0.829;
constexpr double kDocumentedTranslationError_m = 0.0134;
// 210 samples: the accuracy's standard error there is about 0.035, so 0.08 is more than two of them.
constexpr double kAccuracyMargin = 0.08;
constexpr double kTranslationMargin_m = 0.005;
}  // namespace

TEST(ShippedModel, LoadsAndReachesItsDocumentedAccuracyOnFreshSamplesOfEveryClass) {
  const PointNetModel model = PointNetModel::load(default_model_dir());
  ASSERT_EQ(model.points(), 128);
  ASSERT_EQ(model.classifier.config().classes, 7);
  SampleSourceParams data;
  data.points = model.points();
  data.seed = 20261218;  // not a seed of the training (1) or of its splits
  const SampleSet set = make_primitive_samples(data, Split::test, 210);
  ASSERT_GE(set.samples.size(), 200u);
  std::vector<ObjectPoints> objects;
  std::vector<int> truth;
  for (const PrimitiveSample& s : set.samples) {
    objects.push_back(s.points);
    truth.push_back(s.label);
  }
  const std::vector<ClassPrediction> predicted = model.classifier.classify(objects);
  const std::vector<PoseOutput> translation = model.translation.predict(objects, truth);
  std::array<int, 7> seen{}, right{};
  double correct = 0, error_m = 0;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto c = static_cast<std::size_t>(truth[i]);
    ++seen[c];
    if (predicted[i].label == truth[i]) ++right[c], correct += 1;
    error_m += (translation[i].translation_m - set.samples[i].T_cam_obj.translation()).norm();
  }
  for (std::size_t c = 0; c < seen.size(); ++c) {
    EXPECT_GE(seen[c], 28) << "class " << c;     // every class is in the fresh set
    EXPECT_GT(right[c], 0) << "class " << c;     // and recognised at least sometimes
  }
  const double accuracy = correct / static_cast<double>(objects.size());
  EXPECT_GE(accuracy, kDocumentedAccuracy - kAccuracyMargin) << "accuracy " << accuracy;
  EXPECT_LE(error_m / static_cast<double>(objects.size()), kDocumentedTranslationError_m + kTranslationMargin_m);
}
