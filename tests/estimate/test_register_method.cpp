#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/register_method.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/model/model_database.hpp"
#include "test_support.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::estimate;
using test::expect_error;

std::shared_ptr<const model::ModelDatabase> lmo_models() {
  static const auto db = std::make_shared<const model::ModelDatabase>(model::load_bop_models(test::shared_data("lmo")));
  return db;
}

TEST(RegisterMethod, ParametersByNameAndBadValuesNameTheParameter) {
  const RegisterMethodParams p = register_params({{"reference_step", "4"}, {"objects", "8,5"}, {"instances", "2"}});
  EXPECT_EQ(p.search.match.reference_step, 4);
  EXPECT_EQ(p.search.instances, 2);
  EXPECT_EQ(p.objects, (std::set<int>{5, 8}));
  EXPECT_FALSE(p.search.verify);  // the depth check, ICP term and votes by default (score_hypothesis)
  EXPECT_TRUE(register_params({{"verify", "on"}}).search.verify);
  EXPECT_TRUE(register_params({}).scene.planes.enabled);
  EXPECT_FALSE(register_params({{"planes", "off"}}).scene.planes.enabled);
  expect_error<InvalidArgument>([] { register_params({{"planes", "some"}}); }, {"register", "planes", "'some'"});
  expect_error<InvalidArgument>([] { register_params({{"verify", "maybe"}}); }, {"register", "verify", "'maybe'"});
  expect_error<InvalidArgument>([] { register_params({{"sampling", "x"}}); }, {"register", "sampling", "'x'"});
  expect_error<InvalidArgument>([] { register_params({{"neighbour_margin", "0.7"}}); },
                                {"register", "PpfMatchParams.neighbour_margin", "[0, 0.5]"});
  const RegisterMethodParams hyp = register_params({{"peaks", "3"}, {"peak_fraction", "0.8"}, {"reference_voxel", "0.2"}});
  EXPECT_EQ(hyp.search.match.peaks_per_reference, 3);
  EXPECT_DOUBLE_EQ(hyp.search.match.peak_fraction, 0.8);
  EXPECT_DOUBLE_EQ(hyp.search.match.reference_voxel_rel, 0.2);
  expect_error<InvalidArgument>([] { register_params({{"peaks", "9"}}); },
                                {"register", "PpfMatchParams.peaks_per_reference", "[1, 8]"});
  expect_error<InvalidArgument>([] { register_params({{"objects", "0"}}); }, {"objects", "ids >= 1"});
  expect_error<InvalidArgument>([] { make_estimator("register", {}); }, {"register", "model database"});
}

TEST(RegisterMethod, UnknownObjectIdIsAnError) {
  POSE6D_REQUIRE_DATA();
  expect_error<InvalidArgument>([] { make_estimator("register", {{"objects", "99"}}, lmo_models()); }, {"99"});
}

// The real LM-O frame through the interface: the driller (8) found within 0.1 d of the ground truth,
// in the whole frame and within its ground-truth box; a box on empty floor finds nothing near it.
TEST(RegisterMethodSlow, RealLmoFrameWholeAndInABox) {
  POSE6D_REQUIRE_DATA();
  const std::string root = test::shared_data("lmo");
  Frame frame;
  frame.depth = io::read_depth(root + "/test/000002/depth/000003.png");
  frame.camera = io::read_camera_json(root + "/camera.json");
  frame.name = "lmo 2/3";
  const auto gt = io::read_scene_gt(root + "/test/000002/scene_gt.json").at(3);
  const auto info = io::read_scene_gt_info(root + "/test/000002/scene_gt_info.json").at(3);
  std::size_t k = 0;
  while (gt[k].obj_id != 8) ++k;
  const model::ObjectModel& driller = lmo_models()->at(8);
  auto estimator = make_estimator("register", {{"objects", "8"}}, lmo_models());
  // Point-pair hypotheses take the depth alone: a dataset run reads no colour image for them.
  EXPECT_FALSE(estimator->reads_color());
  EXPECT_TRUE(make_estimator("register", {{"objects", "8"}, {"hypotheses", "sift"}, {"sift_views", "2"}}, lmo_models())
                  ->reads_color());

  const EstimateResult whole = estimator->estimate(frame);
  ASSERT_TRUE(whole.ok()) << whole.message;
  ASSERT_EQ(whole.detections.size(), 1u);
  EXPECT_EQ(whole.detections[0].obj_id, 8);
  EXPECT_LT(evaluate::add_s_error(whole.detections[0].T_cam_obj, gt[k].T_cam_obj, driller) / driller.diameter_m, 0.1);
  EXPECT_TRUE(whole.detections[0].covariance.has_value());
  EXPECT_GT(whole.timings.stage_ms("obj_8"), 0.0);

  const auto& box = info[k].bbox_visib;
  frame.region.roi = Eigen::Vector4i(box[0], box[1], box[2], box[3]);
  const EstimateResult boxed = estimator->estimate(frame);
  ASSERT_EQ(boxed.detections.size(), 1u);
  EXPECT_LT(evaluate::add_s_error(boxed.detections[0].T_cam_obj, gt[k].T_cam_obj, driller) / driller.diameter_m, 0.1);
}

TEST(RegisterMethodSlow, CliWritesBopResultsThatEvalScores) {
  POSE6D_REQUIRE_DATA();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "pose6d_register_cli";
  std::filesystem::create_directories(dir);
  const std::string csv = (dir / "register_lmo-test.csv").string();
  const test::CliResult run = test::run_cli("estimate --dataset " + test::shared_data("lmo") +
                                            " --method register --objects 8 --scenes 2 --images 3 -q --out " + csv);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<io::BopResult> rows = io::read_results_csv(csv);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].obj_id, 8);
  const test::CliResult eval = test::run_cli("eval --dataset " + test::shared_data("lmo") + " --results " + csv);
  EXPECT_EQ(eval.exit_code, 0) << eval.output;
}

}  // namespace
