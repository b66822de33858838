// pose6d eval end to end: scores.json with the BOP toolkit's key names, report.md, PNG plots, and
// named errors with line numbers and a non-zero exit for malformed results files. CliEvalSlow
// scores all of LM-O's 1445 targets through the CLI: the sanitizer stage leaves it to the normal
// build (tests/CMakeLists.txt); the scoring code under it runs there in SmallDataset.*.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "pose6d/io/image_io.hpp"
#include "test_support.hpp"

namespace pose6d {
namespace {

namespace fs = std::filesystem;
using test::expect_contains;
using test::run_cli;
using test::shared_data;
using test::TempDir;

std::string eval_args(const std::string& results, const std::string& out) {
  return "eval --dataset \"" + shared_data("lmo") + "\" --results \"" + results + "\" --out \"" + out + "\"";
}

TEST(CliEvalSlow, GroundTruthWritesScoresReportAndPlots) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const test::CliResult r =
      run_cli(eval_args(shared_data("bop_results_lmo/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv"), dir.file("out")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "bop19_average_recall_mssd    1.0000");
  expect_contains(r.output, "bop19_average_recall_mspd    1.0000");

  const nlohmann::json scores = nlohmann::json::parse(test::read_text(dir.file("out/scores.json")));
  EXPECT_EQ(scores.at("bop19_average_recall_mssd").get<double>(), 1.0);
  EXPECT_EQ(scores.at("bop19_average_recall_mspd").get<double>(), 1.0);
  EXPECT_TRUE(scores.at("bop19_average_recall_vsd").is_null());  // depth for 1 of 200 images
  EXPECT_TRUE(scores.at("bop19_average_recall").is_null());
  expect_contains(scores.at("vsd_not_computed").get<std::string>(), "199 of 200");
  EXPECT_EQ(scores.at("bop19_average_time_per_image").get<double>(), 1.0);
  EXPECT_EQ(scores.at("counts").at("targets").get<long>(), 1445);
  EXPECT_EQ(scores.at("per_object").size(), 8u);
  EXPECT_EQ(scores.at("per_object").at("10").at("add_s_accuracy").get<double>(), 1.0);
  EXPECT_EQ(scores.at("targets").size(), 1445u);
  EXPECT_EQ(scores.at("targets").at(0).at("mssd_m").get<double>(), 0.0);

  const std::string report = test::read_text(dir.file("out/report.md"));
  expect_contains(report, "| bop19_average_recall_mssd | 1.0000 |");
  expect_contains(report, "| all | 1445 |");
  for (const char* png :
       {"accuracy_add_s.png", "accuracy_adds_cm.png", "recall_mssd_mspd.png", "error_histograms.png"}) {
    expect_contains(report, std::string("](") + png + ")");
    const ColorImage image = io::read_color(dir.file(std::string("out/") + png));
    EXPECT_EQ(image.height, 480) << png;
    EXPECT_TRUE(image.width == 640 || image.width == 1280) << png;
  }
}

TEST(CliEvalSlow, MegaPoseScoresKeepEveryDigitInJson) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const test::CliResult r = run_cli(
      eval_args(shared_data("bop_results_lmo/cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv"),
                dir.file("out")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json scores = nlohmann::json::parse(test::read_text(dir.file("out/scores.json")));
  EXPECT_EQ(scores.at("bop19_average_recall_mssd").get<double>(), 0.49411764705882344);
  EXPECT_EQ(scores.at("bop19_average_recall_mspd").get<double>(), 0.6067128027681661);
}

TEST(CliEval, MalformedResultsAreNamedWithTheLineAndExitNonZero) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  const std::string good = "2,3,1,0.9,1 0 0 0 1 0 0 0 1,0 0 1000,1\n";
  const std::string bad_csv = dir.file("bad.csv");
  test::write_text(bad_csv, header + good + "2,3,5,0.9,1 0 0 0 1 0 0 0,0 0 1000,1\n");
  test::CliResult r = run_cli(eval_args(bad_csv, dir.file("out")));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  expect_contains(r.output, "line 3");
  expect_contains(r.output, "R has 8 values");
  EXPECT_FALSE(fs::exists(dir.file("out/scores.json")));

  const std::string times_csv = dir.file("times.csv");
  test::write_text(times_csv, header + good + "2,3,5,0.9,1 0 0 0 1 0 0 0 1,0 0 1000,2\n");
  r = run_cli(eval_args(times_csv, dir.file("out")));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  expect_contains(r.output, "line 3");
  expect_contains(r.output, "line 2");

  // Rows the dataset cannot evaluate are warnings with their lines; the run succeeds.
  const std::string unknown_csv = dir.file("unknown.csv");
  test::write_text(unknown_csv, header + good + "2,123456,1,0.9,1 0 0 0 1 0 0 0 1,0 0 1000,1\n");
  r = run_cli(eval_args(unknown_csv, dir.file("out")));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  expect_contains(r.output, "warning:");
  expect_contains(r.output, "(line 3)");

  r = run_cli("eval --dataset \"" + shared_data("lmo") + "\"");  // --results missing
  EXPECT_NE(r.exit_code, 0);
  expect_contains(r.output, "--results");
}

}  // namespace
}  // namespace pose6d
