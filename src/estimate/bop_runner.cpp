#include "pose6d/estimate/bop_runner.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>

#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/units.hpp"

namespace pose6d::estimate {

namespace fs = std::filesystem;

void TargetAssignment::validate() const {
  if (obj_id < 0) throw InvalidArgument("TargetAssignment.obj_id must be >= 0, got " + std::to_string(obj_id));
  if (!have_targets && obj_id == 0) {
    throw InvalidArgument("TargetAssignment: without a targets file, which object each frame shows is unknown: give an "
                          "obj_id for the unidentified detections");
  }
}

namespace {

io::BopResult row_of(const io::BopFrame& f, int obj_id, const Detection& d, double time_s) {
  io::BopResult row;
  row.scene_id = f.scene_id;
  row.im_id = f.im_id;
  row.obj_id = obj_id;
  row.score = d.score;
  row.R = d.T_cam_obj.linear();
  const Eigen::Vector3d t = d.T_cam_obj.translation();
  row.t_mm = Eigen::Vector3d(io::millimetres_from_metres(t.x()), io::millimetres_from_metres(t.y()),
                             io::millimetres_from_metres(t.z()));
  row.time_s = time_s;
  return row;
}

}  // namespace

std::vector<io::BopResult> result_rows(const io::BopFrame& f, const EstimateResult& r, const TargetAssignment& a,
                                       double time_s) {
  a.validate();
  std::vector<io::BopResult> rows;
  std::vector<std::size_t> unidentified;
  for (std::size_t k = 0; k < r.detections.size(); ++k) {
    if (r.detections[k].obj_id > 0) {
      rows.push_back(row_of(f, r.detections[k].obj_id, r.detections[k], time_s));
    } else {
      unidentified.push_back(k);
    }
  }
  if (unidentified.empty()) return rows;

  if (a.obj_id > 0) {
    // The best detections (they come best first) as obj_id, as many as the targets ask for it.
    std::size_t wanted = a.have_targets ? 0 : 1;
    for (const auto& [obj_id, count] : f.targets)
      if (obj_id == a.obj_id) wanted += static_cast<std::size_t>(count);
    for (std::size_t k = 0; k < std::min(wanted, unidentified.size()); ++k)
      rows.push_back(row_of(f, a.obj_id, r.detections[unidentified[k]], time_s));
    return rows;
  }
  std::vector<int> slots;  // one obj_id per target instance
  for (const auto& [obj_id, count] : f.targets) slots.insert(slots.end(), static_cast<std::size_t>(count), obj_id);
  const auto volume_of = [&](int obj_id) {
    const auto v = a.model_volumes_m3.find(obj_id);
    return v == a.model_volumes_m3.end() ? 0.0 : v->second;
  };
  std::stable_sort(slots.begin(), slots.end(), [&](int x, int y) { return volume_of(x) > volume_of(y); });
  const auto box_volume = [&](std::size_t k) { return r.detections[k].extents_m.prod(); };
  std::stable_sort(unidentified.begin(), unidentified.end(),
                   [&](std::size_t x, std::size_t y) { return box_volume(x) > box_volume(y); });
  for (std::size_t k = 0; k < std::min(slots.size(), unidentified.size()); ++k)
    rows.push_back(row_of(f, slots[k], r.detections[unidentified[k]], time_s));
  return rows;
}

std::map<int, double> model_volumes(const io::BopDataset& dataset) {
  std::map<int, double> volumes;
  for (bool eval : {false, true}) {
    if (!fs::is_regular_file(dataset.models_info_path(eval))) continue;
    for (const auto& [obj_id, info] : io::read_models_info(dataset.models_info_path(eval))) volumes[obj_id] = info.size.prod();
    break;
  }
  return volumes;
}

std::vector<io::BopResult> run_bop(Estimator& estimator, const std::vector<io::BopFrame>& frames,
                                   const TargetAssignment& assignment, BopRunStats& stats, bool with_color,
                                   const Progress& progress) {
  assignment.validate();
  const Stopwatch run;
  stats = BopRunStats{};
  std::vector<io::BopResult> rows;
  for (std::size_t n = 0; n < frames.size(); ++n) {
    const io::BopFrame& f = frames[n];
    const Stopwatch reading;
    Frame frame;
    frame.name = f.depth_path;
    frame.depth = io::read_depth(f.depth_path);
    if (with_color && !f.color_path.empty()) frame.color = io::read_color(f.color_path);
    stats.read_ms.push_back(reading.ms());
    frame.camera = f.camera;
    if (frame.camera.width == 0 || frame.camera.height == 0) {
      frame.camera.width = frame.depth.width;
      frame.camera.height = frame.depth.height;
    }
    const EstimateResult r = estimator.estimate(frame);
    stats.estimate_ms.push_back(r.timings.total_ms);
    ++stats.frames;
    if (r.ok() && !r.detections.empty()) {
      ++stats.with_detection;
    } else {
      ++stats.reasons[segment::to_string(r.reason)];
    }
    const std::vector<io::BopResult> frame_rows = result_rows(f, r, assignment, r.timings.total_ms / 1000.0);
    rows.insert(rows.end(), frame_rows.begin(), frame_rows.end());
    if (progress) progress(n + 1, frames.size());
  }
  stats.seconds = run.seconds();
  return rows;
}

DatasetRunPlan plan_dataset_run(const io::BopDataset& dataset, const DatasetRunOptions& o) {
  find_method(o.method);  // an unknown name fails before any file is read
  const std::string targets_path = o.targets.empty() ? dataset.targets_path() : o.targets;
  io::BopFrameSelection selection;
  selection.split = o.split;
  selection.scenes = o.scenes;
  selection.images = o.images;
  selection.shard = o.shard;
  if (fs::is_regular_file(targets_path)) {
    selection.targets = io::read_targets(targets_path);
  } else if (!o.targets.empty()) {
    throw IoError(o.targets, "no such targets file");
  } else if (o.obj_id <= 0) {
    throw InvalidArgument("estimate: " + targets_path +
                          " is missing, so which object each frame shows is unknown: give the object id "
                          "(--obj-id K, obj_id=K in Python; the unidentified detections, best first, are reported "
                          "as obj K)");
  }
  io::BopFrameList list = io::list_bop_frames(dataset, selection);
  DatasetRunPlan plan;
  plan.frames = std::move(list.frames);
  plan.skipped = std::move(list.skipped);
  plan.assignment.obj_id = o.obj_id;
  plan.assignment.have_targets = selection.targets.has_value();
  plan.assignment.model_volumes_m3 = model_volumes(dataset);
  plan.assignment.validate();
  return plan;
}

DatasetRun run_dataset(DatasetRunPlan plan, const DatasetRunOptions& o, const Progress& progress) {
  const MethodInfo& method = find_method(o.method);
  const std::unique_ptr<Estimator> estimator = make_estimator(method.name, o.params, o.models);
  DatasetRun run;
  run.warnings = estimator->warnings();
  run.rows = run_bop(*estimator, plan.frames, plan.assignment, run.stats, method.uses_color && estimator->reads_color(),
                     progress);
  run.plan = std::move(plan);
  return run;
}

DatasetRun run_dataset(const io::BopDataset& dataset, const DatasetRunOptions& o, const Progress& progress) {
  return run_dataset(plan_dataset_run(dataset, o), o, progress);
}

}  // namespace pose6d::estimate
