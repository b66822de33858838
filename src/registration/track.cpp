// Tracking by frame-to-frame ICP with a fall-back to detection (track.hpp).
#include "pose6d/registration/track.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/geometry/depth_projection.hpp"

namespace pose6d::registration {

refine::IcpParams tracking_icp() {
  refine::IcpParams p;
  p.skip_occluded = true;
  return p;
}

VerifyParams tracking_verification() {
  VerifyParams p;
  p.tolerance_diameter_fraction = 0.0;
  return p;
}

void TrackParams::validate() const {
  icp.validate();
  verification.validate();
  require_param(std::isfinite(min_score) && min_score >= 0.0 && min_score <= 1.0, "TrackParams.min_score",
                "in [0, 1]", min_score);
  require_param(std::isfinite(max_score_drop) && max_score_drop >= 0.0 && max_score_drop <= 1.0,
                "TrackParams.max_score_drop", "in [0, 1]", max_score_drop);
  require_param(std::isfinite(hidden_visible_fraction) && hidden_visible_fraction >= 0.0 &&
                    hidden_visible_fraction <= 1.0,
                "TrackParams.hidden_visible_fraction", "in [0, 1]", hidden_visible_fraction);
  detection.validate();
  scene.validate();
}

namespace {

void check_initial_pose(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite() || !is_rotation(T.linear(), 1e-6)) {
    throw InvalidArgument("Tracker: the initial pose T_init must be rigid (a rotation and a finite translation)");
  }
}

}  // namespace

Tracker::Tracker(RegistrationModel model, const Eigen::Isometry3d& T_init, const TrackParams& params)
    : model_(std::move(model)), params_(params), verifier_(params.verification) {
  params_.validate();
  if (model_.icp_points.empty() || !model_.icp_points.has_normals()) {
    throw InvalidArgument("Tracker: model " + std::to_string(model_.obj_id) + " has no ICP points with normals");
  }
  if (!model_.ppf) {
    throw InvalidArgument("Tracker: model " + std::to_string(model_.obj_id) +
                          " has no PPF table, so a lost track could not be detected again");
  }
  reset(T_init);
}

void Tracker::reset(const Eigen::Isometry3d& T_init) {
  check_initial_pose(T_init);
  last_good_ = T_init;
  previous_good_ = T_init;
  has_velocity_ = false;
  lost_ = false;
  reference_score_ = 0.0;
  frame_ = 0;
}

TrackStep Tracker::step(const DepthImage& depth, const CameraIntrinsics& camera) {
  Stopwatch total;
  if (depth.empty()) throw InvalidArgument("Tracker::step: the depth image is empty");
  camera.validate();
  if (camera.width != depth.width || camera.height != depth.height) {
    throw InvalidArgument("Tracker::step: the camera is " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height) + " but the depth image " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height));
  }
  TrackStep out;
  out.frame = frame_++;

  // 1. ICP from the prediction on the frame's organised cloud (no normals: ICP uses the model's).
  const Eigen::Isometry3d start =
      params_.constant_velocity && has_velocity_ ? Eigen::Isometry3d(last_good_ * previous_good_.inverse() * last_good_)
                                                 : last_good_;
  RegisterParams score_params = params_.detection;
  score_params.verify = params_.verify;
  score_params.verification = params_.verification;
  // The track's thresholds (min_score, max_score_drop) were measured on the ICP score; a tracked
  // pose has no votes for the depth score's vote term.
  score_params.depth_score = false;
  const bool verifies = params_.verify && model_.object != nullptr;
  icp_scene_.camera = camera;
  geometry::depth_to_cloud(depth, camera, {}, icp_scene_.cloud);
  if (verifies) icp_scene_.depth = depth;  // verification compares with the depth; the inlier fraction needs none
  ObjectPose tracked;
  tracked.icp = refine::icp_projective(model_.icp_points, icp_scene_.cloud, camera, start, params_.icp);
  tracked.T_cam_obj = tracked.icp.ok() ? tracked.icp.T : start;
  score_hypothesis(model_, icp_scene_, score_params, verifier_, tracked);
  out.icp = tracked.icp;
  out.icp_score = tracked.score;

  // 2. Hidden? Verification's occluded pixels at the tracked pose (verified already unless the ICP
  // failed, which a wholly hidden object makes it do: too few pairs).
  if (verifies) {
    const VerifyResult v = tracked.verified ? tracked.verification
                                            : verifier_.verify(camera, depth, *model_.object, tracked.T_cam_obj);
    out.hidden = v.drawn_pixels > 0 &&
                 v.drawn_pixels - v.occluded_pixels < params_.hidden_visible_fraction * v.drawn_pixels;
  }
  out.icp_ms = total.ms();

  // The bar a pose must pass: min_score, or a drop of more than max_score_drop below the track's
  // own recent score.
  out.threshold = std::max(params_.min_score,
                           reference_score_ > 0.0 ? (1.0 - params_.max_score_drop) * reference_score_ : 0.0);
  ObjectPose best = std::move(tracked);
  // 3. A doubtful pose of a visible object: detect the object in the whole frame; its best pose
  // scored as the tracked pose is; keep whichever scores higher.
  if (!out.hidden && (!best.icp.ok() || best.score < out.threshold)) {
    Stopwatch detect;
    out.redetected = true;
    const RegistrationScene scene = make_registration_scene(depth, camera, nullptr, params_.scene);
    std::vector<ObjectPose> found = register_object(model_, scene, params_.detection);
    if (!found.empty()) {
      ObjectPose& candidate = found.front();
      score_hypothesis(model_, scene, score_params, verifier_, candidate);
      if (candidate.score > best.score) {
        best = std::move(candidate);
        out.from_detection = true;
      }
    }
    out.detect_ms = detect.ms();
  }

  if (out.hidden) {
    out.T_cam_obj = last_good_;
    out.score = best.score;
    out.lost = true;
    lost_ = true;
    out.total_ms = total.ms();
    return out;
  }
  out.T_cam_obj = best.T_cam_obj;
  out.score = best.score;
  out.lost = !best.icp.ok() || best.score < out.threshold;
  if (!out.lost) {
    // The track's score: a running mean over its good frames (weight 0.2 on the newest: about the
    // last five), so that a slow change of the view moves it and one wrong frame does not.
    reference_score_ = reference_score_ > 0.0 ? 0.8 * reference_score_ + 0.2 * best.score : best.score;
    // Velocity only from two consecutive good frames.
    has_velocity_ = !lost_;
    previous_good_ = last_good_;
    last_good_ = best.T_cam_obj;
  }
  lost_ = out.lost;
  out.total_ms = total.ms();
  return out;
}

}  // namespace pose6d::registration
