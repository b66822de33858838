// pose6d eval: score a BOP results file against a BOP dataset (BOP toolkit figures and more).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/evaluate/bop_evaluation.hpp"
#include "pose6d/evaluate/report.hpp"
#include "pose6d/io/shard.hpp"

namespace pose6d::cli {

namespace {

struct EvalOptions {
  std::string dataset;
  std::vector<std::string> results;
  std::string shard;  // "K/N"; empty: every target
  std::string targets;
  std::string split = "test";
  std::string out;
  double visib_gt_min = -1.0;
};

void run_eval(const EvalOptions& o) {
  evaluate::EvaluationParams params;
  params.split = o.split;
  params.targets_path = o.targets;
  params.visib_gt_min = o.visib_gt_min;
  if (!o.shard.empty()) params.shard = io::parse_shard(o.shard, "--shard");
  const Stopwatch watch;
  const evaluate::EvaluationData data = evaluate::load_evaluation_data(o.dataset, params);
  const evaluate::ResultRows rows = evaluate::read_result_rows(o.results);
  const evaluate::Evaluation evaluation = evaluate::evaluate_results(data, rows);
  const double seconds = watch.seconds();
  std::printf("%s", rows.path.c_str());
  if (!params.shard.whole()) std::printf(" (shard %s: %zu target(s))", params.shard.text().c_str(), data.targets.size());
  std::printf("\n%s", evaluate::summary_table(evaluation).c_str());
  std::printf("evaluated in %.2f s\n", seconds);
  if (o.out.empty()) return;
  const evaluate::ReportFiles files = evaluate::write_report(evaluation, o.out);
  std::printf("wrote %s, %s and %zu plots\n", files.scores_json.c_str(), files.report_md.c_str(), files.plots.size());
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Score a BOP results CSV (scene_id,im_id,obj_id,score,R,t,time; R row-major, t in mm) against a BOP\n"
      "dataset: the BOP Challenge 2019 average recalls as the BOP toolkit computes them (MSSD, MSPD, and\n"
      "VSD when every target image has depth), ADD(-S) < 0.1 d, 5 cm / 5 deg, accuracy curves, the AUC of\n"
      "ADD-S up to 10 cm and median errors, per object and overall.\n"
      "Example: pose6d eval --dataset ../shared/data/lmo \\\n"
      "           --results ../shared/data/bop_results_lmo/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv --out eval-lmo");
  cmd->add_option("--dataset", o->dataset, "BOP dataset folder (camera.json, models_eval/, <split>/<scene>/...)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--results", o->results,
                  "BOP results CSV; several (a,b,... or --results repeated: the shards of a run) are scored as\n"
                  "their merge, exactly as the CSV 'pose6d merge' writes")
      ->required()
      ->delimiter(',')
      ->check(CLI::ExistingFile);
  cmd->add_option("--targets", o->targets, "targets file (default: <dataset>/test_targets_bop19.json)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--split", o->split, "dataset split folder (default: test)");
  cmd->add_option("--out", o->out, "folder for scores.json, report.md and the PNG plots (default: print only)");
  cmd->add_option("--visib-gt-min", o->visib_gt_min,
                  "which ground truth counts: < 0 (default -1, BOP19) the inst_count most visible instances of\n"
                  "each target; >= 0 every target-object instance with visib_fract at least this");
  cmd->add_option("--shard", o->shard,
                  "K/N: score only the targets of image i of the targets' (scene, image) list when i mod N = K - 1\n"
                  "(a look at one shard; the whole run's figures come from all shards' results at once)");
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace pose6d::cli
