// Sharded runs (`--shard K/N`, io/shard.hpp) end to end: synth shards write the whole run's files
// byte for byte, estimate shards merged (`pose6d merge`) give the whole run's rows, eval of the
// merge gives the whole run's scores, and bad shard specs and merge inputs are refused.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pose6d/io/bop.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_contains;
using pose6d::test::read_text;
using pose6d::test::run_cli;
using pose6d::test::TempDir;
using pose6d::test::write_text;

namespace fs = std::filesystem;

namespace {

// Every file under root by its relative path, with its bytes.
std::map<std::string, std::string> files_under(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = read_text(e.path().string());
  }
  return files;
}

// scores.json without what may differ between two runs of the same rows: the results file's name,
// and the measured time per image (a method's time differs from run to run).
nlohmann::json scores_without_run(const std::string& path) {
  nlohmann::json j = nlohmann::json::parse(read_text(path));
  j.erase("results");
  j.erase("bop19_average_time_per_image");
  return j;
}

// Three scenes of two D435 frames (scene ids 0, 1, 2: shard 1/2 writes 0 and 2, shard 2/2 scene 1),
// the whole run made once for the suite.
class ShardCli : public ::testing::Test {
 protected:
  static constexpr const char* kArgs = " --scenes 3 --images 2 --objects-per-scene 2 --sensor d435 --seed 4 --no-rgb";
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TempDir>();
    const auto s = run_cli("synth --out " + file("whole") + kArgs);
    ASSERT_EQ(s.exit_code, 0) << s.output;
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static std::unique_ptr<TempDir> dir_;
};
std::unique_ptr<TempDir> ShardCli::dir_;

}  // namespace

TEST_F(ShardCli, SynthShardsInAnyOrderWriteTheWholeRunByteForByte) {
  const std::string out = file("sharded");
  // The second shard first: the targets file waits for the shard that finishes last.
  const auto second = run_cli("synth --out " + out + kArgs + " --shard 2/2");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  expect_contains(second.output, "shard 2/2: 1 of the 3 scenes");
  expect_contains(second.output, "left to the shard that finishes last");
  EXPECT_TRUE(fs::exists(out + "/test/000001/scene_gt_info.json"));
  EXPECT_FALSE(fs::exists(out + "/test/000000"));
  EXPECT_FALSE(fs::exists(out + "/test_targets_bop19.json"));
  EXPECT_FALSE(fs::exists(out + "/camera.json"));  // scene 0's shard writes the shared files

  const auto first = run_cli("synth --out " + out + kArgs + " --shard 1/2");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  expect_contains(first.output, "shard 1/2: 2 of the 3 scenes");
  expect_contains(first.output, "wrote test_targets_bop19.json");

  const auto whole = files_under(file("whole"));
  const auto sharded = files_under(out);
  ASSERT_GT(whole.size(), 30u);
  EXPECT_EQ(whole.size(), sharded.size());
  for (const auto& [name, bytes] : whole) {
    const auto it = sharded.find(name);
    ASSERT_NE(it, sharded.end()) << name << " is missing from the sharded dataset";
    EXPECT_TRUE(it->second == bytes) << name << " differs";
  }

  // A shard's scenes must be new: running shard 1/2 again is refused, naming the scene folder.
  const auto again = run_cli("synth --out " + out + kArgs + " --shard 1/2");
  EXPECT_EQ(again.exit_code, 1);
  expect_contains(again.output, "000000 is not empty");
}

TEST_F(ShardCli, EstimateShardsMergedAreTheWholeRunAndEvalOfTheMergeScoresTheSame) {
  const std::string ds = file("whole");
  const auto single = run_cli("estimate -q --dataset " + ds + " --out " + file("single.csv"));
  ASSERT_EQ(single.exit_code, 0) << single.output;
  for (const char* k : {"1", "2", "3"}) {
    const auto shard = run_cli("estimate -q --dataset " + ds + " --shard " + k + "/3 --out " + file(std::string("s") + k + ".csv"));
    ASSERT_EQ(shard.exit_code, 0) << shard.output;
    expect_contains(shard.output, std::string("shard ") + k + "/3): 2 frame(s)");  // 6 frames dealt out
  }
  // Merged in another order than the shards': the order is the whole run's anyway.
  const auto merge = run_cli("merge --out " + file("merged.csv") + " " + file("s3.csv") + " " + file("s1.csv") + " " +
                             file("s2.csv"));
  ASSERT_EQ(merge.exit_code, 0) << merge.output;

  // The same rows in the same order; only the measured time per frame differs between runs.
  const std::vector<io::BopResult> a = io::read_results_csv(file("single.csv"));
  const std::vector<io::BopResult> b = io::read_results_csv(file("merged.csv"));
  ASSERT_GE(a.size(), 6u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].scene_id, b[i].scene_id) << "row " << i;
    EXPECT_EQ(a[i].im_id, b[i].im_id) << "row " << i;
    EXPECT_EQ(a[i].obj_id, b[i].obj_id) << "row " << i;
    EXPECT_EQ(a[i].score, b[i].score) << "row " << i;
    EXPECT_EQ(a[i].R, b[i].R) << "row " << i;
    EXPECT_EQ(a[i].t_mm, b[i].t_mm) << "row " << i;
  }

  // eval of the merge == eval of the single run; eval of the shards' files at once == eval of the merge.
  ASSERT_EQ(run_cli("eval --dataset " + ds + " --results " + file("single.csv") + " --out " + file("e_single")).exit_code, 0);
  ASSERT_EQ(run_cli("eval --dataset " + ds + " --results " + file("merged.csv") + " --out " + file("e_merged")).exit_code, 0);
  const auto several = run_cli("eval --dataset " + ds + " --results " + file("s1.csv") + "," + file("s2.csv") +
                               " --results " + file("s3.csv") + " --out " + file("e_several"));
  ASSERT_EQ(several.exit_code, 0) << several.output;
  const nlohmann::json single_scores = scores_without_run(file("e_single/scores.json"));
  EXPECT_GT(single_scores.dump().size(), 200u);
  EXPECT_EQ(single_scores, scores_without_run(file("e_merged/scores.json")));
  const nlohmann::json merged = nlohmann::json::parse(read_text(file("e_merged/scores.json")));
  nlohmann::json at_once = nlohmann::json::parse(read_text(file("e_several/scores.json")));
  at_once.erase("results");
  nlohmann::json merged_rest = merged;
  merged_rest.erase("results");
  EXPECT_EQ(merged_rest, at_once);  // the same rows with the same times: everything equal

  // eval --shard scores one shard's images: the shards' targets add up to the whole run's.
  long shard_targets = 0;
  for (const char* k : {"1", "2", "3"}) {
    const auto e = run_cli("eval --dataset " + ds + " --results " + file(std::string("s") + k + ".csv") + " --shard " + k +
                           "/3 --out " + file(std::string("e") + k));
    ASSERT_EQ(e.exit_code, 0) << e.output;
    expect_contains(e.output, std::string("(shard ") + k + "/3:");
    shard_targets += nlohmann::json::parse(read_text(file(std::string("e") + k + "/scores.json")))["overall"]["targets"].get<long>();
  }
  EXPECT_EQ(shard_targets, merged["overall"]["targets"].get<long>());
}

TEST_F(ShardCli, BadShardSpecsAndMergeInputsAreRefusedNamingThem) {
  const std::string ds = file("whole");
  const struct {
    std::string spec, message;
  } bad[] = {{"3/2", "--shard '3/2': K must be in 1..2"},
             {"0/2", "--shard '0/2': K must be in 1..2"},
             {"x", "--shard 'x': expected K/N"},
             {"1/x", "--shard '1/x': K and N must be whole numbers"},
             {"-1/2", "--shard '-1/2': K and N must be whole numbers"},
             {"1/0", "--shard '1/0': N must be at least 1"}};
  for (const auto& b : bad) {
    for (const std::string& cmd : {"estimate -q --dataset " + ds + " --out " + file("bad.csv"),
                                   "synth --out " + file("bad_synth") + " --images 1",
                                   "eval --dataset " + ds + " --results " + file("bad_in.csv")}) {
      if (cmd.rfind("eval", 0) == 0) write_text(file("bad_in.csv"), "scene_id,im_id,obj_id,score,R,t,time\n");
      const auto r = run_cli(cmd + " --shard " + b.spec);
      EXPECT_EQ(r.exit_code, 1) << cmd << " --shard " << b.spec << ": " << r.output;
      expect_contains(r.output, b.message);
    }
  }
  EXPECT_FALSE(fs::exists(file("bad.csv")));
  EXPECT_FALSE(fs::exists(file("bad_synth")));

  const std::string header = "scene_id,im_id,obj_id,score,R,t,time\n";
  const std::string row = "0,1,3,0.5,1 0 0 0 1 0 0 0 1,10 20 300,0.01\n";
  write_text(file("a.csv"), header + row);
  write_text(file("b.csv"), header + row);
  write_text(file("odd.csv"), "scene,image,object,score,R,t,time\n" + row);
  const auto overlap = run_cli("merge --out " + file("m.csv") + " " + file("a.csv") + " " + file("b.csv"));
  EXPECT_EQ(overlap.exit_code, 1);
  expect_contains(overlap.output, "scene 0, image 1, object 3 has rows in both " + file("a.csv") + " and " + file("b.csv"));
  const auto twice = run_cli("merge --out " + file("m.csv") + " " + file("a.csv") + " " + file("a.csv"));
  expect_contains(twice.output, "the same file given twice");
  const auto odd = run_cli("merge --out " + file("m.csv") + " " + file("a.csv") + " " + file("odd.csv"));
  EXPECT_EQ(odd.exit_code, 1);
  expect_contains(odd.output, file("odd.csv") + ": line 1: header");
  const auto missing = run_cli("merge --out " + file("m.csv") + " " + file("a.csv") + " " + file("nope.csv"));
  EXPECT_NE(missing.exit_code, 0);
  expect_contains(missing.output, "nope.csv");
  EXPECT_FALSE(fs::exists(file("m.csv")));
  const auto eval_overlap = run_cli("eval --dataset " + ds + " --results " + file("a.csv") + "," + file("b.csv"));
  EXPECT_EQ(eval_overlap.exit_code, 1);
  expect_contains(eval_overlap.output, "has rows in both");
}
