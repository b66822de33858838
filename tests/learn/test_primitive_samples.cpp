// The primitives sample source: [PointNetGrasp]'s dataset through the synth stage and the
// preprocessing, FPS and unit-sphere normalisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/learn/object_points.hpp"
#include "pose6d/learn/primitive_samples.hpp"
#include "learn_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::learn;
using pose6d::learn::test::small;
using pose6d::test::expect_error;

TEST(PrimitiveSamples, ClassesCycleAndPointsAreOnTheUnitSphereAroundTheObject) {
  const SampleSet set = make_primitive_samples(small(), Split::train, 14);
  EXPECT_EQ(set.frames, 14);
  ASSERT_EQ(static_cast<int>(set.samples.size()) + set.skipped, 14);
  ASSERT_GE(set.samples.size(), 12u);
  for (const PrimitiveSample& s : set.samples) {
    EXPECT_EQ(s.label, s.image % 7);  // frame i shows class i mod 7
    EXPECT_EQ(s.label, (s.obj_id - 1) % 7);
    ASSERT_EQ(s.points.count(), 64u);
    // Eq. 3.8, checked independently: the mean of the normalised points is 0 and the farthest is at 1.
    double mean[3] = {0, 0, 0}, max_norm = 0;
    for (std::size_t i = 0; i < 64; ++i) {
      double n2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double v = s.points.xyz[3 * i + static_cast<std::size_t>(a)];
        mean[a] += v / 64;
        n2 += v * v;
      }
      max_norm = std::max(max_norm, std::sqrt(n2));
    }
    for (double m : mean) EXPECT_NEAR(m, 0.0, 1e-5);
    EXPECT_NEAR(max_norm, 1.0, 1e-5);
    // The object's visible surface lies around its pose: the centroid within its size (<= 0.2 m,
    // Table C.1) of the ground-truth origin, and the radius a few centimetres.
    const Eigen::Vector3d c = s.points.centroid.cast<double>();
    EXPECT_LT((c - s.T_cam_obj.translation()).norm(), 0.1) << "image " << s.image;
    EXPECT_GT(s.points.radius_m, 0.01f);
    EXPECT_LT(s.points.radius_m, 0.2f);
    EXPECT_GT(s.T_cam_obj.translation().z(), 0.55);
  }
}

TEST(PrimitiveSamples, DeterministicWhateverTheThreadsAndTheSplitsDiffer) {
  SampleSourceParams p = small(32);
  const SampleSet one = make_primitive_samples(p, Split::validation, 7);
  p.threads = 3;
  const SampleSet three = make_primitive_samples(p, Split::validation, 7);
  ASSERT_EQ(one.samples.size(), three.samples.size());
  for (std::size_t i = 0; i < one.samples.size(); ++i) {
    EXPECT_EQ(one.samples[i].points.xyz, three.samples[i].points.xyz) << i;
    EXPECT_EQ(one.samples[i].image, three.samples[i].image);
  }
  const SampleSet train = make_primitive_samples(p, Split::train, 7);
  ASSERT_FALSE(train.samples.empty());
  EXPECT_NE(train.samples.front().T_cam_obj.translation(), one.samples.front().T_cam_obj.translation());
}

TEST(PrimitiveSamples, BadParametersNameTheField) {
  SampleSourceParams p = small();
  p.points = 8;
  expect_error<InvalidArgument>([&] { make_primitive_samples(p, Split::train, 7); },
                                {"SampleSourceParams.points", ">= 16", "8"});
  expect_error<InvalidArgument>([&] { make_primitive_samples(small(), Split::train, 0); },
                                {"make_primitive_samples.frames", ">= 1"});
}

TEST(ObjectPoints, TooFewPointsIsAResultNotACrash) {
  const PointCloud cloud = pose6d::test::cloud_of({{0, 0, 1}, {0.1f, 0, 1}, {0, 0.1f, 1}});
  const ObjectPointsResult r = object_points(cloud, {0, 1, 2}, 16);
  EXPECT_EQ(r.reason, segment::Reason::too_few_points);
  EXPECT_NE(r.message.find("3 valid points"), std::string::npos) << r.message;
  const ObjectPointsResult all = object_points(cloud, {0, 1, 2}, 3);
  ASSERT_TRUE(all.ok()) << all.message;
  // Centroid (1/30, 1/30, 1), radius: the farthest corner from it, sqrt(2 * (2/30)^2 + (1/30)^2) ... computed here.
  EXPECT_NEAR(all.points.centroid.x(), 0.1 / 3, 1e-6);
  EXPECT_NEAR(all.points.centroid.y(), 0.1 / 3, 1e-6);
  EXPECT_NEAR(all.points.radius_m, std::hypot(0.2 / 3, 0.1 / 3), 1e-6);
}
