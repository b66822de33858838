#pragma once
// Joining BOP results CSVs: the shards of one run (`pose6d estimate --shard K/N`, io/shard.hpp) into
// the single run's file (`pose6d merge`), and several --results of `pose6d eval` into one set.
#include <string>
#include <vector>

#include "pose6d/io/bop.hpp"

namespace pose6d::io {

// One results file's rows, in file order, and the file they came from (for messages).
struct ResultsFile {
  std::string path;
  std::vector<BopResult> rows;
};

// The rows of every file in the single run's order: sorted by (scene_id, im_id), and the rows of
// one image in their file's order (a stable sort over the files in the given order). An image's
// rows come from one shard, so this is exactly the order `pose6d estimate` writes without shards.
// Throws InvalidArgument when no file is given, or when one (scene, image, object) has rows in two
// files (shards that overlap, or a file given twice), naming both files and the key. Several rows
// of one (scene, image, object) in one file are kept: a method may report several instances.
std::vector<BopResult> merge_results(const std::vector<ResultsFile>& files);

// read_results_csv of each path, then merge_results. The readers reject a header other than BOP's
// "scene_id,im_id,obj_id,score,R,t,time" (FormatError naming the file and line) and a missing
// file (IoError naming it).
std::vector<BopResult> merge_results_csvs(const std::vector<std::string>& paths);

}  // namespace pose6d::io
