#include "pose6d/learn/pointnet_method.hpp"

#include <torch/torch.h>

#include <chrono>
#include <filesystem>

#include "pose6d/core/error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/learn/model_folder.hpp"
#include "pose6d/learn/object_points.hpp"
#include "pose6d/learn/pose_metrics.hpp"
#include "pose6d/learn/refine_pose.hpp"
#include "pose6d/synth/scene_layout.hpp"

namespace pose6d::learn {
namespace fs = std::filesystem;

namespace {
constexpr const char* kName = "pointnet";
}  // namespace

std::string default_model_dir() { return POSE6D_DEFAULT_MODEL_DIR; }

PointNetModel PointNetModel::load(const std::string& dir) {
  if (!fs::is_directory(dir)) {
    throw IoError(dir, "not a model folder (a `pose6d train --task all` folder with classify/, translation/, "
                       "rotation/ and sign/)");
  }
  const auto sub = [&dir](const char* name) {
    const fs::path p = fs::path(dir) / name;
    if (!fs::is_directory(p)) throw IoError(dir, std::string("model folder: missing ") + name + "/");
    return p.string();
  };
  PointNetModel m{PointNetClassifier::load(sub("classify")), PointNetRegressor::load(sub("translation")),
                  PointNetRegressor::load(sub("rotation")), PointNetRegressor::load(sub("sign"))};
  const std::pair<const char*, const PointNetRegressor*> pose[] = {
      {"translation", &m.translation}, {"rotation", &m.rotation}, {"sign", &m.sign}};
  for (const auto& [name, net] : pose) {
    if (net->config().points != m.points() || net->config().classes != m.classifier.config().classes) {
      throw FormatError((fs::path(dir) / name / kModelInfoFile).string(),
                        "takes " + std::to_string(net->config().points) + " points and " +
                            std::to_string(net->config().classes) + " classes, but classify/ takes " +
                            std::to_string(m.points()) + " and " + std::to_string(m.classifier.config().classes));
    }
  }
  return m;
}

void classify_detections(const PointNetModel& model, const estimate::Frame& frame,
                         const geometry::DeprojectParams& depth, bool set_pose, std::uint64_t seed,
                         estimate::EstimateResult& result, const PoseRefineParams* refine) {
  const auto start = std::chrono::steady_clock::now();
  double icp_ms = 0.0;
  // Detection::pixels index the full-resolution frame (organised) or the cloud.
  const PointCloud cloud = frame.has_depth() ? geometry::depth_to_cloud(frame.depth, frame.camera, depth) : frame.cloud;
  std::vector<ObjectPoints> objects;
  std::vector<std::size_t> which;  // objects[i] is result.detections[which[i]]
  for (std::size_t k = 0; k < result.detections.size(); ++k) {
    estimate::Detection& d = result.detections[k];
    for (std::uint32_t i : d.pixels) {
      if (i >= cloud.size()) {
        throw InvalidArgument(std::string(kName) + ": object " + std::to_string(k + 1) + " has point " +
                              std::to_string(i) + ", but " + frame.name + " has " + std::to_string(cloud.size()));
      }
    }
    ObjectPointsResult p = object_points(cloud, d.pixels, model.points(), seed);
    if (!p.ok()) {
      d.class_note = "object " + std::to_string(k + 1) + " not classified: " + p.message;
      continue;
    }
    objects.push_back(std::move(p.points));
    which.push_back(k);
  }
  if (!objects.empty()) {
    const std::vector<ClassPrediction> classes = model.classifier.classify(objects);
    const std::vector<std::string> names = primitive_class_names();
    std::vector<int> labels;
    for (const ClassPrediction& c : classes) labels.push_back(c.label);
    std::vector<PoseOutput> t, r, s;
    if (set_pose) {
      t = model.translation.predict(objects, labels);
      r = model.rotation.predict(objects, labels);
      if (model.rotation.config().rotation_head == RotationHead::euler) s = model.sign.predict(objects, labels);
    }
    // The networks learnt Table C.2's angles in the frame of a camera looking straight down
    // (primitive_samples.hpp, "top view"): R_cam_obj = R_world_cam^T R(phi, theta, psi).
    const Eigen::Matrix3d R_cam_world = synth::single_top_view_world_from_camera().linear().transpose();
    std::optional<Eigen::Isometry3d> T_world_cam = frame.T_world_cam;
    if (!T_world_cam && result.world_frame) T_world_cam = result.world_frame->T_world_cam;
    for (std::size_t i = 0; i < objects.size(); ++i) {
      estimate::Detection& d = result.detections[which[i]];
      const auto label = static_cast<std::size_t>(classes[i].label);
      d.class_name = label < names.size() ? names[label] : "class" + std::to_string(label);
      d.class_probability = classes[i].probability;
      if (!set_pose) continue;
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      // The 6D head gives the whole rotation, psi's sign included: the sign network is not used for it.
      const Eigen::Matrix3d R_world_obj = model.rotation.config().rotation_head == RotationHead::six_d
                                              ? r[i].rotation
                                              : rotation_from_outputs(r[i].euler_rad, s[i].psi_positive >= 0.5);
      T.linear() = R_cam_world * R_world_obj;
      T.translation() = t[i].translation_m;
      if (refine != nullptr) {
        // The networks' pose and its psi-flipped twin as starts, fitted to all of the object's
        // points (refine_pose.hpp); an object it cannot refine keeps the networks' pose.
        const auto icp_start = std::chrono::steady_clock::now();
        PointCloud observed;
        observed.resize(d.pixels.size());
        for (std::size_t k = 0; k < d.pixels.size(); ++k) {
          observed.x[k] = cloud.x[d.pixels[k]];
          observed.y[k] = cloud.y[d.pixels[k]];
          observed.z[k] = cloud.z[d.pixels[k]];
        }
        try {
          const RefinedPose refined = refine_primitive_pose(
              observed, classes[i].label, pointnet_starts(T, R_cam_world, primitive_psi_sign_defined(classes[i].label)),
              *refine);
          T = refined.T_cam_obj;
        } catch (const InvalidArgument& e) {
          d.class_note = "object " + std::to_string(which[i] + 1) + ": the networks' pose, not refined: " + e.what();
        }
        icp_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - icp_start).count();
      }
      d.T_cam_obj = T;
      if (T_world_cam) d.T_world_obj = *T_world_cam * T;
    }
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  result.timings.stages.emplace_back(kName, ms - icp_ms);
  if (refine != nullptr && set_pose) result.timings.stages.emplace_back("pointnet_icp", icp_ms);
  result.timings.total_ms += ms;
}

void PointNetParams::validate() const {
  if (model_dir.empty()) throw InvalidArgument("PointNetParams.model_dir must name a model folder, got ''");
  locate.validate();
  if (icp) refine.validate();
}

PointNetEstimator::PointNetEstimator(const PointNetParams& params)
    : params_(params), locate_((params.validate(), params.locate)), model_(PointNetModel::load(params.model_dir)) {}

const std::string& PointNetEstimator::name() const {
  static const std::string n = kName;
  return n;
}

estimate::EstimateResult PointNetEstimator::estimate(const estimate::Frame& frame) {
  estimate::EstimateResult result = locate_.estimate(frame);
  if (!result.ok()) return result;
  torch::set_num_threads(params_.locate.threads);
  classify_detections(model_, frame, params_.locate.depth, true, params_.locate.segment.seed, result,
                      params_.icp ? &params_.refine : nullptr);
  return result;
}

estimate::MethodInfo pointnet_method() {
  estimate::MethodInfo m = estimate::locate_method();
  m.name = kName;
  m.summary = "the plane locator's objects through [PointNetGrasp]'s PointNet classifier and pose networks "
              "(class, probability, pose; the learn stage)";
  m.needs_models = false;
  m.params.insert(m.params.begin(), {"model", "the model folder (pose6d train --task all)", default_model_dir(), {}});
  m.params.insert(m.params.begin() + 1, {"icp", "refine the networks' pose by ICP against the object's points (on, off)",
                                         "on", {"on", "off"}});
  m.make = [](const estimate::ParamValues& values, std::shared_ptr<const model::ModelDatabase>) {
    PointNetParams p;
    estimate::ParamValues rest = values;
    if (const auto it = rest.find("model"); it != rest.end()) {
      p.model_dir = it->second;
      rest.erase(it);
    }
    if (const auto it = rest.find("icp"); it != rest.end()) {
      if (it->second != "on" && it->second != "off") {
        throw InvalidArgument("pointnet: icp must be on or off, got '" + it->second + "'");
      }
      p.icp = it->second == "on";
      rest.erase(it);
    }
    p.locate = estimate::locate_params(rest);
    return std::unique_ptr<estimate::Estimator>(std::make_unique<PointNetEstimator>(p));
  };
  return m;
}

void register_pointnet_method() {
  for (const estimate::MethodInfo& m : estimate::methods()) {
    if (m.name == kName) return;
  }
  estimate::add_method(pointnet_method());
}

}  // namespace pose6d::learn
