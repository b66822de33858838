#pragma once
// Running an estimator over the frames of a BOP dataset and writing what the BOP protocol scores:
// `pose6d estimate`, the Python module and the benchmarks share this loop.
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "pose6d/estimate/estimator.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/bop_frames.hpp"

namespace pose6d::estimate {

// Which object id each detection of a frame is reported as (BOP results need one).
struct TargetAssignment {
  // > 0: unidentified detections (obj_id 0) are reported as this object, the best ones first, as
  // many as the frame's targets ask for this object (one when the frame has no targets).
  int obj_id = 0;
  // Otherwise (obj_id 0) an unidentified detection takes a target instance by size: the targets'
  // instances, the largest model first (bounding-box volume from models_info.json, in m^3; the
  // targets' order for unknown ids), take the detections largest first (extents' product).
  std::map<int, double> model_volumes_m3;
  bool have_targets = true;  // false: no targets file (only obj_id > 0 can assign then)
  void validate() const;     // obj_id >= 0, have_targets or obj_id > 0
};

// The rows of one frame: identified detections (obj_id > 0) as they are; unidentified ones
// assigned by `assignment`. time_s is written into every row (the BOP convention: the frame's time).
std::vector<io::BopResult> result_rows(const io::BopFrame& frame, const EstimateResult& result,
                                       const TargetAssignment& assignment, double time_s);

// The bounding-box volume of each model of a dataset (models_info.json, else models_eval's), m^3.
std::map<int, double> model_volumes(const io::BopDataset& dataset);

struct BopRunStats {
  std::size_t frames = 0, with_detection = 0;
  std::map<std::string, int> reasons;  // why frames had none (segment::to_string of the reason)
  std::vector<double> estimate_ms;     // per frame, the estimator's own total
  std::vector<double> read_ms;         // per frame, reading the images
  double seconds = 0;                  // the whole run
};

// Called after each frame with (frames done, frames in all).
using Progress = std::function<void(std::size_t done, std::size_t total)>;

// Runs `estimator` on every frame (its depth, and its colour when `with_color` and the frame has
// one), returning the result rows in frame order.
std::vector<io::BopResult> run_bop(Estimator& estimator, const std::vector<io::BopFrame>& frames,
                                   const TargetAssignment& assignment, BopRunStats& stats, bool with_color = false,
                                   const Progress& progress = nullptr);

// A dataset run as `pose6d estimate` makes it: which frames (the selection, with the targets file
// when there is one), which object id each detection is reported as, and the method by name. The
// CLI, the Python module's estimate_bop and pose6d.dask (one shard per task) all run through
// run_dataset, so that their rows are the same.
struct DatasetRunOptions {
  std::string method = "locate";
  ParamValues params;  // the method's parameters by name (the CLI's options, Python's keywords)
  std::shared_ptr<const model::ModelDatabase> models;  // for methods that need models
  std::string split = "test";
  std::set<int> scenes;  // empty: every scene of the split
  std::set<int> images;  // empty: every target image (or every image without targets)
  // The targets file; "" = <dataset>/test_targets_bop19.json when it exists. Without one, every
  // image is run and its detections are reported as obj_id (then required).
  std::string targets;
  int obj_id = 0;  // > 0: unidentified detections are this object (TargetAssignment::obj_id)
  io::Shard shard;  // the part of the frame list to run (io/shard.hpp); 1/1 = all
};

// The frames a run covers and how their detections become rows.
struct DatasetRunPlan {
  std::vector<io::BopFrame> frames;
  std::vector<std::string> skipped;  // selected images without a depth image
  TargetAssignment assignment;
};

// Checks the method name first (InvalidArgument listing the methods), then lists the frames
// (io::list_bop_frames' errors: IoError for a dataset without the split or without depth images).
// Throws IoError when an explicitly given targets file is missing, InvalidArgument when there is
// no targets file and no obj_id.
DatasetRunPlan plan_dataset_run(const io::BopDataset& dataset, const DatasetRunOptions& options);

struct DatasetRun {
  std::vector<io::BopResult> rows;  // in frame order: the results CSV of the run
  BopRunStats stats;
  DatasetRunPlan plan;
  std::vector<std::string> warnings;  // the estimator's (Estimator::warnings), e.g. a model cache rebuilt
};

// Makes the method's estimator and runs it over the plan's frames (run_bop), reading each frame's
// colour image too when the method uses colour (MethodInfo::uses_color).
DatasetRun run_dataset(DatasetRunPlan plan, const DatasetRunOptions& options, const Progress& progress = nullptr);
// plan_dataset_run, then the run.
DatasetRun run_dataset(const io::BopDataset& dataset, const DatasetRunOptions& options,
                       const Progress& progress = nullptr);

}  // namespace pose6d::estimate
