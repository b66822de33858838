#pragma once
// The networks' pose refined against the object's own points, torch-free: the refine stage's
// point-to-plane ICP (refine/icp.hpp) fits the predicted class's primitive ([PointNetGrasp] Table C.1,
// synth/primitives.hpp) to the observed cluster, from several starts, and keeps the best fit.
//
// Why several starts: the rotation and sign networks are the weak ones (tens of degrees off, the
// sign of psi near chance), and ICP's basin is about 20-30 degrees wide. Each start is one of the
// caller's poses (the networks' pose, the same with psi's sign flipped: pointnet_starts) turned by
// a small grid of rotations about its own axes (start_offset_deg, start_offset_steps).
//
// Why a size search: the object's size within its class is not known at inference (Table C.1 gives
// ranges, the training data draws 16 models a class). A class made of one part (cube, cuboid,
// cylinder, I-beam) takes its sizes from the extents of the observed points in the fitted object
// frame (their 2-98 % quantile spans, clamped to Table C.1's range), fitted again with the new
// size (size_rounds times); a combination (two cuboids, two cylinders, cuboid + cylinder) has fixed
// rows in Table C.1, and each row is a hypothesis of its own.
//
// The fit's association (PoseRefineParams::association): model_to_scene is the refine stage's own
// direction (its camera-facing, unhidden model points paired with the observed points; a fit whose
// pairs are one plane, which its exact normals make singular, falls back to scene_to_model);
// scene_to_model pairs each observed point with its nearest model surface point (the refine
// stage's KD-tree ICP with the roles of model and scene swapped: the observed points carry PCA
// normals [PCANormals]). model_to_scene is the default: on 350 test frames 0.48 against 0.63 cm
// and 13.9 against 19.0 degrees (docs/learn.md "ICP refinement").
//
// The score of a fit (what the starts compete on): the fraction of observed points within
// inlier_distance_m of the model's surface, times the fraction of the model's camera-facing
// surface samples with an observed point within that distance. The first alone prefers a model too
// large (any observed face fits on a larger face), the second alone one too small.
#include <Eigen/Geometry>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/synth/primitives.hpp"

namespace pose6d::learn {

enum class IcpAssociation {
  scene_to_model,  // each observed point to the nearest model surface point
  model_to_scene,  // each camera-facing model point to the nearest observed point (the default)
};
const char* icp_association_name(IcpAssociation association);  // "scene_to_model", "model_to_scene"

struct PoseRefineParams {
  IcpAssociation association = IcpAssociation::model_to_scene;
  // The ICP of every fit (refine/icp.hpp's defaults: 4, 2, 1 cm, 20 steps). visible_only and
  // self_occlusion are turned off for scene_to_model (the "model" there is the observed points).
  refine::IcpParams icp;
  // The rotations tried about each start's own axes: every (a, b, c) in {-k, ..., k}^3 times
  // start_offset_deg, as Rx(a) Ry(b) Rz(c); k = start_offset_steps (0..3), degrees in (0, 90].
  // 30 degrees, k = 1: 27 turns a start, within ICP's basin of one another.
  double start_offset_deg = 30.0;
  int start_offset_steps = 1;
  // Also start from the 24 rotations that put the object's axes on the observed faces' frame (the
  // normal direction most observed normals share, the most shared one perpendicular to it): a
  // primitive's faces lie on its axes, so one of them is near the truth whatever the networks said.
  bool face_starts = true;
  // The first fit of every start is a coarse one (4 then 2 cm, 10 steps); the finalists get `icp`.
  refine::IcpParams coarse_icp = [] {
    refine::IcpParams p;
    p.levels = {{4, 0.04, 6}, {2, 0.02, 4}};
    return p;
  }();
  // The best `finalists` (>= 1) starts of the first fit (at the class's middle size) go on to the
  // size rounds; size_rounds (0..5) fits with the size measured again each time.
  int finalists = 3;
  int size_rounds = 2;
  // Finalists scoring within tie_score (in [0, 1]) of the best are told apart by the rotation
  // nearest the caller's first start (the networks' pose): 0 = the best score alone.
  double tie_score = 0.02;
  // At most this many observed points are used (every k-th of the cluster), >= 30; at least
  // min_points (>= 6) are needed.
  int max_points = 800;
  int min_points = 30;
  int surface_points = 1000;  // samples on the model's surface, >= 100
  // An observed point within this distance of the model's surface (point to the nearest sample's
  // plane, and within 2 x this of the sample itself) fits; the same for a model sample's nearest
  // observed point. Metres, (0, 0.05]. 4 mm: a few times the D435's noise at 0.8 m.
  double inlier_distance_m = 0.004;

  // Throws InvalidArgument naming PoseRefineParams, the field and its allowed range (and what
  // IcpParams::validate throws).
  void validate() const;
};

struct RefinedPose {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();  // the best fit
  synth::PrimitiveShape shape;  // the size it settled on (the class's shape with Table C.1 sizes)
  // The last ICP of the best fit: its status, steps, final RMS (metres) and inlier fraction.
  refine::IcpStatus status = refine::IcpStatus::too_few_pairs;
  int iterations = 0;
  double rms_m = 0.0;
  double inlier_fraction = 0.0;
  // The score (see above) and its two factors.
  double fit_fraction = 0.0;
  double coverage = 0.0;
  double score = 0.0;
  int start = 0;   // the winning start's index in the caller's list
  int fits = 0;    // ICP runs made
};

// Refines `starts` (T_cam_obj poses, at least one) of a primitive of class `label` (index in
// synth::kPrimitiveKinds) against `observed` (the object's points, camera frame, metres; invalid
// points skipped). Throws InvalidArgument naming the input for an unknown label, no starts, a start
// that is not a finite rigid transform, fewer than params.min_points valid observed points, or bad
// params.
RefinedPose refine_primitive_pose(const PointCloud& observed, int label, const std::vector<Eigen::Isometry3d>& starts,
                                  const PoseRefineParams& params = {});

// The starts a PointNet pose gives: T_cam_obj itself and, where psi's sign means something
// (sign_defined), the same pose with psi's sign flipped. R_cam_world: the rotation the networks'
// Euler angles are relative to (R_cam_obj = R_cam_world R(phi, theta, psi)).
std::vector<Eigen::Isometry3d> pointnet_starts(const Eigen::Isometry3d& T_cam_obj, const Eigen::Matrix3d& R_cam_world,
                                               bool sign_defined);

// Whether psi's sign means anything for a class: not for the cylinder and the two cylinders (a
// continuous symmetry about z; pose_metrics.hpp psi_sign_defined for a model). Throws
// InvalidArgument for an unknown label.
bool primitive_psi_sign_defined(int label);

// Table C.1's middle size of a class (the combinations: their first row). Throws InvalidArgument
// for an unknown label.
synth::PrimitiveShape middle_shape(int label);

}  // namespace pose6d::learn
