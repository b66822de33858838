#pragma once
// Scoring a BOP results file against a BOP dataset: the BOP Challenge 2019 average recalls
// (scripts/eval_bop19_pose.py with eval_calc_errors.py and eval_calc_scores.py of the BOP
// toolkit), and, on the same matching of estimates to targets, the accuracy figures of [Deep3DPose]
// and [DGLL] (ADD(-S) below 10 % of the diameter, 5 cm / 5 degrees, accuracy-vs-threshold curves,
// the AUC of ADD-S up to 10 cm, median rotation and translation errors), per object and overall.
//
// How the toolkit counts, and so how this does (the .cpp cites each step):
// 1. Targets come from test_targets_bop19.json: (scene, image, object, inst_count).
// 2. For each target the inst_count estimates of that object in that image with the highest score
//    are evaluated (a stable sort: ties keep file order); other rows are not evaluated.
// 3. Each evaluated estimate gets an error against every ground-truth instance of its object in its
//    image (MSSD and ADD(-S) are +infinity when the two poses' centres are a diameter or more apart,
//    VSD is 1 when their bounding spheres' images do not overlap).
// 4. Valid ground truth: with visib_gt_min < 0 (the BOP19 default) the inst_count instances of each
//    target with the largest visib_fract; with visib_gt_min >= 0 every instance of a target object
//    with visib_fract >= visib_gt_min. The valid instances are the targets counted in the recall's
//    denominator.
// 5. Per image and object, per threshold, the greedy matching of scores.hpp; recall = matched valid
//    instances / valid instances; AR = numpy.mean of the recalls over the thresholds (VSD: over
//    10 taus x 10 thresholds); bop19_average_recall = mean of AR_VSD, AR_MSSD, AR_MSPD.
// 6. Thresholds: MSSD below k * diameter, MSPD below k * (image width / 640) pixels, as the toolkit
//    normalises (MSPD errors times 640 / width, then compared with 5 .. 50).
// 7. bop19_average_time_per_image: the mean over the images of the results file of their time
//    (every row of an image must give the same time within 1 ms); -1 if any time is negative.
//
// The accuracy figures use the same evaluated estimates and valid instances: ADD(-S) and 5 cm /
// 5 deg accuracies and curves match per threshold like the BOP recalls; the AUC, the medians and the
// per-target errors use one estimate per valid instance: the toolkit's greedy matching with no
// threshold on MSSD (so each instance gets the highest-scored estimate closest to it, or none).
// With one instance per object and image (LM-O and most of BOP) every definition pairs each target
// with its highest-scored estimate.
//
// Bad input: malformed rows are FormatErrors naming the file and line (io::read_results_csv), as are
// inconsistent times of one image. Warnings name the lines of rows for images or objects the dataset
// does not have (not evaluated, as the toolkit, which only looks at targets) and of rows whose R is
// not a rotation within io::kBopRotationTolerance (evaluated as they are, as the toolkit does).
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/mesh.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/evaluate/scores.hpp"
#include "pose6d/evaluate/vsd.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/shard.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/model/symmetry.hpp"

namespace pose6d::evaluate {

// np.arange(0.05, 0.51, 0.05) as numpy computes it (0.05 + k * 0.05): the BOP19 MSSD thresholds
// (fractions of the diameter), VSD taus and VSD thresholds.
std::vector<double> bop19_fraction_thresholds();
// np.arange(5, 51, 5): the BOP19 MSPD thresholds, pixels at an image width of 640.
std::vector<double> bop19_mspd_thresholds_px();
// 0.01, 0.02, ..., 0.50: thresholds of the ADD(-S) accuracy curve, fractions of the diameter.
std::vector<double> add_s_curve_thresholds();

struct EvaluationParams {
  std::string split = "test";
  std::string targets_path;  // empty: <dataset>/test_targets_bop19.json
  // Which ground truth counts (see step 4 above); -1 is eval_bop19_pose.py's value.
  double visib_gt_min = -1.0;
  // Evaluate the targets of one shard's images only (io::shard_targets; default 1/1, all). Recalls
  // are ratios over all targets, so shards' scores do not add up: score the whole run by evaluating
  // the merged results (io/results_merge.hpp) or all shards' files at once.
  io::Shard shard;
  double max_symmetry_step = model::kBopMaxSymmetryStep;                      // discretisation of continuous symmetries
  std::vector<double> mssd_thresholds = bop19_fraction_thresholds();    // fractions of the diameter
  std::vector<double> mspd_thresholds_px = bop19_mspd_thresholds_px();  // pixels at width 640
  // VSD is computed when every target image has a depth image (<scene>/depth/<im>.png) and
  // compute_vsd is true; its thresholds are fractions like MSSD's.
  bool compute_vsd = true;
  VsdParams vsd;
  std::vector<double> vsd_thresholds = bop19_fraction_thresholds();
  // ADD(-S): correct below this fraction of the diameter ([Deep3DPose], [DGLL] section IV: 10 %) and
  // the accuracy-vs-threshold curve ([Deep3DPose] Figures 4.5, 4.6) at these fractions.
  double add_s_threshold = 0.1;
  std::vector<double> add_s_curve = add_s_curve_thresholds();
  // The AUC of ADD-S up to adds_auc_max_m (PoseCNN: 10 cm) needs ADD-S of every object, where
  // ADD(-S) needs it for the symmetric ones only; false skips it (Scores::adds_auc is then NaN).
  bool adds_auc = true;
  double adds_auc_max_m = 0.10;
  CmDegCriterion cm_deg;  // 5 cm, 5 degrees ([DGLL] Table III)

  // Throws InvalidArgument naming the field: split a plain folder name; visib_gt_min finite and
  // <= 1; max_symmetry_step, add_s_threshold, adds_auc_max_m and cm_deg's two limits finite and > 0;
  // every threshold list non-empty with finite values > 0; and what vsd.validate() and
  // shard.validate() reject.
  void validate() const;
};

// One target image: its camera and ground truth.
struct EvaluationImage {
  int scene_id = 0;
  int im_id = 0;
  CameraIntrinsics camera;       // K and depth scale of scene_camera.json, size of camera.json
  std::vector<io::GtPose> gt;    // scene_gt.json, in file order (the ground-truth index)
  std::vector<io::GtInfo> info;  // scene_gt_info.json, same order
  std::string depth_path;        // for VSD; empty when not computed
};

// Everything read from the dataset, once (the results are scored against it by evaluate_results()).
struct EvaluationData {
  EvaluationParams params;
  std::string dataset_root;
  int image_width = 0;  // camera.json width (MSPD normalisation)
  std::vector<io::Target> targets;
  std::map<std::pair<int, int>, EvaluationImage> images;  // target images by (scene, image)
  std::set<std::pair<int, int>> dataset_images;           // every image of the split's scene_gt files
  // The objects as the BOP toolkit evaluates them (model type "eval"): models_eval/ loaded as the
  // models folder (model::load_bop_models), so eval points and the mesh VSD renders are both its
  // meshes, diameter and symmetries its models_info.json.
  model::ModelDatabase models;
  bool vsd = false;                                       // VSD is computed
  std::string vsd_reason;                                 // why not, when it is not
};

// Reads the targets, scene_camera/scene_gt/scene_gt_info of the split, camera.json and models_eval
// (with models_info.json). Throws IoError / FormatError naming the file for missing or malformed
// dataset files, and FormatError when a target names an image or object the dataset lacks.
EvaluationData load_evaluation_data(const std::string& dataset_dir, const EvaluationParams& params);
EvaluationData load_evaluation_data(const std::string& dataset_dir);  // with the default EvaluationParams

// A results file's rows and the 1-based line of each (for warnings that name lines).
struct ResultRows {
  std::string path;
  std::vector<io::BopResult> rows;
  std::vector<std::size_t> lines;
};
// io::read_results_csv, plus the line numbers. Throws what read_results_csv throws.
ResultRows read_result_rows(const std::string& csv_path);
// Several files as one (the shards of a run): io::merge_results of their rows, so the same rows in
// the same order as the file `pose6d merge` writes, and evaluate_results gives the same figures.
// path joins the paths with " + "; lines are those of the merged file (header on line 1). Throws
// what read_results_csv and merge_results throw (a missing file, a bad header, overlapping files).
ResultRows read_result_rows(const std::vector<std::string>& csv_paths);

// One figure set, for one object or for all.
struct Scores {
  int obj_id = 0;                    // 0: all objects
  long targets = 0;                  // valid ground-truth instances (the recall denominators)
  long estimates = 0;                // rows evaluated (the top inst_count per target)
  RecallCurve mssd;                  // thresholds: fractions of the diameter
  RecallCurve mspd;                  // thresholds: pixels at width 640
  RecallCurve vsd;                   // tau-major: vsd.taus x vsd_thresholds; empty when VSD is not computed
  RecallCurve add_s;                 // ADD(-S) recall at params.add_s_curve (fractions of the diameter)
  double add_s_accuracy = 0.0;       // ADD(-S) < add_s_threshold x diameter
  double cm_deg_accuracy = 0.0;      // 5 cm / 5 deg
  double adds_auc = 0.0;             // AUC of ADD-S (not ADD(-S)) up to adds_auc_max_m; NaN if skipped
  double median_rotation_deg = 0.0;  // over the targets paired with an estimate; NaN if none
  double median_translation_m = 0.0;
};

// One valid ground-truth instance and the estimate paired with it (the no-threshold matching).
struct TargetOutcome {
  int scene_id = 0;
  int im_id = 0;
  int obj_id = 0;
  int gt_index = 0;  // position in scene_gt.json
  double visib_fract = 0.0;
  std::size_t line = 0;  // the paired estimate's line in the results file; 0 = none
  // The paired estimate's errors; +infinity when there is none.
  double mssd_m = 0.0;
  double mspd_px = 0.0;
  double add_s_m = 0.0;  // ADD(-S)
  double adds_m = 0.0;   // ADD-S; NaN when params.adds_auc is false and the object is not symmetric
  double rotation_deg = 0.0;
  double translation_m = 0.0;
  bool cm_deg = false;
};

struct Evaluation {
  std::string dataset_root;
  std::string results_path;
  EvaluationParams params;

  // The BOP toolkit's final scores, under its own names (scores_bop19.json).
  double bop19_average_recall_mssd = 0.0;
  double bop19_average_recall_mspd = 0.0;
  std::optional<double> bop19_average_recall_vsd;  // unset when VSD is not computed
  std::optional<double> bop19_average_recall;      // mean of the three; unset without VSD
  double bop19_average_time_per_image = -1.0;
  std::string vsd_reason;  // why VSD was not computed

  Scores overall;
  std::vector<Scores> per_object;  // ascending object id, every object of the dataset's models
  std::vector<TargetOutcome> outcomes;

  long rows = 0;                // rows in the file
  long rows_evaluated = 0;      // top inst_count rows of targets
  long rows_not_evaluated = 0;  // rows of targets beyond inst_count, and rows of non-target images
  std::vector<std::string> warnings;
};

// Scores the rows against the data.
Evaluation evaluate_results(const EvaluationData& data, const ResultRows& results);

}  // namespace pose6d::evaluate
