// SIFT keypoints lifted to 3D on both sides, matched by descriptor and turned into poses by RANSAC
// (sift.hpp; [MixedDL]'s RGB registration). The only file of the stage that includes OpenCV.
#include "pose6d/registration/sift.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <tuple>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/synth/renderer.hpp"

namespace pose6d::registration {

void SiftParams::validate() const {
  require_param(max_keypoints >= 0 && max_keypoints <= 100000, "SiftParams.max_keypoints", "in [0, 100000]", max_keypoints);
  require_param(std::isfinite(contrast_threshold) && contrast_threshold > 0.0 && contrast_threshold < 1.0,
                "SiftParams.contrast_threshold", "in (0, 1)", contrast_threshold);
  require_param(std::isfinite(edge_threshold) && edge_threshold > 1.0, "SiftParams.edge_threshold", "finite and > 1",
                edge_threshold);
}

void SiftLiftParams::validate() const {
  require_param(edge_radius_px >= 0 && edge_radius_px <= 10, "SiftLiftParams.edge_radius_px", "in [0, 10]", edge_radius_px);
  require_param(std::isfinite(max_depth_step_m) && max_depth_step_m > 0.0, "SiftLiftParams.max_depth_step_m",
                "finite and > 0", max_depth_step_m);
}

void SiftModelParams::validate() const {
  require_param(views >= 1 && views <= 500, "SiftModelParams.views", "in [1, 500]", views);
  require_param(std::isfinite(distance_m) && distance_m > 0.0, "SiftModelParams.distance_m", "finite and > 0", distance_m);
  require_param(width >= 16 && width <= 4096, "SiftModelParams.width", "in [16, 4096]", width);
  require_param(height >= 16 && height <= 4096, "SiftModelParams.height", "in [16, 4096]", height);
  require_param(std::isfinite(focal_px) && focal_px > 0.0, "SiftModelParams.focal_px", "finite and > 0", focal_px);
  require_param(ambient >= 0.0 && ambient <= 1.0, "SiftModelParams.ambient", "in [0, 1]", ambient);
  sift.validate();
  lift.validate();
}

void SiftFrameParams::validate() const {
  sift.validate();
  lift.validate();
}

void SiftMatchParams::validate() const {
  require_param(std::isfinite(ratio) && ratio > 0.0 && ratio <= 1.0, "SiftMatchParams.ratio", "in (0, 1]", ratio);
  require_param(max_hypotheses >= 1 && max_hypotheses <= 20, "SiftMatchParams.max_hypotheses", "in [1, 20]",
                max_hypotheses);
  require_param(min_inliers >= 3, "SiftMatchParams.min_inliers", ">= 3", min_inliers);
  ransac.validate();
}

namespace {

// Keypoints and descriptors of one grey image, in a fixed order: OpenCV gathers the scale-space
// extrema from its worker threads in the order they finish, so the order (and with it RANSAC's
// samples) would change from run to run; sorted by position, scale and angle it does not.
void sift_detect(const cv::Mat& grey, const cv::Mat& mask, const SiftParams& params, std::vector<cv::KeyPoint>& keypoints,
                 cv::Mat& descriptors) {
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(params.max_keypoints, 3, params.contrast_threshold, params.edge_threshold);
  std::vector<cv::KeyPoint> found;
  cv::Mat desc;
  sift->detectAndCompute(grey, mask, found, desc);
  std::vector<int> order(found.size());
  std::iota(order.begin(), order.end(), 0);
  const auto key = [&](int i) {
    const cv::KeyPoint& k = found[static_cast<std::size_t>(i)];
    return std::make_tuple(k.pt.y, k.pt.x, k.octave, k.size, k.angle, k.response);
  };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  keypoints.clear();
  descriptors.create(static_cast<int>(found.size()), kSiftDescriptorLength, CV_32F);
  for (std::size_t r = 0; r < order.size(); ++r) {
    keypoints.push_back(found[static_cast<std::size_t>(order[r])]);
    desc.row(order[r]).copyTo(descriptors.row(static_cast<int>(r)));
  }
}

// The depth (metres) at the keypoint's nearest pixel when that pixel and its neighbourhood are all
// measured and within the step of it (SiftLiftParams); 0 otherwise. `depth_at(u, v)` gives metres,
// 0 for none.
template <class DepthAt>
double sift_lift_depth(const cv::KeyPoint& k, int width, int height, const SiftLiftParams& params, DepthAt depth_at,
                       int& u_out, int& v_out) {
  const int u = static_cast<int>(std::lround(k.pt.x)), v = static_cast<int>(std::lround(k.pt.y));
  const int r = params.edge_radius_px;
  if (u - r < 0 || v - r < 0 || u + r >= width || v + r >= height) return 0.0;
  const double z = depth_at(u, v);
  if (!(z > 0.0)) return 0.0;
  for (int dv = -r; dv <= r; ++dv)
    for (int du = -r; du <= r; ++du) {
      const double zn = depth_at(u + du, v + dv);
      if (!(zn > 0.0) || std::abs(zn - z) > params.max_depth_step_m) return 0.0;
    }
  u_out = u, v_out = v;
  return z;
}

void sift_append_descriptor(const cv::Mat& descriptors, int row, std::vector<float>& out) {
  const float* d = descriptors.ptr<float>(row);
  out.insert(out.end(), d, d + kSiftDescriptorLength);
}

std::string sift_model_name(const model::ObjectModel& m) {
  return "model " + std::to_string(m.obj_id) + (m.name.empty() ? "" : " (" + m.name + ")");
}

}  // namespace

Eigen::Isometry3d sift_view_pose(int k, int n, double distance_m) {
  if (n < 1 || k < 0 || k >= n) {
    throw InvalidArgument("sift_view_pose: view " + std::to_string(k) + " of " + std::to_string(n) + " (k in [0, n))");
  }
  if (!(distance_m > 0.0) || !std::isfinite(distance_m)) throw InvalidArgument("sift_view_pose: distance_m must be > 0");
  // Fibonacci lattice: z evenly spaced in (-1, 1), the azimuth turned by the golden angle each step.
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - (2.0 * k + 1.0) / n;
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  const Eigen::Vector3d dir(rho * std::cos(golden * k), rho * std::sin(golden * k), z);  // model origin -> camera
  const Eigen::Vector3d axis_z = -dir;                                                     // the camera looks at the origin
  const Eigen::Vector3d helper = std::abs(axis_z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d axis_x = helper.cross(axis_z).normalized();
  const Eigen::Vector3d axis_y = axis_z.cross(axis_x);
  Eigen::Isometry3d T_obj_cam = Eigen::Isometry3d::Identity();
  T_obj_cam.linear() << axis_x, axis_y, axis_z;
  T_obj_cam.translation() = distance_m * dir;
  return T_obj_cam.inverse();
}

SiftModel make_sift_model(const model::ObjectModel& model, const SiftModelParams& params) {
  params.validate();
  if (model.mesh.faces.empty()) {
    throw InvalidArgument(sift_model_name(model) + ": has no faces, so no views to find SIFT keypoints in");
  }
  if (!model.mesh.has_colors()) {
    throw InvalidArgument(sift_model_name(model) + ": has no vertex colours (not textured), so no SIFT keypoints");
  }
  CameraIntrinsics camera;
  camera.fx = camera.fy = params.focal_px;
  camera.cx = 0.5 * (params.width - 1);
  camera.cy = 0.5 * (params.height - 1);
  camera.width = params.width;
  camera.height = params.height;
  synth::RenderParams render_params;
  render_params.ambient = params.ambient;
  synth::Renderer renderer(render_params);
  synth::RenderedFrame frame;
  synth::RenderObject object;
  object.mesh = &model.mesh;
  object.closed = model.closed;

  SiftModel out;
  out.obj_id = model.obj_id;
  out.views = params.views;
  for (int k = 0; k < params.views; ++k) {
    object.T_cam_obj = sift_view_pose(k, params.views, params.distance_m);
    renderer.render(camera, {object}, std::nullopt, frame);
    cv::Mat rgb(frame.color.height, frame.color.width, CV_8UC3, frame.color.data.data());
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    cv::Mat mask(frame.depth.height, frame.depth.width, CV_8U);
    for (int v = 0; v < mask.rows; ++v)
      for (int u = 0; u < mask.cols; ++u) mask.at<std::uint8_t>(v, u) = frame.depth.at(u, v) > 0.0f ? 255 : 0;
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;
    sift_detect(grey, mask, params.sift, keypoints, descriptors);
    const Eigen::Isometry3d T_obj_cam = object.T_cam_obj.inverse();
    const auto depth_at = [&](int u, int v) { return static_cast<double>(frame.depth.at(u, v)); };
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
      int u = 0, v = 0;
      const double z = sift_lift_depth(keypoints[i], camera.width, camera.height, params.lift, depth_at, u, v);
      if (z == 0.0) continue;
      // The pixel centre's ray meets the surface at the rendered depth exactly (the renderer samples
      // each pixel at its centre).
      const Eigen::Vector3d p_cam((u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fy * z, z);
      out.features.points.push_back((T_obj_cam * p_cam).cast<float>());
      out.features.pixels.emplace_back(keypoints[i].pt.x, keypoints[i].pt.y);
      out.features.views.push_back(k);
      sift_append_descriptor(descriptors, static_cast<int>(i), out.features.descriptors);
    }
  }
  return out;
}

SiftFeatures sift_frame_features(const ColorImage& color, const DepthImage& depth, const CameraIntrinsics& camera,
                                 const SiftFrameParams& params) {
  params.validate();
  if (color.empty()) throw InvalidArgument("sift_frame_features: the colour image is empty (SIFT needs the frame's colour)");
  if (color.channels != 3) {
    throw InvalidArgument("sift_frame_features: the colour image has " + std::to_string(color.channels) +
                          " channels, not 3 (R, G, B)");
  }
  if (depth.width != color.width || depth.height != color.height || camera.width != color.width ||
      camera.height != color.height) {
    throw InvalidArgument("sift_frame_features: the colour image is " + std::to_string(color.width) + "x" +
                          std::to_string(color.height) + ", the depth " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height) + " and the camera " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height) + " (all must be equal)");
  }
  cv::Mat rgb(color.height, color.width, CV_8UC3, const_cast<std::uint8_t*>(color.data.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift_detect(grey, cv::Mat(), params.sift, keypoints, descriptors);
  const double unit = camera.metres_per_unit();
  const auto depth_at = [&](int u, int v) { return depth.at(u, v) * unit; };
  SiftFeatures out;
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    int u = 0, v = 0;
    const double z = sift_lift_depth(keypoints[i], depth.width, depth.height, params.lift, depth_at, u, v);
    if (z == 0.0) continue;
    out.points.emplace_back(static_cast<float>((u - camera.cx) / camera.fx * z),
                            static_cast<float>((v - camera.cy) / camera.fy * z), static_cast<float>(z));
    out.pixels.emplace_back(keypoints[i].pt.x, keypoints[i].pt.y);
    sift_append_descriptor(descriptors, static_cast<int>(i), out.descriptors);
  }
  return out;
}

std::vector<SiftMatch> match_sift(const SiftModel& model, const SiftFeatures& frame, double ratio) {
  require_param(std::isfinite(ratio) && ratio > 0.0 && ratio <= 1.0, "match_sift ratio", "in (0, 1]", ratio);
  std::vector<SiftMatch> out;
  if (frame.empty() || model.features.size() < 2) return out;
  // Brute-force L2 (exact, the same answer every run): the frame's keypoints against the model's.
  const cv::Mat query(static_cast<int>(frame.size()), kSiftDescriptorLength, CV_32F,
                      const_cast<float*>(frame.descriptors.data()));
  const cv::Mat train(static_cast<int>(model.features.size()), kSiftDescriptorLength, CV_32F,
                      const_cast<float*>(model.features.descriptors.data()));
  cv::BFMatcher matcher(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query, train, knn, 2);
  for (const std::vector<cv::DMatch>& m : knn) {
    if (m.size() < 2 || !(m[0].distance < ratio * m[1].distance)) continue;
    out.push_back({static_cast<std::uint32_t>(m[0].trainIdx), static_cast<std::uint32_t>(m[0].queryIdx), m[0].distance});
  }
  return out;
}

std::vector<SiftHypothesis> sift_hypotheses(const SiftModel& model, const SiftFeatures& frame, const SiftMatchParams& params,
                                            SiftMatchStats* stats) {
  params.validate();
  SiftMatchStats local;
  local.frame_keypoints = frame.size();
  local.model_keypoints = model.features.size();
  std::vector<SiftHypothesis> out;
  if (frame.size() < 3 || model.features.size() < 2) {
    if (stats) *stats = local;
    return out;
  }
  std::vector<Eigen::Vector3d> source, target;  // model point -> frame point
  for (const SiftMatch& m : match_sift(model, frame, params.ratio)) {
    source.push_back(model.features.points[m.model].cast<double>());
    target.push_back(frame.points[m.frame].cast<double>());
  }
  local.matches = source.size();
  // Sequential RANSAC: each pose's inliers leave the matches before the next draw.
  for (int h = 0; h < params.max_hypotheses && source.size() >= static_cast<std::size_t>(params.min_inliers); ++h) {
    const refine::RansacResult r = refine::ransac_rigid(source, target, params.ransac);
    if (!r.found || r.inliers.size() < static_cast<std::size_t>(params.min_inliers)) break;
    out.push_back({r.T, static_cast<int>(r.inliers.size()), r.inlier_rms_m});
    std::vector<std::uint8_t> inlier(source.size(), 0);
    for (std::uint32_t i : r.inliers) inlier[i] = 1;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < source.size(); ++i) {
      if (inlier[i]) continue;
      source[kept] = source[i], target[kept] = target[i];
      ++kept;
    }
    source.resize(kept), target.resize(kept);
  }
  std::stable_sort(out.begin(), out.end(), [](const SiftHypothesis& a, const SiftHypothesis& b) { return a.inliers > b.inliers; });
  if (stats) *stats = local;
  return out;
}

}  // namespace pose6d::registration
