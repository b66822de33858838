// Scoring a BOP results file; the steps are numbered as in bop_evaluation.hpp.
#include "pose6d/evaluate/bop_evaluation.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/bop_frames.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/results_merge.hpp"

namespace pose6d::evaluate {

namespace {

namespace fs = std::filesystem;
using ImageKey = std::pair<int, int>;  // (scene_id, im_id)
constexpr double kInf = std::numeric_limits<double>::infinity();

// The estimate in metres, converted exactly as the ground truth is (io/units.hpp), so ground truth
// written as a result scores exactly zero error.
Eigen::Isometry3d estimate_pose(const io::BopResult& r) { return r.T_cam_obj(); }

// The 1-based line of each row that io::read_results_csv returns, by its rules: lines split at
// '\n', trimmed of whitespace, blank ones skipped, a first non-blank line that starts with a letter
// is the header.
std::vector<std::size_t> row_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  std::vector<std::size_t> lines;
  bool first = true;
  std::size_t number = 0;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) {
    ++number;
    const auto not_space = [](unsigned char c) { return std::isspace(c) == 0; };
    const auto begin = std::find_if(line.begin(), line.end(), not_space);
    if (begin == line.end()) continue;
    const bool header = first && std::isalpha(static_cast<unsigned char>(*begin)) != 0;
    first = false;
    if (!header) lines.push_back(number);
  }
  return lines;
}

// Rows sharing one warning, reported with their first line numbers.
class LineWarning {
 public:
  explicit LineWarning(std::string what) : what_(std::move(what)) {}
  void add(std::size_t line) { lines_.push_back(line); }
  void flush(const std::string& path, std::vector<std::string>& warnings) const {
    if (lines_.empty()) return;
    std::string text = path + ": " + std::to_string(lines_.size()) + (lines_.size() == 1 ? " row " : " rows ") + what_ +
                       " (line" + (lines_.size() == 1 ? " " : "s ");
    const std::size_t shown = std::min<std::size_t>(lines_.size(), 10);
    for (std::size_t i = 0; i < shown; ++i) text += (i > 0 ? ", " : "") + std::to_string(lines_[i]);
    text += lines_.size() > shown ? ", ...)" : ")";
    warnings.push_back(text);
  }

 private:
  std::string what_;
  std::vector<std::size_t> lines_;
};

// Step 7, eval_bop19_pose.py: one time per image, in order of first appearance, averaged with
// numpy.mean; -1 as soon as one row has a negative time (the toolkit stops reading times there).
double average_time_per_image(const ResultRows& results) {
  std::map<ImageKey, std::size_t> first_row;
  std::vector<double> times;
  for (std::size_t i = 0; i < results.rows.size(); ++i) {
    const io::BopResult& r = results.rows[i];
    if (r.time_s < 0.0) return -1.0;
    const ImageKey key{r.scene_id, r.im_id};
    const auto [it, inserted] = first_row.emplace(key, i);
    if (inserted) {
      times.push_back(r.time_s);
    } else if (std::abs(results.rows[it->second].time_s - r.time_s) > 0.001) {
      throw FormatError(results.path, "line " + std::to_string(results.lines[i]) + ": time " +
                                          std::to_string(r.time_s) + " s of scene " + std::to_string(r.scene_id) +
                                          " image " + std::to_string(r.im_id) + " differs from the " +
                                          std::to_string(results.rows[it->second].time_s) + " s of line " +
                                          std::to_string(results.lines[it->second]) +
                                          " (BOP: every row of an image gives the image's time, within 1 ms)");
    }
  }
  return times.empty() ? -1.0 : numpy_mean(times);
}

// Step 4: which ground-truth instances of an image are to be found.
std::vector<bool> valid_ground_truth(const EvaluationImage& image, const std::map<int, int>& inst_counts,
                                     double visib_gt_min) {
  const std::size_t n = image.gt.size();
  std::vector<bool> valid(n, false);
  if (visib_gt_min >= 0.0) {
    for (std::size_t g = 0; g < n; ++g) {
      valid[g] = inst_counts.count(image.gt[g].obj_id) > 0 && image.info[g].visib_fract >= visib_gt_min;
    }
    return valid;
  }
  // eval_calc_scores.py: the inst_count most visible instances of each target object.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return image.info[a].visib_fract > image.info[b].visib_fract; });
  std::map<int, int> to_add = inst_counts;
  for (std::size_t g : order) {
    const auto it = to_add.find(image.gt[g].obj_id);
    if (it != to_add.end() && it->second > 0) {
      valid[g] = true;
      --it->second;
    }
  }
  return valid;
}

// The errors of one estimate against one ground-truth instance (step 3), in metres, pixels (at
// width 640) and degrees; +infinity where the toolkit skips the computation.
struct PairErrors {
  double mssd_m = 0.0;
  double mspd_px = 0.0;
  double add_s_m = 0.0;
  double adds_m = 0.0;
  RotationTranslationError rt;
  std::vector<double> vsd;  // one per tau; empty without VSD
};

// The evaluated estimates of one object in one image and their errors against each ground-truth
// instance of that object.
struct Group {
  int obj_id = 0;
  double diameter_m = 0.0;
  const EvaluationImage* image = nullptr;
  std::vector<std::size_t> gt_indices;  // into image->gt
  std::vector<bool> gt_valid;
  std::vector<std::size_t> rows;  // evaluated rows, highest score first
  std::vector<double> scores;
  std::vector<std::vector<PairErrors>> errors;  // [estimate][ground truth]

  // One error per (estimate, ground truth) for match_poses.
  template <class Value>
  std::vector<std::vector<ErrorValue>> table(Value value) const {
    std::vector<std::vector<ErrorValue>> t(errors.size());
    for (std::size_t e = 0; e < errors.size(); ++e) {
      for (const PairErrors& x : errors[e]) t[e].push_back(value(x));
    }
    return t;
  }
};

void compute_errors(Group& group, const std::vector<io::BopResult>& rows, const EvaluationData& data,
                    synth::Renderer* renderer, const Image<float>* depth_m, std::vector<std::string>& warnings) {
  const model::ObjectModel& model = data.models.at(group.obj_id);
  const double d = model.diameter_m;
  // eval_calc_scores.py normalises MSPD by the image width: errors times 640 / width.
  const double mspd_factor = 640.0 / data.image_width;
  group.errors.assign(group.rows.size(), std::vector<PairErrors>(group.gt_indices.size()));
  for (std::size_t e = 0; e < group.rows.size(); ++e) {
    const Eigen::Isometry3d T_est = estimate_pose(rows[group.rows[e]]);
    for (std::size_t g = 0; g < group.gt_indices.size(); ++g) {
      const Eigen::Isometry3d& T_gt = group.image->gt[group.gt_indices[g]].T_cam_obj;
      PairErrors& x = group.errors[e][g];
      // eval_calc_errors.py: MSSD and AD* are infinite when the bounding spheres do not overlap.
      const bool spheres_overlap = (T_est.translation() - T_gt.translation()).norm() < d;
      x.mssd_m = spheres_overlap ? mssd_error(T_est, T_gt, model) : kInf;
      x.mspd_px = mspd_factor * mspd_error(T_est, T_gt, group.image->camera, model);
      if (model.symmetric() || data.params.adds_auc) {
        x.adds_m = spheres_overlap ? adds_error(T_est, T_gt, model) : kInf;
      } else {
        x.adds_m = std::numeric_limits<double>::quiet_NaN();
      }
      x.add_s_m = model.symmetric() ? x.adds_m : (spheres_overlap ? add_error(T_est, T_gt, model) : kInf);
      x.rt = rotation_translation_error(T_est, T_gt, model.symmetry_transforms);
      if (renderer == nullptr) continue;
      x.vsd.assign(data.params.vsd.taus.size(), 1.0);
      if (!sphere_projections_overlap(0.5 * d, T_est.translation(), T_gt.translation())) continue;
      try {
        x.vsd = vsd_errors(T_est, T_gt, *depth_m, group.image->camera, model.mesh, d, *renderer, data.params.vsd);
      } catch (const InvalidArgument& error) {
        // The renderer refuses a linear part that is not a rotation: such a row keeps the worst VSD.
        warnings.push_back("VSD of scene " + std::to_string(group.image->scene_id) + " image " +
                           std::to_string(group.image->im_id) + " object " + std::to_string(group.obj_id) +
                           " counted as 1 (not rendered: " + error.what() + ")");
      }
    }
  }
}

MatchThreshold scalar(double limit) { return MatchThreshold{{limit, 0.0}, 1}; }

// True positives of one group at one threshold (step 5).
long matched_valid(const Group& group, const std::vector<std::vector<ErrorValue>>& errors, const MatchThreshold& th) {
  const std::vector<int> match = match_poses(group.scores, errors, group.gt_valid, th);
  return std::count_if(match.begin(), match.end(), [](int m) { return m >= 0; });
}

// Adds one group's true positives at thresholds first .. first + count - 1 of a curve.
void add_curve(RecallCurve& curve, std::size_t first, std::size_t count, const Group& group,
               const std::vector<std::vector<ErrorValue>>& errors) {
  for (std::size_t k = first; k < first + count; ++k) {
    curve.true_positives[k] += matched_valid(group, errors, scalar(curve.thresholds[k]));
  }
}

void add_curve(RecallCurve& curve, const Group& group, const std::vector<std::vector<ErrorValue>>& errors) {
  add_curve(curve, 0, curve.thresholds.size(), group, errors);
}

RecallCurve empty_curve(const std::vector<double>& thresholds) {
  RecallCurve c;
  c.thresholds = thresholds;
  c.true_positives.assign(thresholds.size(), 0);
  return c;
}

// The running sums behind one Scores.
struct Tally {
  Scores scores;
  long add_s_hits = 0;
  long cm_deg_hits = 0;
  std::vector<double> adds, rotation, translation;  // per valid instance (its paired estimate)
};

Tally make_tally(int obj_id, const EvaluationParams& p, bool vsd) {
  Tally t;
  t.scores.obj_id = obj_id;
  t.scores.mssd = empty_curve(p.mssd_thresholds);
  t.scores.mspd = empty_curve(p.mspd_thresholds_px);
  t.scores.add_s = empty_curve(p.add_s_curve);
  if (vsd) {
    std::vector<double> thresholds;  // tau-major, as eval_bop19_pose.py collects the recalls
    for (std::size_t tau = 0; tau < p.vsd.taus.size(); ++tau) {
      thresholds.insert(thresholds.end(), p.vsd_thresholds.begin(), p.vsd_thresholds.end());
    }
    t.scores.vsd = empty_curve(thresholds);
  }
  return t;
}

void add_group(Tally& t, const Group& group, const EvaluationParams& p) {
  const double d = group.diameter_m;
  t.scores.targets += std::count(group.gt_valid.begin(), group.gt_valid.end(), true);
  t.scores.estimates += static_cast<long>(group.rows.size());
  // eval_calc_scores.py divides MSSD and AD* errors by the diameter before thresholding.
  const auto mssd = group.table([&](const PairErrors& x) { return ErrorValue{x.mssd_m / d, 0.0}; });
  const auto add_s = group.table([&](const PairErrors& x) { return ErrorValue{x.add_s_m / d, 0.0}; });
  add_curve(t.scores.mssd, group, mssd);
  add_curve(t.scores.mspd, group, group.table([](const PairErrors& x) { return ErrorValue{x.mspd_px, 0.0}; }));
  add_curve(t.scores.add_s, group, add_s);
  t.add_s_hits += matched_valid(group, add_s, scalar(p.add_s_threshold));
  t.cm_deg_hits += matched_valid(group, group.table([](const PairErrors& x) {
    return ErrorValue{x.rt.rotation_deg, x.rt.translation_m};
  }),
                                 MatchThreshold{{p.cm_deg.max_rotation_deg, p.cm_deg.max_translation_m}, 2});
  if (t.scores.vsd.thresholds.empty()) return;
  const std::size_t nth = p.vsd_thresholds.size();
  for (std::size_t tau = 0; tau < p.vsd.taus.size(); ++tau) {
    add_curve(t.scores.vsd, tau * nth, nth, group, group.table([&](const PairErrors& x) {
      return ErrorValue{x.vsd[tau], 0.0};
    }));
  }
}

void finish(Tally& t, const EvaluationParams& p) {
  const auto fraction = [&](long hits) {
    return t.scores.targets == 0 ? 0.0 : static_cast<double>(hits) / static_cast<double>(t.scores.targets);
  };
  t.scores.mssd.targets = t.scores.mspd.targets = t.scores.add_s.targets = t.scores.vsd.targets = t.scores.targets;
  t.scores.add_s_accuracy = fraction(t.add_s_hits);
  t.scores.cm_deg_accuracy = fraction(t.cm_deg_hits);
  t.scores.adds_auc =
      p.adds_auc ? area_under_accuracy(t.adds, p.adds_auc_max_m) : std::numeric_limits<double>::quiet_NaN();
  t.scores.median_rotation_deg = median_of_finite(t.rotation);
  t.scores.median_translation_m = median_of_finite(t.translation);
}

// The no-threshold pairing of the valid instances with estimates (the greedy matching on MSSD, an
// infinite MSSD counting as the largest finite one so that every estimate can pair), and the
// errors of each pair.
void add_outcomes(const Group& group, const std::vector<std::size_t>& lines, const CmDegCriterion& cm_deg, Tally& all,
                  Tally& object, std::vector<TargetOutcome>& outcomes) {
  const auto pairing = group.table([](const PairErrors& x) {
    return ErrorValue{std::min(x.mssd_m, std::numeric_limits<double>::max()), 0.0};
  });
  const std::vector<int> match = match_poses(group.scores, pairing, group.gt_valid, scalar(kInf));
  for (std::size_t g = 0; g < group.gt_indices.size(); ++g) {
    if (!group.gt_valid[g]) continue;
    TargetOutcome o;
    o.scene_id = group.image->scene_id;
    o.im_id = group.image->im_id;
    o.obj_id = group.obj_id;
    o.gt_index = static_cast<int>(group.gt_indices[g]);
    o.visib_fract = group.image->info[group.gt_indices[g]].visib_fract;
    o.mssd_m = o.mspd_px = o.add_s_m = o.adds_m = o.rotation_deg = o.translation_m = kInf;
    if (match[g] >= 0) {
      const std::size_t e = static_cast<std::size_t>(match[g]);
      const PairErrors& x = group.errors[e][g];
      o.line = lines[group.rows[e]];
      o.mssd_m = x.mssd_m;
      o.mspd_px = x.mspd_px;
      o.add_s_m = x.add_s_m;
      o.adds_m = x.adds_m;
      o.rotation_deg = x.rt.rotation_deg;
      o.translation_m = x.rt.translation_m;
      o.cm_deg = meets_cm_deg(x.rt, cm_deg);
    }
    outcomes.push_back(o);
    for (Tally* t : {&all, &object}) {
      t->adds.push_back(o.adds_m);
      if (o.line != 0) {
        t->rotation.push_back(o.rotation_deg);
        t->translation.push_back(o.translation_m);
      }
    }
  }
}

}  // namespace

std::vector<double> bop19_fraction_thresholds() {
  // numpy.arange(0.05, 0.51, 0.05): start + k * delta with delta = (start + step) - start.
  const double start = 0.05;
  const double delta = (start + 0.05) - start;
  std::vector<double> t;
  for (int k = 0; k < 10; ++k) t.push_back(start + k * delta);
  return t;
}

std::vector<double> bop19_mspd_thresholds_px() { return {5, 10, 15, 20, 25, 30, 35, 40, 45, 50}; }

std::vector<double> add_s_curve_thresholds() {
  std::vector<double> t;
  for (int k = 1; k <= 50; ++k) t.push_back(k / 100.0);
  return t;
}

void EvaluationParams::validate() const {
  shard.validate();
  if (split.empty() || split.find('/') != std::string::npos || split == "." || split == "..") {
    throw_bad_param("EvaluationParams.split", "a plain folder name", "'" + split + "'");
  }
  require_param(std::isfinite(visib_gt_min) && visib_gt_min <= 1.0, "EvaluationParams.visib_gt_min", "finite and <= 1",
                visib_gt_min);
  require_param(std::isfinite(max_symmetry_step) && max_symmetry_step > 0.0, "EvaluationParams.max_symmetry_step",
                "finite and > 0", max_symmetry_step);
  require_positive_list(mssd_thresholds, "EvaluationParams.mssd_thresholds");
  require_positive_list(mspd_thresholds_px, "EvaluationParams.mspd_thresholds_px");
  vsd.validate();
  require_positive_list(vsd_thresholds, "EvaluationParams.vsd_thresholds");
  require_param(std::isfinite(add_s_threshold) && add_s_threshold > 0.0, "EvaluationParams.add_s_threshold",
                "finite and > 0", add_s_threshold);
  require_positive_list(add_s_curve, "EvaluationParams.add_s_curve");
  require_param(std::isfinite(adds_auc_max_m) && adds_auc_max_m > 0.0, "EvaluationParams.adds_auc_max_m", "finite and > 0",
                adds_auc_max_m);
  require_param(std::isfinite(cm_deg.max_translation_m) && cm_deg.max_translation_m > 0.0,
                "EvaluationParams.cm_deg.max_translation_m", "finite and > 0", cm_deg.max_translation_m);
  require_param(std::isfinite(cm_deg.max_rotation_deg) && cm_deg.max_rotation_deg > 0.0,
                "EvaluationParams.cm_deg.max_rotation_deg", "finite and > 0", cm_deg.max_rotation_deg);
}

EvaluationData load_evaluation_data(const std::string& dataset_dir, const EvaluationParams& params) {
  params.validate();
  const io::BopDataset dataset(dataset_dir);
  EvaluationData data;
  data.params = params;
  data.dataset_root = dataset_dir;
  const CameraIntrinsics camera = io::read_camera_json(dataset.camera_path());
  if (camera.width <= 0)
    throw FormatError(dataset.camera_path(), "the image width must be > 0 (MSPD is normalised by it)");
  data.image_width = camera.width;
  const std::string targets_file = params.targets_path.empty() ? dataset.targets_path() : params.targets_path;
  data.targets = io::shard_targets(io::read_targets(targets_file), params.shard);

  // Objects: models_eval and its models_info.json (eval_calc_errors.py loads model_type "eval").
  // No surface samples: the errors do not use them.
  model::ModelDatabaseParams model_params;
  model_params.model.surface_points = 0;
  model_params.model.max_symmetry_step = params.max_symmetry_step;
  data.models = model::load_bop_models(dataset.models_dir(true), model_params);

  // Ground truth of the split; cameras and visibility of the target scenes.
  std::set<int> target_scenes;
  for (const io::Target& t : data.targets) target_scenes.insert(t.scene_id);
  for (int scene_id : dataset.scene_ids(params.split)) {
    const std::map<int, std::vector<io::GtPose>> gt = io::read_scene_gt(dataset.scene_gt_path(params.split, scene_id));
    for (const auto& entry : gt) data.dataset_images.insert({scene_id, entry.first});
    if (target_scenes.count(scene_id) == 0) continue;
    const auto info = io::read_scene_gt_info(dataset.scene_gt_info_path(params.split, scene_id));
    const auto cameras = io::read_scene_camera(dataset.scene_camera_path(params.split, scene_id));
    for (const io::Target& t : data.targets) {
      if (t.scene_id != scene_id || data.images.count({t.scene_id, t.im_id}) > 0) continue;
      const std::string where = "target scene " + std::to_string(t.scene_id) + " image " + std::to_string(t.im_id);
      const auto g = gt.find(t.im_id);
      const auto i = info.find(t.im_id);
      const auto c = cameras.find(t.im_id);
      if (g == gt.end())
        throw FormatError(targets_file, where + ": not in " + dataset.scene_gt_path(params.split, scene_id));
      if (i == info.end() || i->second.size() != g->second.size()) {
        throw FormatError(dataset.scene_gt_info_path(params.split, scene_id),
                          where + ": no entry, or not one per scene_gt instance");
      }
      if (c == cameras.end())
        throw FormatError(dataset.scene_camera_path(params.split, scene_id), where + ": no entry");
      EvaluationImage image;
      image.scene_id = t.scene_id;
      image.im_id = t.im_id;
      image.camera = c->second.camera;
      image.camera.width = camera.width;
      image.camera.height = camera.height;
      image.gt = g->second;
      image.info = i->second;
      // The one rule for which file is an image's depth (bop_frames.hpp); "" = none (VSD is then off).
      image.depth_path = io::find_depth_image(dataset, params.split, t.scene_id, t.im_id);
      data.images.emplace(ImageKey{t.scene_id, t.im_id}, std::move(image));
    }
  }
  for (const io::Target& t : data.targets) {
    const std::string where = "target scene " + std::to_string(t.scene_id) + " image " + std::to_string(t.im_id);
    if (data.images.count({t.scene_id, t.im_id}) == 0) {
      throw FormatError(targets_file, where + ": the " + params.split + " split has no such scene");
    }
    if (!data.models.contains(t.obj_id)) {
      throw FormatError(targets_file, where + ": object " + std::to_string(t.obj_id) + " has no model in " +
                                          dataset.models_dir(true));
    }
  }

  // VSD needs the test depth of every target image.
  std::size_t missing = 0;
  std::string first_missing;
  for (const auto& entry : data.images) {
    if (entry.second.depth_path.empty()) {
      if (missing++ == 0) {
        first_missing = dataset.image_path(params.split, entry.second.scene_id, "depth", entry.second.im_id);
      }
    }
  }
  data.vsd = params.compute_vsd && missing == 0;
  if (!params.compute_vsd) {
    data.vsd_reason = "not requested";
  } else if (missing > 0) {
    data.vsd_reason = "VSD needs the depth image of every target image; " + std::to_string(missing) + " of " +
                      std::to_string(data.images.size()) + " are missing (first: " + first_missing + ")";
  }
  return data;
}

EvaluationData load_evaluation_data(const std::string& dataset_dir) {
  const EvaluationParams defaults;
  return load_evaluation_data(dataset_dir, defaults);
}

ResultRows read_result_rows(const std::string& csv_path) {
  ResultRows results;
  results.path = csv_path;
  results.rows = io::read_results_csv(csv_path);
  results.lines = row_lines(csv_path);
  if (results.lines.size() != results.rows.size()) {
    throw FormatError(csv_path, "internal: " + std::to_string(results.rows.size()) + " rows but " +
                                    std::to_string(results.lines.size()) + " row lines");
  }
  return results;
}

ResultRows read_result_rows(const std::vector<std::string>& csv_paths) {
  if (csv_paths.size() == 1) return read_result_rows(csv_paths.front());
  std::vector<io::ResultsFile> files;
  for (const std::string& path : csv_paths) files.push_back({path, io::read_results_csv(path)});
  ResultRows results;
  results.rows = io::merge_results(files);
  for (std::size_t i = 0; i < results.rows.size(); ++i) results.lines.push_back(i + 2);  // after the header
  for (const std::string& path : csv_paths) results.path += (results.path.empty() ? "" : " + ") + path;
  return results;
}

Evaluation evaluate_results(const EvaluationData& data, const ResultRows& results) {
  const EvaluationParams& p = data.params;
  Evaluation ev;
  ev.dataset_root = data.dataset_root;
  ev.results_path = results.path;
  ev.params = p;
  ev.rows = static_cast<long>(results.rows.size());
  ev.vsd_reason = data.vsd_reason;
  ev.bop19_average_time_per_image = average_time_per_image(results);

  // Steps 1 - 2: the rows of each target, in file order.
  std::map<std::pair<ImageKey, int>, std::vector<std::size_t>> target_rows;
  for (const io::Target& t : data.targets) target_rows[{{t.scene_id, t.im_id}, t.obj_id}];
  LineWarning unknown_image("name an image that is not in the dataset's " + p.split + " split: not evaluated");
  LineWarning unknown_object("name an object without a model in models_eval: not evaluated");
  LineWarning not_rotation("have an R that is not a rotation within " + std::to_string(io::kBopRotationTolerance) +
                           " (max |R^T R - I|, det R > 0): evaluated as it is, as the BOP toolkit does");
  for (std::size_t i = 0; i < results.rows.size(); ++i) {
    const io::BopResult& r = results.rows[i];
    if (data.dataset_images.count({r.scene_id, r.im_id}) == 0) {
      unknown_image.add(results.lines[i]);
      continue;
    }
    if (!data.models.contains(r.obj_id)) {
      unknown_object.add(results.lines[i]);
      continue;
    }
    if (!is_rotation(r.R, io::kBopRotationTolerance)) not_rotation.add(results.lines[i]);
    const auto it = target_rows.find({{r.scene_id, r.im_id}, r.obj_id});
    if (it != target_rows.end()) it->second.push_back(i);
  }
  unknown_image.flush(results.path, ev.warnings);
  unknown_object.flush(results.path, ev.warnings);
  not_rotation.flush(results.path, ev.warnings);

  std::optional<synth::Renderer> renderer;
  if (data.vsd) renderer.emplace();

  Tally all = make_tally(0, p, data.vsd);
  std::map<int, Tally> per_object;
  for (int obj_id : data.models.ids()) per_object.emplace(obj_id, make_tally(obj_id, p, data.vsd));

  // Targets image by image (the validity of step 4 looks at all targets of an image).
  std::map<ImageKey, std::map<int, int>> image_targets;  // image -> object -> inst_count
  for (const io::Target& t : data.targets) image_targets[{t.scene_id, t.im_id}][t.obj_id] = t.inst_count;
  for (const auto& [key, inst_counts] : image_targets) {
    const EvaluationImage& image = data.images.at(key);
    const std::vector<bool> valid = valid_ground_truth(image, inst_counts, p.visib_gt_min);
    Image<float> depth_m;
    if (data.vsd) {
      const DepthImage raw = io::read_depth(image.depth_path);
      depth_m = Image<float>(raw.width, raw.height);
      for (std::size_t k = 0; k < raw.data.size(); ++k) {
        depth_m.data[k] = static_cast<float>(raw.data[k] * image.camera.metres_per_unit());
      }
    }
    for (const auto& [obj_id, inst_count] : inst_counts) {
      Group group;
      group.obj_id = obj_id;
      group.image = &image;
      for (std::size_t g = 0; g < image.gt.size(); ++g) {
        if (image.gt[g].obj_id != obj_id) continue;
        group.gt_indices.push_back(g);
        group.gt_valid.push_back(valid[g]);
      }
      // Step 2, eval_calc_errors.py: sorted by score (stable, descending), the first inst_count.
      std::vector<std::size_t> rows = target_rows.at({key, obj_id});
      std::stable_sort(rows.begin(), rows.end(),
                       [&](std::size_t a, std::size_t b) { return results.rows[a].score > results.rows[b].score; });
      if (rows.size() > static_cast<std::size_t>(std::max(inst_count, 0)))
        rows.resize(static_cast<std::size_t>(std::max(inst_count, 0)));
      group.rows = rows;
      group.diameter_m = data.models.at(obj_id).diameter_m;
      for (std::size_t r : rows) group.scores.push_back(results.rows[r].score);
      ev.rows_evaluated += static_cast<long>(rows.size());

      compute_errors(group, results.rows, data, renderer ? &*renderer : nullptr, data.vsd ? &depth_m : nullptr,
                     ev.warnings);
      Tally& object = per_object.at(obj_id);
      for (Tally* t : {&all, &object}) add_group(*t, group, p);
      add_outcomes(group, results.lines, p.cm_deg, all, object, ev.outcomes);
    }
  }
  ev.rows_not_evaluated = ev.rows - ev.rows_evaluated;

  finish(all, p);
  ev.overall = all.scores;
  for (auto& entry : per_object) {
    finish(entry.second, p);
    ev.per_object.push_back(entry.second.scores);
  }
  ev.bop19_average_recall_mssd = ev.overall.mssd.average_recall();
  ev.bop19_average_recall_mspd = ev.overall.mspd.average_recall();
  if (data.vsd) {
    ev.bop19_average_recall_vsd = ev.overall.vsd.average_recall();
    ev.bop19_average_recall =
        numpy_mean({*ev.bop19_average_recall_vsd, ev.bop19_average_recall_mssd, ev.bop19_average_recall_mspd});
  }
  return ev;
}

}  // namespace pose6d::evaluate
