#pragma once
// Point-pair features: pose hypotheses of a known object in a scene, whatever way it lies
// ([Drost10], with [Vidal18]'s improvements).
//
// The feature of two oriented points (p1, n1), (p2, n2), d = p2 - p1, is
//     F = (|d|, angle(n1, d), angle(n2, d), angle(n1, n2))            [Drost10] eq. 1
// quantised (distance in steps of a fraction of the model's diameter, angles in angle_step_deg).
//
// Model side (PpfModel, built once): the model's surface samples are thinned on a voxel grid of
// sampling_rel x diameter, keeping in each voxel the points whose normals differ by more than
// normal_split_deg ([Vidal18] sec. 2.1: a thin part's two sides keep both normals, which an average
// would cancel). Every ordered pair (i, j) is stored under its quantised F with alpha_m, the angle
// about the x axis that brings p_j into the half plane {y > 0, z = 0} once p_i is moved to the
// origin and n_i turned onto x ([Drost10] sec. 3.3).
//
// Scene side (match_ppf): every reference_step-th scene point (or one per cell of a grid of
// reference_voxel_rel x diameter) s_r is paired with the scene points
// within the model's diameter of it ([Vidal18]'s distance bound, no pair can be a model pair beyond
// it; found on a grid of diameter-wide cells, the 27 around s_r's own). Each pair looks its F up; every model pair (m_i, alpha_m) stored there votes for
// (m_i, alpha = alpha_m - alpha_s) in s_r's accumulator ([Drost10]'s "alpha trick": alpha_s depends on
// the scene pair only). [Vidal18] sec. 2.2: a pair also votes in the neighbouring feature bins when its
// value lies within neighbour_margin of a bin edge (noise moves features across edges), and a flag
// per (feature bin, alpha_s bin) keeps one reference point from voting twice for the same bin (on a
// plane, many pairs of a reference have the same feature). The accumulator's peak gives a pose per
// reference point (peaks_per_reference > 1: also its further peaks, one per model point, holding
// peak_fraction of its maximum),
//     T_cam_obj = T_s^-1 R_x(alpha) T_m       ([Drost10] eq. 2)
// with T_s, T_m moving s_r, m_i to the origin and turning their normals onto x.
//
// Pose clustering ([Drost10] sec. 3.5): the poses, most votes first, join the first cluster whose
// first pose is within cluster_rotation_deg and cluster_translation_rel x diameter; a cluster's
// score is its members' votes summed, its pose their vote-weighted mean (quaternions sign-aligned).
// The clusters, best first, are the hypotheses.
//
// Determinism: reference points are split into blocks of a fixed size whatever the thread count,
// each reference's pose is computed alone, and clustering runs on them in a fixed order: the same
// input and parameters give the same hypotheses, bit for bit, for any `threads`.
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/geometry/kdtree.hpp"

namespace pose6d::registration {

// The quantisation of the features, shared by the model table and the scene that is matched to it.
struct PpfModelParams {
  // Voxel of the model's (and the scene's) sampling, a fraction of the model diameter; (0, 1].
  // [Vidal18] uses 0.05 on the BOP datasets. 0.06: on the real LM-O frame (docs/benchmarks.md) it
  // found the same objects as 0.04 at a third of the time (the pairs grow with the square of the
  // points on both sides).
  double sampling_rel = 0.06;
  // Distance quantisation step, a fraction of the model diameter; (0, 1]. [Drost10]: 0.05.
  double distance_step_rel = 0.05;
  // Angle quantisation step, degrees; [1, 90]. [Drost10]: 360 / 30 = 12.
  double angle_step_deg = 12.0;
  // Rotation-angle (alpha) bins of the accumulator span 360 degrees in this step; [11.25, 90] (at
  // most 32 bins: one 32-bit flag word per feature bin). [Drost10]: 12.
  double alpha_step_deg = 12.0;
  // Normal-aware sampling: a sample joins a voxel's kept point only when their normals are within
  // this angle, degrees; [0, 180] (180 = one point per voxel). [Vidal18]: 30.
  double normal_split_deg = 30.0;
  // Throws InvalidArgument naming PpfModelParams, the field and its allowed range.
  void validate() const;
};

struct PpfModelParts;  // ppf_cache.hpp

// The model's point-pair table, built once and then only read (from any number of threads).
class PpfModel {
 public:
  // From points with unit normals in the model frame (e.g. model::ObjectModel::surface, or a scanned
  // model with estimated normals) and the model's diameter in metres. Throws InvalidArgument for
  // points without normals, a non-finite point or normal, a diameter not finite and > 0, fewer than
  // 3 points after the sampling (naming how many there were), or bad params.
  PpfModel(const PointCloud& points, double diameter_m, const PpfModelParams& params = {});

  const PpfModelParams& params() const { return params_; }
  double diameter_m() const { return diameter_m_; }
  const PointCloud& points() const { return points_; }  // the sampled points with their normals
  std::size_t pair_count() const { return entries_.size(); }

  // The table, for the matcher: entries of feature key k are entries()[offsets()[k] ..
  // offsets()[k + 1]).
  struct Entry {
    std::uint32_t point = 0;  // model point index (the pair's first point)
    float alpha = 0.0f;       // alpha_m, radians in (-pi, pi]
  };
  const std::vector<std::uint32_t>& offsets() const { return offsets_; }
  const std::vector<Entry>& entries() const { return entries_; }
  int distance_bins() const { return distance_bins_; }
  int angle_bins() const { return angle_bins_; }
  int alpha_bins() const { return alpha_bins_; }
  double distance_step_m() const { return distance_step_m_; }
  // T_m of each sampled point: moves it to the origin and turns its normal onto x.
  const std::vector<Eigen::Isometry3f>& to_local() const { return to_local_; }

 private:
  // The disk cache (ppf_cache.hpp) rebuilds a table from the parts these accessors return.
  friend PpfModel ppf_model_from_parts(PpfModelParts parts);
  PpfModel() = default;

  PpfModelParams params_;
  double diameter_m_ = 0.0;
  double distance_step_m_ = 0.0;
  int distance_bins_ = 0, angle_bins_ = 0, alpha_bins_ = 0;
  PointCloud points_;
  std::vector<Eigen::Isometry3f> to_local_;
  std::vector<std::uint32_t> offsets_;
  std::vector<Entry> entries_;
};

// Vidal's normal-aware voxel sampling (see above): the points of `cloud` (with normals) kept on a
// grid of voxel_m, in voxel order; a voxel keeps its first point and each later one whose normal is
// more than normal_split_deg from every point it kept. Invalid points (or normals) are skipped.
// Throws InvalidArgument for a cloud without normals or a voxel not finite and > 0.
PointCloud normal_aware_sample(const PointCloud& cloud, double voxel_m, double normal_split_deg);

// A scene prepared for matching: its sampled points with normals (camera frame) and a tree over them
// (for callers' nearest-point queries; match_ppf finds its pairs on its own grid).
struct PpfScene {
  PointCloud points;
  std::unique_ptr<geometry::KdTree> tree;
};

// The scene points of `cloud` (with normals, e.g. geometry::estimate_normals_organised; organised
// or not) thinned on a voxel grid of voxel_m (geometry::voxel_downsample, normals averaged) and
// indexed. `keep` (optional, the cloud's size): only points with keep[i] != 0 (a search region).
// Points without a finite normal are dropped. Throws InvalidArgument for a cloud without normals, a
// keep of another size or a voxel not finite and > 0.
PpfScene make_ppf_scene(const PointCloud& cloud, double voxel_m, const std::vector<std::uint8_t>* keep = nullptr);

struct PpfMatchParams {
  // Every reference_step-th scene point is a reference point; >= 1. [Drost10]: 5 (a fifth); 10 found
  // the same LM-O objects at half the time (docs/benchmarks.md).
  int reference_step = 10;
  // > 0: the reference points are instead one per occupied cell of a grid this fraction of the
  // model diameter wide (the point nearest the cell's centre), an even coverage that gives each
  // surface patch, a small object's too, its reference; [0, 1], 0 = every reference_step-th. Off:
  // on the clutter benchmark's tuning frames 0.2 and 0.25 found as many targets as every 10th point
  // (the right pose ranked among the refined more often, but the score did not pick it), and on the
  // real LM-O frame 0.2 lost the duck at 1.4-1.8 times the references (docs/benchmarks.md, "The
  // hypotheses").
  double reference_voxel_rel = 0.0;
  // A feature also votes in the neighbouring bin of a dimension when it lies within this fraction of
  // a bin of its edge; [0, 0.5] (0 = only its own bin, 0.5 = always the nearer neighbour as well).
  // [Vidal18] votes the neighbours; on the real LM-O frame 0.25 cost 2.5-4 times the votes of 0 and
  // found no further object (the eggbox and the glue stayed lost), so it is off by default.
  double neighbour_margin = 0.0;
  bool vote_flags = true;  // [Vidal18]'s flags against a reference voting twice for a bin
  // Poses taken from each reference's accumulator into the clustering, at most; [1, 8]. 1 is
  // [Drost10]'s maximum alone; more keeps (a common variant, not checked against [Vidal18]'s or
  // [Hinterstoisser16]'s text) the
  // further peaks (the best alpha of other model points) holding at least peak_fraction of the
  // reference's maximum: a reference on a symmetric or repeated part, or in clutter whose pairs
  // outvote the object's, still votes for the right pose. 1: on the clutter benchmark's tuning frames
  // 3 peaks (fraction 0.9) found 108 of 131 targets against 114 and 2 (0.97) 109 (the clutter's
  // further peaks form clusters of wrong poses), and on the real LM-O frame 3 lost the duck
  // (docs/benchmarks.md, "The hypotheses").
  int peaks_per_reference = 1;
  double peak_fraction = 0.9;  // (0, 1]: a further peak's votes over the reference's maximum
  // Pose clustering ([Drost10]: 2 pi / 30 and a tenth of the diameter): rotation, degrees, (0, 180];
  // translation, a fraction of the diameter, (0, 1]. [Vidal18] uses 0.1 d and 12-30 degrees; 20
  // degrees found one target fewer on the clutter benchmark's tuning frames.
  double cluster_rotation_deg = 12.0;
  double cluster_translation_rel = 0.1;
  int max_hypotheses = 10;  // clusters returned at most, best first; >= 1
  int threads = 1;          // worker threads over the reference points; 1..256 (results do not depend on it)
  // Throws InvalidArgument naming PpfMatchParams, the field and its allowed range.
  void validate() const;
};

struct PpfHypothesis {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  double votes = 0.0;    // the cluster's summed votes
  int poses = 0;         // reference poses in the cluster
};

struct PpfMatchStats {
  std::size_t scene_points = 0;     // sampled scene points
  std::size_t reference_points = 0;
  std::size_t pairs = 0;            // scene pairs looked up (within the diameter)
  std::size_t votes = 0;            // votes cast
};

// The pose hypotheses of `model` in `scene`, best first (empty when the scene has fewer than 2 points
// or no pair matched). Throws InvalidArgument for bad params.
std::vector<PpfHypothesis> match_ppf(const PpfModel& model, const PpfScene& scene, const PpfMatchParams& params = {},
                                      PpfMatchStats* stats = nullptr);

}  // namespace pose6d::registration
