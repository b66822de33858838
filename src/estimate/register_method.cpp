#include "pose6d/estimate/register_method.hpp"

#include <algorithm>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/registration/register_frame.hpp"

namespace pose6d::estimate {

namespace {
const std::string kName = "register";
}

void RegisterMethodParams::validate() const {
  model.validate();
  scene.validate();
  search.validate();
  sift_model.validate();
  sift_frame.validate();
}

MethodInfo register_method() {
  MethodInfo m;
  m.name = kName;
  m.summary = "known objects by their models (point-pair features and/or SIFT on the colour + point-to-plane ICP), any orientation";
  m.needs_models = true;
  m.uses_color = true;  // read when hypotheses is sift or both (RegisterEstimator::reads_color)
  const registration::SiftModelParams dsift;
  const registration::RegistrationModelParams dm;
  const registration::RegisterParams ds;
  const registration::SceneParams dscene;
  m.params = {
      {"sampling", "point-pair sampling voxel, a fraction of each model's diameter", std::to_string(dm.ppf.sampling_rel), {}},
      {"distance_step", "pair distance quantisation, a fraction of the diameter", std::to_string(dm.ppf.distance_step_rel), {}},
      {"angle_step", "pair angle quantisation, degrees", std::to_string(dm.ppf.angle_step_deg), {}},
      {"reference_step", "every N-th sampled scene point is a reference point", std::to_string(ds.match.reference_step), {}},
      {"reference_voxel", "> 0: one reference point per grid cell of this fraction of the diameter instead of every N-th (0-1)",
       std::to_string(ds.match.reference_voxel_rel), {}},
      {"peaks", "poses each reference point's votes give the pose clustering (1-8: its maximum, then further peaks)",
       std::to_string(ds.match.peaks_per_reference), {}},
      {"peak_fraction", "a further peak's votes over the reference's maximum at least (0-1]",
       std::to_string(ds.match.peak_fraction), {}},
      {"neighbour_margin", "also vote the neighbouring feature bin within this fraction of a bin of its edge (0-0.5)",
       std::to_string(ds.match.neighbour_margin), {}},
      {"planes", "leave the frame's dominant planes (table, floor, walls) out of the point-pair search; ICP still fits them",
       dscene.planes.enabled ? "on" : "off", {"on", "off"}},
      {"refine_hypotheses", "best point-pair hypotheses refined by ICP per object", std::to_string(ds.refine_hypotheses), {}},
      {"instances", "poses reported per object at most", std::to_string(ds.instances), {}},
      {"min_score", "poses scoring below this (0-1) are not reported", std::to_string(ds.min_score), {}},
      {"verify", "score each pose by rendering the model against the depth (off: the model's points checked against the depth, times the ICP fit and the votes)",
       ds.verify ? "on" : "off", {"on", "off"}},
      {"hypotheses",
       "where the pose hypotheses come from: ppf (point-pair features on the depth), sift (SIFT keypoints of the colour "
       "image lifted to 3D with the depth, matched to the textured models' keypoints from rendered views, RANSAC), or both",
       registration::to_string(ds.hypotheses), {"ppf", "sift", "both"}},
      {"sift_views", "views of each textured model rendered for its SIFT keypoints (cached beside the tables)",
       std::to_string(dsift.views), {}},
      {"sift_ratio", "SIFT matches pass Lowe's ratio test below this (0-1]", std::to_string(ds.sift.ratio), {}},
      {"objects", "comma-separated object ids to search (default: every model)", "", {}},
      {"threads", "threads for the voting (the answer is the same for any count)", "1", {}},
      {"cache", "folder of the model tables' disk cache (versioned, checksummed; stale files are rebuilt); '' = none",
       "", {}},
  };
  m.make = [](const ParamValues& values, std::shared_ptr<const model::ModelDatabase> models) -> std::unique_ptr<Estimator> {
    return std::make_unique<RegisterEstimator>(std::move(models), register_params(values));
  };
  return m;
}

RegisterMethodParams register_params(const ParamValues& values) {
  RegisterMethodParams p;
  const auto get = [&](const char* name) -> const std::string* {
    const auto it = values.find(name);
    return it == values.end() || it->second.empty() ? nullptr : &it->second;
  };
  const auto integer = [&](const char* name, int& out) {
    if (const std::string* v = get(name)) out = static_cast<int>(parse_integer_param(kName, name, *v));
  };
  const auto real = [&](const char* name, double& out) {
    if (const std::string* v = get(name)) out = parse_double_param(kName, name, *v);
  };
  real("sampling", p.model.ppf.sampling_rel);
  real("distance_step", p.model.ppf.distance_step_rel);
  real("angle_step", p.model.ppf.angle_step_deg);
  integer("reference_step", p.search.match.reference_step);
  real("reference_voxel", p.search.match.reference_voxel_rel);
  integer("peaks", p.search.match.peaks_per_reference);
  real("peak_fraction", p.search.match.peak_fraction);
  real("neighbour_margin", p.search.match.neighbour_margin);
  if (const std::string* v = get("planes")) p.scene.planes.enabled = parse_bool_param(kName, "planes", *v);
  integer("refine_hypotheses", p.search.refine_hypotheses);
  integer("instances", p.search.instances);
  real("min_score", p.search.min_score);
  if (const std::string* v = get("verify")) p.search.verify = parse_bool_param(kName, "verify", *v);
  if (const std::string* v = get("hypotheses")) p.search.hypotheses = registration::parse_hypothesis_source(*v, kName + ": hypotheses");
  integer("sift_views", p.sift_model.views);
  real("sift_ratio", p.search.sift.ratio);
  integer("threads", p.search.match.threads);
  if (const std::string* v = get("cache")) p.cache.dir = *v;
  if (const std::string* v = get("objects")) {
    for (double id : parse_numbers_param(kName, "objects", *v, 0)) {
      if (id < 1 || id != static_cast<double>(static_cast<int>(id))) {
        throw InvalidArgument(kName + ": objects must list object ids >= 1, got '" + *v + "'");
      }
      p.objects.insert(static_cast<int>(id));
    }
  }
  try {
    p.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(kName + ": " + e.what());
  }
  return p;
}

RegisterEstimator::RegisterEstimator(std::shared_ptr<const model::ModelDatabase> models, const RegisterMethodParams& params)
    : models_(std::move(models)), params_(params) {
  params.validate();
  if (!models_ || models_->empty()) throw InvalidArgument(kName + ": needs a model database with at least one model");
  const bool sift = params.search.hypotheses != registration::HypothesisSource::ppf;
  registration::PreparedModels prepared = registration::prepare_models(*models_, params.objects, params.model, params.cache,
                                                                       sift ? &params.sift_model : nullptr);
  registration_models_ = std::move(prepared.models);
  model_reports_ = std::move(prepared.reports);
  sift_reports_ = std::move(prepared.sift_reports);
}

const std::string& RegisterEstimator::name() const { return kName; }

std::vector<std::string> RegisterEstimator::warnings() const {
  std::vector<std::string> out;
  for (const registration::CachedModelReport& c : model_reports_)
    if (!c.warning.empty()) out.push_back(c.warning);
  for (const registration::CachedModelReport& c : sift_reports_)
    if (!c.warning.empty()) out.push_back(c.warning);
  return out;
}

bool RegisterEstimator::reads_color() const { return params_.search.hypotheses != registration::HypothesisSource::ppf; }

EstimateResult RegisterEstimator::estimate(const Frame& frame) {
  frame.validate();
  EstimateResult result;
  Stopwatch total;
  Stopwatch watch;
  registration::RegistrationScene scene;
  if (frame.has_depth()) {
    std::optional<LabelImage> mask;
    if (!frame.region.empty()) {
      mask = LabelImage(frame.width(), frame.height());
      for (int v = 0; v < frame.height(); ++v)
        for (int u = 0; u < frame.width(); ++u) mask->at(u, v) = frame.region.contains(u, v) ? 1 : 0;
    }
    CameraIntrinsics camera = frame.camera;
    if (camera.width == 0) camera.width = frame.depth.width;
    if (camera.height == 0) camera.height = frame.depth.height;
    scene = registration::make_registration_scene(frame.depth, camera, mask ? &*mask : nullptr, params_.scene);
    if (params_.search.hypotheses != registration::HypothesisSource::ppf) {
      if (!frame.color) {
        throw InvalidArgument(kName + ": hypotheses '" + registration::to_string(params_.search.hypotheses) + "' need the "
                              "frame's colour image, and frame '" + frame.name + "' has none (use hypotheses ppf)");
      }
      registration::add_frame_sift(scene, *frame.color, params_.sift_frame);
    }
  } else {
    if (params_.search.hypotheses != registration::HypothesisSource::ppf) {
      throw InvalidArgument(kName + ": hypotheses '" + registration::to_string(params_.search.hypotheses) +
                            "' need a depth frame with its colour image; frame '" + frame.name + "' is a point cloud");
    }
    if (frame.cloud.count_valid() == 0) {
      result.reason = segment::Reason::too_few_points;
      result.message = "the frame's cloud has no valid point";
      return result;
    }
    scene = registration::make_registration_scene(frame.cloud, params_.scene);
  }
  result.timings.stages.emplace_back("scene", watch.ms());

  for (const registration::RegistrationModel& rm : registration_models_) {
    watch.restart();
    const std::vector<registration::ObjectPose> poses = registration::register_object(rm, scene, params_.search);
    const model::ObjectModel& m = models_->at(rm.obj_id);
    for (const registration::ObjectPose& pose : poses) {
      Detection d;
      d.obj_id = rm.obj_id;
      d.T_cam_obj = pose.T_cam_obj;
      if (frame.T_world_cam) d.T_world_obj = *frame.T_world_cam * pose.T_cam_obj;
      d.score = pose.score;
      d.extents_m = m.bbox_size;
      d.point_count = pose.icp.pairs;
      if (pose.icp.has_covariance) d.covariance = pose.icp.covariance;
      result.detections.push_back(std::move(d));
    }
    result.timings.stages.emplace_back("obj_" + std::to_string(rm.obj_id), watch.ms());
  }
  std::stable_sort(result.detections.begin(), result.detections.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  if (result.detections.empty()) {
    result.reason = segment::Reason::nothing_found;
    result.message = "no model's hypothesis refined (ICP found too few pairs)";
  }
  result.timings.total_ms = total.ms();
  return result;
}

}  // namespace pose6d::estimate
