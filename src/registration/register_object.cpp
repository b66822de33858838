// Registration of one known object: point-pair-feature hypotheses refined by point-to-plane ICP and
// scored (register_object.hpp).
#include "pose6d/registration/register_object.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/geometry/decimation.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/model/surface_sampling.hpp"

namespace pose6d::registration {

void RegistrationModelParams::validate() const {
  ppf.validate();
  require_param(mesh_samples >= 100, "RegistrationModelParams.mesh_samples", ">= 100", mesh_samples);
}

void SceneParams::validate() const {
  require_param(normal_decimation >= 1 && normal_decimation <= 8, "SceneParams.normal_decimation", "in [1, 8]",
                normal_decimation);
  organised_normals.validate();
  cloud_normals.validate();
  planes.validate();
}

void RegisterParams::validate() const {
  require_param(std::isfinite(scene_sampling_factor) && scene_sampling_factor >= 1.0 && scene_sampling_factor <= 4.0,
                "RegisterParams.scene_sampling_factor", "in [1, 4]", scene_sampling_factor);
  match.validate();
  sift.validate();
  require_param(refine_hypotheses >= 1, "RegisterParams.refine_hypotheses", ">= 1", refine_hypotheses);
  icp.validate();
  require_param(instances >= 1, "RegisterParams.instances", ">= 1", instances);
  require_param(std::isfinite(min_score) && min_score >= 0.0 && min_score <= 1.0, "RegisterParams.min_score",
                "in [0, 1]", min_score);
  verification.validate();
  depth_check.validate();
  require_param(std::isfinite(free_space_power) && free_space_power >= 0.0, "RegisterParams.free_space_power",
                "finite and >= 0", free_space_power);
  require_param(std::isfinite(icp_power) && icp_power >= 0.0, "RegisterParams.icp_power", "finite and >= 0", icp_power);
  require_param(std::isfinite(votes_power) && votes_power >= 0.0, "RegisterParams.votes_power", "finite and >= 0",
                votes_power);
}

namespace {
std::string model_name(const model::ObjectModel& m) {
  return "model " + std::to_string(m.obj_id) + (m.name.empty() ? "" : " (" + m.name + ")");
}
// Leaves the dominant planes' points out of the PPF scene: clears them in scene.keep (filled with
// "all" first when there is no search region) and records the planes.
void leave_out_planes(const ScenePlaneParams& params, RegistrationScene& scene) {
  if (!params.enabled) return;
  const ScenePlanes found = find_scene_planes(scene.normals_cloud, params);
  scene.planes = found.planes;
  if (found.removed == 0) return;
  if (scene.keep.empty()) scene.keep.assign(scene.normals_cloud.size(), 1);
  for (std::size_t i = 0; i < found.on_plane.size(); ++i)
    if (found.on_plane[i]) scene.keep[i] = 0;
}
}  // namespace

RegistrationModel make_registration_model(const model::ObjectModel& model, const RegistrationModelParams& params) {
  params.validate();
  if (model.mesh.faces.empty()) {
    throw InvalidArgument(model_name(model) + ": has no faces, so no surface normals to register with; give its points "
                          "with estimated normals (make_registration_model with a point cloud)");
  }
  if (model.surface.empty() || !model.surface.has_normals()) {
    throw InvalidArgument(model_name(model) + ": has no surface samples with normals (ModelParams.surface_points is 0)");
  }
  const PointCloud dense = model::sample_surface(model.mesh, static_cast<std::size_t>(params.mesh_samples), params.seed);
  RegistrationModel out;
  out.obj_id = model.obj_id;
  out.diameter_m = model.diameter_m;
  out.icp_points = model.surface;
  out.ppf = std::make_shared<const PpfModel>(dense, model.diameter_m, params.ppf);
  out.object = &model;
  return out;
}

RegistrationModel make_registration_model(int obj_id, const PointCloud& points_with_normals, double diameter_m,
                                          const RegistrationModelParams& params) {
  params.validate();
  RegistrationModel out;
  out.obj_id = obj_id;
  out.diameter_m = diameter_m;
  out.ppf = std::make_shared<const PpfModel>(points_with_normals, diameter_m, params.ppf);
  out.icp_points = points_with_normals;
  return out;
}

RegistrationScene make_registration_scene(const DepthImage& depth, const CameraIntrinsics& camera,
                                          const LabelImage* region_mask, const SceneParams& params) {
  params.validate();
  if (depth.empty()) throw InvalidArgument("make_registration_scene: the depth image is empty");
  camera.validate();
  if (camera.width != depth.width || camera.height != depth.height) {
    throw InvalidArgument("make_registration_scene: the camera is " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height) + " but the depth image " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height));
  }
  if (region_mask && (region_mask->width != depth.width || region_mask->height != depth.height)) {
    throw InvalidArgument("make_registration_scene: the region mask is " + std::to_string(region_mask->width) + "x" +
                          std::to_string(region_mask->height) + ", not the depth image's size");
  }
  RegistrationScene scene;
  scene.camera = camera;
  scene.depth = depth;
  geometry::depth_to_cloud(depth, camera, {}, scene.cloud);
  const int step = params.normal_decimation;
  if (step == 1) {
    scene.normals_cloud = scene.cloud;
  } else {
    DepthImage small;
    CameraIntrinsics small_camera;
    geometry::decimate_depth(depth, camera, step, small, small_camera);
    geometry::depth_to_cloud(small, small_camera, {}, scene.normals_cloud);
  }
  geometry::estimate_normals_organised(scene.normals_cloud, params.organised_normals);
  if (region_mask) {
    const PointCloud& c = scene.normals_cloud;
    scene.keep.assign(c.size(), 0);
    for (std::uint32_t v = 0; v < c.height; ++v)
      for (std::uint32_t u = 0; u < c.width; ++u)
        scene.keep[v * c.width + u] = region_mask->at(static_cast<int>(u) * step, static_cast<int>(v) * step) != 0;
  }
  leave_out_planes(params.planes, scene);
  return scene;
}

const char* to_string(HypothesisSource source) {
  switch (source) {
    case HypothesisSource::ppf: return "ppf";
    case HypothesisSource::sift: return "sift";
    case HypothesisSource::both: return "both";
  }
  return "?";
}

HypothesisSource parse_hypothesis_source(const std::string& text, const std::string& what) {
  if (text == "ppf") return HypothesisSource::ppf;
  if (text == "sift") return HypothesisSource::sift;
  if (text == "both") return HypothesisSource::both;
  throw InvalidArgument(what + ": '" + text + "' is not one of ppf, sift, both");
}

void add_frame_sift(RegistrationScene& scene, const ColorImage& color, const SiftFrameParams& params) {
  if (!scene.camera || scene.depth.empty()) {
    throw InvalidArgument("add_frame_sift: the scene is a point cloud, not a depth frame: SIFT keypoints need a colour "
                          "image registered to a depth image to be lifted to 3D");
  }
  scene.sift = std::make_shared<const SiftFeatures>(sift_frame_features(color, scene.depth, *scene.camera, params));
}

RegistrationScene make_registration_scene(const PointCloud& cloud, const SceneParams& params) {
  params.validate();
  if (cloud.count_valid() == 0) throw InvalidArgument("make_registration_scene: the cloud has no valid point");
  RegistrationScene scene;
  scene.cloud = cloud;
  scene.tree = std::make_unique<geometry::KdTree>(scene.cloud);
  scene.normals_cloud = cloud;
  scene.normals_cloud.nx.clear();
  geometry::estimate_normals(scene.normals_cloud, *scene.tree, params.cloud_normals);
  leave_out_planes(params.planes, scene);
  return scene;
}

void score_hypothesis(const RegistrationModel& model, const RegistrationScene& scene, const RegisterParams& params,
                      PoseVerifier& verifier, ObjectPose& pose, double top_votes) {
  pose.verified = false;
  pose.depth_checked = false;
  if (!pose.icp.ok()) {
    pose.score = 0.0;
    return;
  }
  if (params.verify && model.object && scene.camera && !scene.depth.empty()) {
    pose.verification = verifier.verify(*scene.camera, scene.depth, *model.object, pose.T_cam_obj);
    pose.verified = true;
    pose.score = pose.verification.score;
    return;
  }
  double icp = pose.icp.inlier_fraction;
  if (params.score_residual && !params.icp.levels.empty()) {
    icp *= 1.0 - pose.icp.rms_m / params.icp.levels.back().max_distance_m;
  }
  icp = std::clamp(icp, 0.0, 1.0);
  if (!params.depth_score || !scene.camera || !scene.cloud.is_organised()) {
    pose.score = icp;
    return;
  }
  pose.depth = check_depth(model.icp_points, pose.T_cam_obj, scene, params.depth_check);
  pose.depth_checked = true;
  const std::size_t judged = pose.depth.judged();
  const double free = judged > 0 ? static_cast<double>(pose.depth.agree) / static_cast<double>(judged) : 0.0;
  const double votes = top_votes > 0.0 ? std::clamp(pose.votes / top_votes, 0.0, 1.0) : 1.0;
  pose.score = std::clamp(std::pow(free, params.free_space_power) * std::pow(icp, params.icp_power) *
                              std::pow(votes, params.votes_power),
                          0.0, 1.0);
}

std::vector<ObjectPose> register_object(const RegistrationModel& model, const RegistrationScene& scene,
                                        const RegisterParams& params, RegisterStats* stats) {
  params.validate();
  const bool use_ppf = params.hypotheses != HypothesisSource::sift;
  const bool use_sift = params.hypotheses != HypothesisSource::ppf;
  if (use_ppf && !model.ppf) {
    throw InvalidArgument("register_object: model " + std::to_string(model.obj_id) + " has no PPF table");
  }
  if (use_sift && !scene.sift) {
    throw InvalidArgument(std::string("register_object: hypotheses '") + to_string(params.hypotheses) +
                          "' need the frame's SIFT keypoints, and the scene has none: give the frame's colour image "
                          "(add_frame_sift), or use hypotheses 'ppf'");
  }
  RegisterStats local;
  Stopwatch watch;
  // The hypotheses to refine: the best PPF clusters, then every SIFT pose.
  struct Candidate {
    Eigen::Isometry3d T_cam_obj;
    double votes;
    HypothesisSource source;
  };
  std::vector<Candidate> candidates;
  double top_votes = 0.0;
  std::size_t count = 0;
  if (use_ppf) {
    const PpfScene ppf_scene = make_ppf_scene(
        scene.normals_cloud, params.scene_sampling_factor * model.ppf->params().sampling_rel * model.diameter_m,
        scene.keep.empty() ? nullptr : &scene.keep);
    local.scene_ms = watch.ms();
    watch.restart();
    const std::vector<PpfHypothesis> hypotheses = match_ppf(*model.ppf, ppf_scene, params.match, &local.match);
    local.match_ms = watch.ms();
    count = std::min(hypotheses.size(), static_cast<std::size_t>(params.refine_hypotheses));
    if (!hypotheses.empty()) top_votes = hypotheses.front().votes;
    for (std::size_t h = 0; h < count; ++h)
      candidates.push_back({hypotheses[h].T_cam_obj, hypotheses[h].votes, HypothesisSource::ppf});
  }
  if (use_sift && model.sift) {
    watch.restart();
    for (const SiftHypothesis& h : sift_hypotheses(*model.sift, *scene.sift, params.sift, &local.sift)) {
      candidates.push_back({h.T_cam_obj, static_cast<double>(h.inliers), HypothesisSource::sift});
      ++local.sift_hypotheses;
    }
    local.sift_ms = watch.ms();
  }
  watch.restart();

  std::vector<ObjectPose> refined;
  PoseVerifier verifier(params.verification);
  double verify_ms = 0.0;
  for (const Candidate& c : candidates) {
    ObjectPose pose;
    pose.votes = c.votes;
    pose.source = c.source;
    pose.icp = scene.camera ? refine::icp_projective(model.icp_points, scene.cloud, *scene.camera, c.T_cam_obj, params.icp)
                            : refine::icp_kdtree(model.icp_points, scene.cloud, *scene.tree, c.T_cam_obj, params.icp);
    if (!pose.icp.ok()) continue;
    pose.T_cam_obj = pose.icp.T;
    Stopwatch verify_watch;
    // A SIFT pose has no PPF votes: its vote term is left out (1).
    score_hypothesis(model, scene, params, verifier, pose, c.source == HypothesisSource::ppf ? top_votes : 0.0);
    verify_ms += verify_watch.ms();
    if (pose.score < params.min_score) continue;
    refined.push_back(std::move(pose));
  }
  local.hypotheses = count;
  // Best score first; equal scores keep the PPF order (stable).
  std::stable_sort(refined.begin(), refined.end(), [](const ObjectPose& a, const ObjectPose& b) { return a.score > b.score; });
  std::vector<ObjectPose> out;
  for (ObjectPose& p : refined) {
    if (out.size() >= static_cast<std::size_t>(params.instances)) break;
    const bool same = std::any_of(out.begin(), out.end(), [&](const ObjectPose& kept) {
      return (kept.T_cam_obj.translation() - p.T_cam_obj.translation()).norm() < 0.1 * model.diameter_m;
    });
    if (!same) out.push_back(std::move(p));
  }
  local.verify_ms = verify_ms;
  local.refine_ms = watch.ms() - verify_ms;
  if (stats) *stats = local;
  return out;
}

}  // namespace pose6d::registration
