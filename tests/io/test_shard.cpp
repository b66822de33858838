// The shard rule (io/shard.hpp), the frames and targets of a shard (io/bop_frames.hpp) and the
// merge of results files (io/results_merge.hpp).
#include <gtest/gtest.h>

#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop_frames.hpp"
#include "pose6d/io/results_merge.hpp"
#include "pose6d/io/shard.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::expect_error;

TEST(Shard, ParsesKOfNAndRefusesAnythingElseNamingTheText) {
  const io::Shard s = io::parse_shard(" 2/8 ", "--shard");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 8);
  EXPECT_EQ(s.text(), "2/8");
  EXPECT_TRUE(io::parse_shard("1/1").whole());
  expect_error<InvalidArgument>([] { io::parse_shard("3/2", "--shard"); }, {"--shard '3/2'", "K must be in 1..2", "got 3"});
  expect_error<InvalidArgument>([] { io::parse_shard("0/4", "--shard"); }, {"numbered from 1", "got 0"});
  expect_error<InvalidArgument>([] { io::parse_shard("2", "--shard"); }, {"--shard '2'", "expected K/N"});
  expect_error<InvalidArgument>([] { io::parse_shard("1.5/2", "--shard"); }, {"whole numbers"});
  expect_error<InvalidArgument>([] { io::parse_shard("1/2/3", "--shard"); }, {"whole numbers"});
  expect_error<InvalidArgument>([] { io::parse_shard("1/99999999999", "--shard"); }, {"whole numbers"});
  io::Shard bad;
  bad.index = 5;
  bad.count = 4;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"Shard.index must be in [1, count], got 5"});
}

TEST(Shard, DealsItemsOutRoundRobinAndTheShardsPartitionThem) {
  std::vector<int> items(11);
  std::iota(items.begin(), items.end(), 0);
  EXPECT_EQ(io::shard_items(items, io::parse_shard("1/3")), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(io::shard_items(items, io::parse_shard("3/3")), (std::vector<int>{2, 5, 8}));
  EXPECT_EQ(io::shard_items(items, io::Shard{}), items);
  // More shards than items: the last ones get nothing, and every item is in exactly one shard.
  std::multiset<int> seen;
  for (int k = 1; k <= 13; ++k) {
    for (int i : io::shard_items(items, io::parse_shard(std::to_string(k) + "/13"))) seen.insert(i);
  }
  EXPECT_EQ(seen, std::multiset<int>(items.begin(), items.end()));
}

TEST(Shard, TargetsGoByImageSoAllObjectsOfAnImageStayTogether) {
  // Images (0,3), (0,5), (1,0) in (scene, image) order, listed out of order, two objects in (0,5).
  const std::vector<io::Target> targets = {{1, 0, 2, 1}, {0, 5, 1, 1}, {0, 3, 4, 1}, {0, 5, 2, 2}};
  const auto first = io::shard_targets(targets, io::parse_shard("1/2"));   // images 0 and 2: (0,3), (1,0)
  const auto second = io::shard_targets(targets, io::parse_shard("2/2"));  // image 1: (0,5), both objects
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0].scene_id, 1);  // file order kept
  EXPECT_EQ(first[1].im_id, 3);
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(second[0].obj_id, 1);
  EXPECT_EQ(second[1].obj_id, 2);
  EXPECT_EQ(second[1].inst_count, 2);
}

TEST(ResultsMerge, SortsByImageKeepingEachImagesRowsInFileOrderAndRefusesOverlaps) {
  const auto row = [](int scene, int im, int obj, double score) {
    io::BopResult r;
    r.scene_id = scene;
    r.im_id = im;
    r.obj_id = obj;
    r.score = score;
    return r;
  };
  // Shard 2 of 2 given first; image (0, 1) has two rows of object 5 (two instances) and one of 2.
  const io::ResultsFile b{"b.csv", {row(0, 1, 5, 0.9), row(0, 1, 2, 0.8), row(0, 1, 5, 0.3), row(1, 0, 1, 0.5)}};
  const io::ResultsFile a{"a.csv", {row(0, 0, 1, 0.7), row(0, 2, 1, 0.6)}};
  const std::vector<io::BopResult> merged = io::merge_results({b, a});
  std::vector<std::pair<int, double>> order;  // (image, score)
  for (const io::BopResult& r : merged) order.emplace_back(r.scene_id * 10 + r.im_id, r.score);
  EXPECT_EQ(order, (std::vector<std::pair<int, double>>{{0, 0.7}, {1, 0.9}, {1, 0.8}, {1, 0.3}, {2, 0.6}, {10, 0.5}}));

  const io::ResultsFile c{"c.csv", {row(0, 2, 1, 0.1)}};
  expect_error<InvalidArgument>([&] { io::merge_results({a, b, c}); },
                                {"scene 0, image 2, object 1 has rows in both a.csv and c.csv"});
  expect_error<InvalidArgument>([&] { io::merge_results({}); }, {"no results file"});
}
