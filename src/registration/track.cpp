// Tracking by frame-to-frame ICP with a fall-back to detection (track.hpp).
#include "pose6d/registration/track.hpp"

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

void TrackParams::validate() const {
  icp.validate();
  require_param(std::isfinite(min_score) && min_score >= 0.0 && min_score <= 1.0, "TrackParams.min_score",
                "in [0, 1]", min_score);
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
    : model_(std::move(model)), params_(params), verifier_(params.detection.verification) {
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
  icp_scene_.camera = camera;
  geometry::depth_to_cloud(depth, camera, {}, icp_scene_.cloud);
  // Verification compares with the depth; the inlier-fraction score needs none, so no copy then.
  if (params_.detection.verify && model_.object) icp_scene_.depth = depth;
  ObjectPose tracked;
  tracked.icp = refine::icp_projective(model_.icp_points, icp_scene_.cloud, camera, start, params_.icp);
  tracked.T_cam_obj = tracked.icp.ok() ? tracked.icp.T : start;
  score_hypothesis(model_, icp_scene_, params_.detection, verifier_, tracked);
  out.icp = tracked.icp;
  out.icp_ms = total.ms();

  ObjectPose best = std::move(tracked);
  // 2. A doubtful pose: detect the object in the whole frame; keep whichever pose scores higher.
  if (!best.icp.ok() || best.score < params_.min_score) {
    Stopwatch detect;
    out.redetected = true;
    const RegistrationScene scene = make_registration_scene(depth, camera, nullptr, params_.scene);
    std::vector<ObjectPose> found = register_object(model_, scene, params_.detection);
    if (!found.empty() && found.front().score > best.score) {
      best = std::move(found.front());
      out.from_detection = true;
    }
    out.detect_ms = detect.ms();
  }

  out.T_cam_obj = best.T_cam_obj;
  out.score = best.score;
  out.lost = !best.icp.ok() || best.score < params_.min_score;
  if (!out.lost) {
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
