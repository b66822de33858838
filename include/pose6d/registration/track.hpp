#pragma once
// Tracking a known object through a depth sequence: each frame refines the previous frame's pose by
// point-to-plane ICP alone (refine::icp_projective, [MixedDL]'s refinement), which costs a few
// milliseconds, and only when that pose's score drops below TrackParams::min_score (the object
// moved too far, was hidden or left the view) or the ICP fails does the frame run the full
// detection (register_object: point-pair features over the whole frame, then ICP), hundreds of
// milliseconds. The score is score_hypothesis's, the one the detection ranks by, so the two are
// compared on one scale.
//
//   Tracker tracker(model, T_init);            // T_init: the first frame's pose (a detection, a file)
//   for (each depth frame) {
//     const TrackStep s = tracker.step(depth, camera);   // s.T_cam_obj, s.score, s.redetected, ...
//   }
//
// While the object stays lost (no pose at or above min_score, e.g. fully hidden), each frame tries
// the ICP from the last good pose and then the detection again; the reported pose is the best one
// found, flagged `lost`, and the next frame still starts from the last good pose, so that an ICP
// that slid onto an occluder does not carry the track away with it.
#include <Eigen/Geometry>
#include <cstddef>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/registration/register_object.hpp"

namespace pose6d::registration {

struct TrackParams {
  // The frame-to-frame ICP: the refine stage's defaults (three levels, 4 cm to 1 cm) reach poses
  // 2 cm and 20 degrees off, past the 2 cm and 5 degrees a frame (docs/benchmarks.md,
  // "Tracking by ICP alone").
  refine::IcpParams icp;
  // Start each ICP from the constant-velocity prediction (the last frame-to-frame motion applied
  // once more, T_k = (T_{k-1} T_{k-2}^-1) T_{k-1}) instead of the last pose. Off by default: for
  // motion without inertia (the benchmark's random walk) the prediction doubles the start's error
  // on average; on for smooth motion (a conveyor, a hand-held camera).
  bool constant_velocity = false;
  // An ICP pose scoring below this (score_hypothesis: the ICP's inlier fraction of the visible
  // model points, or verification's score with detection.verify) is doubted and the frame is
  // detected again; [0, 1]. 0.5: an unoccluded correct pose scores 0.8-1 on the Kinect frames, one
  // that slid off half its points or lies half under an occluder scores below.
  double min_score = 0.5;
  // The fall-back detection (register_object) and the score (its verify and verification).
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
  bool redetected = false;   // the ICP's score was below min_score (or it failed): the detection ran
  bool from_detection = false;  // the reported pose is the detection's (it scored above the ICP's)
  bool lost = false;         // even the best pose scores below min_score; the track keeps its last good pose
  refine::IcpResult icp;     // the frame-to-frame ICP's report (started at the prediction)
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

  const Eigen::Isometry3d& pose() const { return last_good_; }  // the last pose at or above min_score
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
  std::size_t frame_ = 0;
  RegistrationScene icp_scene_;  // the frame's organised cloud, its buffers reused frame after frame
  PoseVerifier verifier_;
};

}  // namespace pose6d::registration
