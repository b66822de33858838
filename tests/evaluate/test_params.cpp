// The evaluate stage's parameter structs: the defaults pass, and a bad field is reported with the
// struct's and the field's name, the allowed range and the value, by validate() and by the function
// that uses the struct.
#include <gtest/gtest.h>

#include <limits>

#include "pose6d/core/error.hpp"
#include "pose6d/evaluate/bop_evaluation.hpp"
#include "pose6d/evaluate/vsd.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::evaluate;
using pose6d::test::expect_error;

TEST(EvaluateParams, DefaultsAreValid) {
  EXPECT_NO_THROW(VsdParams().validate());
  EXPECT_NO_THROW(EvaluationParams().validate());
}

TEST(EvaluateParams, VsdFieldsAreNamed) {
  VsdParams p;
  p.delta_m = -0.015;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VsdParams.delta_m must be finite and >= 0, got -0.015"});
  p = VsdParams();
  p.taus = {0.05, 0.0, 0.1};
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VsdParams.taus[1] must be finite and > 0, got 0"});
  p.taus.clear();
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VsdParams.taus must be a non-empty list, got no values"});
}

TEST(EvaluateParams, EvaluationFieldsAreNamed) {
  EvaluationParams p;
  p.split = "";
  expect_error<InvalidArgument>([&] { p.validate(); }, {"EvaluationParams.split must be a plain folder name, got ''"});
  p = EvaluationParams();
  p.mspd_thresholds_px[2] = std::numeric_limits<double>::infinity();
  expect_error<InvalidArgument>([&] { p.validate(); }, {"EvaluationParams.mspd_thresholds_px[2] must be finite and > 0, got inf"});
  p = EvaluationParams();
  p.cm_deg.max_rotation_deg = -5.0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"EvaluationParams.cm_deg.max_rotation_deg must be finite and > 0, got -5"});
  p = EvaluationParams();
  p.visib_gt_min = 2.0;
  expect_error<InvalidArgument>([&] { p.validate(); }, {"EvaluationParams.visib_gt_min must be finite and <= 1, got 2"});
  p = EvaluationParams();
  p.vsd.delta_m = -1.0;  // the nested struct by its own name
  expect_error<InvalidArgument>([&] { p.validate(); }, {"VsdParams.delta_m"});
  // load_evaluation_data checks the parameters before it reads anything.
  p = EvaluationParams();
  p.add_s_threshold = 0.0;
  expect_error<InvalidArgument>([&] { load_evaluation_data("/no/such/dataset", p); },
                                {"EvaluationParams.add_s_threshold must be finite and > 0, got 0"});
}
