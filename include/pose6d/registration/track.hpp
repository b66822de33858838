#pragma once
// Tracking a known object through a depth sequence: each frame refines the previous frame's pose by
// point-to-plane ICP alone (refine::icp_projective, [MixedDL]'s refinement), which costs a few
// milliseconds, and only when that pose's score drops below the frame's threshold (the object
// moved too far, was hidden or left the view) or the ICP fails does the frame run the full
// detection (register_object: point-pair features over the whole frame, then ICP), hundreds of
// milliseconds. Both poses are scored by score_hypothesis (by verification, TrackParams::verify),
// so that the ICP's and the detection's compare on one scale.
//
//   Tracker tracker(model, T_init);            // T_init: the first frame's pose (a detection, a file)
//   for (each depth frame) {
//     const TrackStep s = tracker.step(depth, camera);   // s.T_cam_obj, s.score, s.redetected, ...
//   }
//
// While the object stays lost (no pose at or above the threshold), each frame tries the ICP from the
// last good pose and then the detection again; the reported pose is the best one found, flagged
// `lost`, and the next frame still starts from the last good pose, so that an ICP that slid onto an
// occluder does not carry the track away with it. An object hidden behind a nearer surface (by
// verification's occluded pixels) is lost without a detection: the last good pose is reported.
#include <Eigen/Geometry>
#include <cstddef>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/registration/register_object.hpp"

namespace pose6d::registration {

// IcpParams with skip_occluded = true (TrackParams::icp).
refine::IcpParams tracking_icp();
// VerifyParams with tolerance_diameter_fraction = 0 (TrackParams::verification).
VerifyParams tracking_verification();

struct TrackParams {
  // The frame-to-frame ICP: the refine stage's defaults (three levels, 4 cm to 1 cm, which reach
  // poses 2 cm and 20 degrees off, past the 2 cm and 5 degrees a frame: docs/benchmarks.md,
  // "Tracking by ICP alone") with skip_occluded on (an occluder passing in front must not pull).
  refine::IcpParams icp = tracking_icp();
  // Start each ICP from the constant-velocity prediction (the last frame-to-frame motion applied
  // once more, T_k = (T_{k-1} T_{k-2}^-1) T_{k-1}) instead of the last pose. Off by default: for
  // motion without inertia (the benchmarks' random walk, independent steps) the prediction adds
  // the last step to the next one's error; on for smooth motion (a conveyor, a hand-held camera).
  bool constant_velocity = false;
  // Score each pose by verification (verify.hpp: the model drawn at the pose against the measured
  // depth; pixels hidden by a nearer surface count neither way) rather than by the ICP's inlier
  // fraction, which counts hidden model points against the pose. On for tracking: an occluder
  // passing in front of a tracked object halves the inlier fraction of a correct pose, and the
  // detection that this triggers then finds a wrong pose that scores higher (a small object fitted
  // onto a larger distractor: bench/eval_track_clutter, docs/benchmarks.md). A point model (no mesh)
  // is scored by the inlier fraction either way.
  bool verify = true;
  // Verification's parameters for the tracking score; the defaults but for no diameter floor on
  // the tolerance (tolerance_diameter_fraction 0: 3 sigma of the noise, at least 4 mm). An ICP
  // pose is far closer than the 0.1 d that floor forgives, and with it a wrong pose lying flat on
  // a wall agreed everywhere (the 26 cm driller: 2.6 cm of tolerance, more than its thickness),
  // scoring 0.99.
  VerifyParams verification = tracking_verification();
  // A pose scoring below this (score_hypothesis: verification's score, or the ICP's inlier
  // fraction of the visible model points without verify) is doubted and the frame is detected
  // again; [0, 1].
  double min_score = 0.5;
  // A pose is doubted too when its score falls more than this fraction below the track's own
  // score (a running mean over its good frames); [0, 1]. An object's correct poses score alike from
  // frame to frame (0.77-0.88 by object on the Kinect frames), a pose slid onto an occluder or a
  // distractor lower (the ape 0.64 against its 0.87), but often above an absolute bar.
  double max_score_drop = 0.15;
  // With verify: the object counts as hidden when less than this fraction of the pixels it covers
  // at the tracked pose are unoccluded (verification's occluded pixels: a nearer surface there); a
  // hidden object is not detected again (the detection would find only other things) but keeps
  // its last good pose until it shows again; [0, 1].
  double hidden_visible_fraction = 0.3;
  // The fall-back detection (register_object, its own ranking); its best pose is then scored as the
  // tracked pose is (verify, verification), so that the two compare on one scale.
  RegisterParams detection;
  // The detection's scene (normals on the decimated frame); only prepared on a detection frame.
  SceneParams scene;
  // Throws InvalidArgument naming TrackParams, the field and its allowed range (and the nested
  // structs' own messages).
  void validate() const;
};

// One frame's outcome.
struct TrackStep {
  std::size_t frame = 0;  // 0 for the first step() after construction or reset()
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();  // the reported pose, metres
  double score = 0.0;        // its score_hypothesis score, [0, 1]
  bool redetected = false;   // the ICP's score was below the threshold (or it failed): the detection ran
  bool from_detection = false;  // the reported pose is the detection's (it scored above the ICP's)
  bool lost = false;         // even the best pose scores below the threshold; the track keeps its last good pose
  bool hidden = false;       // the object is hidden at the tracked pose (TrackParams::hidden_visible_fraction):
                             // lost, not detected again, the last good pose reported
  refine::IcpResult icp;     // the frame-to-frame ICP's report (started at the prediction)
  double icp_score = 0.0;    // the ICP pose's score (0 when the ICP failed), which decided the re-detection
  double threshold = 0.0;    // the bar of this frame: max(min_score, (1 - max_score_drop) x the track's score)
  double icp_ms = 0.0;       // deprojection, ICP and its score
  double detect_ms = 0.0;    // the detection's scene and search (0 without a re-detection)
  double total_ms = 0.0;
};

class Tracker {
 public:
  // `model`: the object (copied; a mesh model's ObjectModel must outlive the tracker, as for
  // register_object). `T_init`: the pose of the object in the first frame, camera frame, metres.
  // Throws InvalidArgument for a model without ICP points or PPF table, a T_init that is not a
  // finite rigid motion, or bad params.
  Tracker(RegistrationModel model, const Eigen::Isometry3d& T_init, const TrackParams& params = {});

  // The next frame: depth in raw units of camera.depth_scale, of the camera's size. Throws
  // InvalidArgument for an empty depth image, an invalid camera or one of another size.
  TrackStep step(const DepthImage& depth, const CameraIntrinsics& camera);

  // Start again from T_init (frame numbers from 0, no velocity). Throws as the constructor does.
  void reset(const Eigen::Isometry3d& T_init);

  const Eigen::Isometry3d& pose() const { return last_good_; }  // the last pose at or above the threshold
  bool lost() const { return lost_; }
  const TrackParams& params() const { return params_; }
  const RegistrationModel& model() const { return model_; }

 private:
  RegistrationModel model_;
  TrackParams params_;
  Eigen::Isometry3d last_good_;
  Eigen::Isometry3d previous_good_;  // the good pose before last_good_, for the velocity
  bool has_velocity_ = false;        // two consecutive good frames seen
  bool lost_ = false;
  double reference_score_ = 0.0;  // the track's score (0: no good frame yet)
  std::size_t frame_ = 0;
  RegistrationScene icp_scene_;  // the frame's organised cloud, its buffers reused frame after frame
  PoseVerifier verifier_;
};

}  // namespace pose6d::registration
