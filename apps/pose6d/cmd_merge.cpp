// pose6d merge: join BOP results CSVs (the shards of one estimate run) into one.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/results_merge.hpp"

namespace pose6d::cli {

namespace {

struct MergeOptions {
  std::string out;
  std::vector<std::string> inputs;
};

void run_merge(const MergeOptions& o) {
  const std::vector<io::BopResult> rows = io::merge_results_csvs(o.inputs);
  io::write_results_csv(o.out, rows);
  std::printf("pose6d merge: %zu row(s) of %zu file(s) to %s\n", rows.size(), o.inputs.size(), o.out.c_str());
}

}  // namespace

void add_merge_command(CLI::App& app) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Join BOP results CSVs (the shards of 'pose6d estimate --shard K/N') into one, in the whole run's order:\n"
      "by scene and image, each image's rows in their file's order. The same (scene, image, object) in two\n"
      "files is an error naming both.\n"
      "Example: pose6d merge --out all.csv shard1.csv shard2.csv shard3.csv");
  cmd->add_option("--out", o->out, "the merged CSV to write")->required();
  cmd->add_option("inputs", o->inputs, "the results CSVs")->required()->check(CLI::ExistingFile);
  cmd->callback([o] { run_merge(*o); });
}

}  // namespace pose6d::cli
