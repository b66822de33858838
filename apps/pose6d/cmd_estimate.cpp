// pose6d estimate: run a pose method over the frames of a BOP dataset and write BOP results.
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "progress.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/statistics.hpp"
#include "pose6d/estimate/bop_runner.hpp"
#include "pose6d/estimate/estimator.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/bop_frames.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/register_frame.hpp"

namespace pose6d::cli {

namespace {

struct EstimateOptions {
  std::string dataset, method = "locate", split = "test", scenes, images, targets, out;
  std::string shard;  // "K/N"; empty: every frame
  int obj_id = 0;  // 0: the targets' objects
  estimate::ParamValues params;  // the method's parameters by name
  bool quiet = false;
};

std::set<int> parse_ids(const std::string& text, const char* option) {
  std::set<int> ids;
  if (text.empty()) return ids;
  for (double v : parse_numbers(text, 0, option)) {
    if (v < 0 || v != static_cast<double>(static_cast<int>(v))) {
      throw InvalidArgument(std::string(option) + ": '" + text + "' must list non-negative integers");
    }
    ids.insert(static_cast<int>(v));
  }
  return ids;
}

// Method register: its model tables' disk cache next to the dataset's models unless --cache names
// one (none, with a warning, when that folder is read-only). The estimator fills and reads it; its
// warnings (a stale or damaged file rebuilt) come back with the run.
void default_register_cache(const std::string& dataset, estimate::DatasetRunOptions& run) {
  if (run.params.count("cache") != 0) return;
  const std::string dir = registration::default_model_cache_dir(dataset);
  if (dir.empty()) {
    std::fprintf(stderr, "pose6d estimate: warning: the models of %s are read-only, so the register method builds its "
                         "tables on every run (give --cache DIR to keep them)\n", dataset.c_str());
    return;
  }
  run.params["cache"] = dir;
}

void run_estimate(const EstimateOptions& o) {
  const io::BopDataset dataset(o.dataset);
  estimate::DatasetRunOptions run;
  run.method = o.method;
  run.params = given_values(o.params);
  run.split = o.split;
  run.scenes = parse_ids(o.scenes, "--scenes");
  run.images = parse_ids(o.images, "--images");
  run.targets = o.targets;
  run.obj_id = o.obj_id;
  if (!o.shard.empty()) run.shard = io::parse_shard(o.shard, "--shard");
  // A method that registers models (register) takes the dataset's own (models/, models_info.json).
  if (estimate::find_method(o.method).needs_models) {
    run.models = std::make_shared<const model::ModelDatabase>(model::load_bop_models(o.dataset));
  }
  if (o.method == "register") default_register_cache(o.dataset, run);
  estimate::DatasetRunPlan plan = estimate::plan_dataset_run(dataset, run);
  if (!plan.skipped.empty()) {
    std::fprintf(stderr, "pose6d estimate: warning: %zu selected image(s) have no depth image and are skipped (first: %s)\n",
                 plan.skipped.size(), plan.skipped.front().c_str());
  }
  const ProgressBar progress("estimate", static_cast<int>(plan.frames.size()), "frames", !o.quiet);
  const estimate::DatasetRun done = estimate::run_dataset(
      std::move(plan), run, [&](std::size_t n, std::size_t) { progress.update(static_cast<int>(n)); });
  for (const std::string& w : done.warnings) std::fprintf(stderr, "pose6d estimate: warning: %s\n", w.c_str());
  io::write_results_csv(o.out, done.rows);

  const estimate::BopRunStats& stats = done.stats;
  std::set<int> scenes;
  for (const io::BopFrame& f : done.plan.frames) scenes.insert(f.scene_id);
  std::printf("pose6d estimate: method %s on %s (split '%s'", o.method.c_str(), dataset.root.c_str(), o.split.c_str());
  if (!run.shard.whole()) std::printf(", shard %s", run.shard.text().c_str());
  std::printf("): %zu frame(s) of %zu scene(s), %zu with an object", stats.frames, scenes.size(), stats.with_detection);
  for (const auto& [reason, count] : stats.reasons) std::printf(", %d %s", count, reason.c_str());
  if (!done.plan.skipped.empty()) std::printf("; %zu image(s) without depth skipped", done.plan.skipped.size());
  std::printf("\n  wrote %zu result row(s) to %s (objects as %s)\n", done.rows.size(), o.out.c_str(),
              o.obj_id > 0 ? ("obj " + std::to_string(o.obj_id)).c_str() : "the targets' objects, largest first");
  std::printf("  median per frame: %s %.2f ms, reading the depth %.2f ms; total %.2f s\n", o.method.c_str(),
              median(stats.estimate_ms), median(stats.read_ms), progress.seconds());
}

}  // namespace

void add_estimate_command(CLI::App& app) {
  auto o = std::make_shared<EstimateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "estimate",
      "Run a pose method over the frames of a BOP dataset and write a BOP results CSV\n"
      "(scene_id,im_id,obj_id,score,R,t,time; R row-major, t in mm, time = the method's time on the frame, s)\n"
      "that 'pose6d eval' and the BOP toolkit score.\n"
      "Method 'locate': the plane locator on each depth frame. It does not know object identities: with\n"
      "--obj-id K its largest objects are reported as obj K, as many as the targets file asks for K in that\n"
      "image (one without a targets file); without --obj-id each image's target instances, the largest model\n"
      "first (models_info bounding-box volume), take the located boxes largest first (length x width x height).\n"
      "score = the object's share of the frame's located points.\n"
      "Poses are written as the locator gives them, in its box frame (origin at the box centre, z = plane\n"
      "normal, x along the footprint's longer side), not in the model's frame: right, up to the box's\n"
      "symmetries, for a box-shaped model whose origin is its bounding-box centre (pose6d synth's primitives\n"
      "and BOP models have it there) standing upright with its x along its longer side. A model lying on its\n"
      "side, one whose x is its shorter side (a quarter turn off), or a combined primitive that the locator\n"
      "splits into parts (the largest part's centre is not the model's) gets a rotation or offset error.\n"
      "Example: pose6d estimate --dataset synth_ds --method locate --out synth_ds_locate.csv\n"
      "Example: pose6d estimate --dataset ../shared/data/lmo --method locate --obj-id 1 --scenes 2 --images 3 --out r.csv");
  cmd->add_option("--dataset", o->dataset, "BOP dataset folder (camera.json, <split>/<scene>/scene_camera.json, depth/)")
      ->required()
      ->check(CLI::ExistingDirectory);
  std::string listing;
  bool has_pointnet = false;
  for (const estimate::MethodInfo& m : estimate::methods()) {
    listing += "\n  " + m.name + ": " + m.summary;
    has_pointnet = has_pointnet || m.name == "pointnet";
  }
  // pose6d hands --method pointnet to pose6d-learn, which registers it (learn_program.cpp).
  if (!has_pointnet) listing += "\n  pointnet: the learn stage's PointNet networks on the locator's objects (--model MODEL_DIR; runs in pose6d-learn)";
  cmd->add_option("--method", o->method, "the pose method:" + listing)->capture_default_str();
  cmd->add_option("--out", o->out, "the results CSV to write")->required();
  cmd->add_option("--obj-id", o->obj_id, "report the located objects as this object id (default: the targets' ids)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--scenes", o->scenes, "comma-separated scene ids (default: every scene of the split)");
  cmd->add_option("--images", o->images, "comma-separated image ids (default: every target image, or every image)");
  cmd->add_option("--split", o->split, "the dataset's split folder")->capture_default_str();
  cmd->add_option("--targets", o->targets,
                  "targets file: which images and objects (default: <dataset>/test_targets_bop19.json when present)");
  cmd->add_option("--shard", o->shard,
                  "K/N: run on frame i of the whole run's (scene, image) list when i mod N = K - 1 (1 <= K <= N);\n"
                  "'pose6d merge' joins the N CSVs into the whole run's (the time column aside, which is measured)");
  add_method_options(cmd, estimate::methods(), o->params);
  cmd->add_flag("-q,--quiet", o->quiet, "no progress bar on stderr");
  cmd->callback([o] { run_estimate(*o); });
}

}  // namespace pose6d::cli
