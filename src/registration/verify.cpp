#include "pose6d/registration/verify.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <string>
#include <thread>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/io/bop.hpp"

namespace pose6d::registration {

void VerifyParams::validate() const {
  require_param(std::isfinite(noise_at_1m_m) && noise_at_1m_m > 0.0, "VerifyParams.noise_at_1m_m", "finite and > 0",
                noise_at_1m_m);
  require_param(std::isfinite(tolerance_sigmas) && tolerance_sigmas > 0.0, "VerifyParams.tolerance_sigmas",
                "finite and > 0", tolerance_sigmas);
  require_param(std::isfinite(min_tolerance_m) && min_tolerance_m >= 0.0, "VerifyParams.min_tolerance_m",
                "finite and >= 0", min_tolerance_m);
  require_param(std::isfinite(tolerance_diameter_fraction) && tolerance_diameter_fraction >= 0.0,
                "VerifyParams.tolerance_diameter_fraction", "finite and >= 0", tolerance_diameter_fraction);
  require_param(min_visible_fraction > 0.0 && min_visible_fraction <= 1.0, "VerifyParams.min_visible_fraction",
                "in (0, 1]", min_visible_fraction);
  require_param(std::isfinite(splat_half_size_m) && splat_half_size_m >= 0.0, "VerifyParams.splat_half_size_m",
                "finite and >= 0", splat_half_size_m);
  require_param(std::isfinite(near_m) && near_m > 0.0, "VerifyParams.near_m", "finite and > 0", near_m);
  require_param(threads >= 1, "VerifyParams.threads", ">= 1", threads);
}

namespace {

std::string model_name(const model::ObjectModel& model) {
  return "model " + std::to_string(model.obj_id) + " (" + model.name + ")";
}

void check_pose(const Eigen::Isometry3d& T, const model::ObjectModel& model) {
  const Eigen::Matrix3d R = T.linear();
  const bool finite = R.allFinite() && T.translation().allFinite();
  if (!finite) throw InvalidArgument("verify: the pose of " + model_name(model) + " is not finite");
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > io::kBopRotationTolerance || R.determinant() <= 0.0) {
    throw InvalidArgument("verify: the pose of " + model_name(model) + " is not a rotation (R^T R - I up to " +
                          param_value_text(off) + ", det " + param_value_text(R.determinant()) + ")");
  }
}

// VerifyParams::splat_half_size_m's default: 0.5 x sqrt(box surface area / points).
double auto_splat_half_size(const model::ObjectModel& model, std::size_t points) {
  const Eigen::Vector3d s = model.bbox_size;
  const double area = 2.0 * (s.x() * s.y() + s.y() * s.z() + s.z() * s.x());
  if (!(area > 0.0) || points == 0) return 0.005 * model.diameter_m;  // a degenerate box: 0.5 % of the diameter
  return 0.5 * std::sqrt(area / static_cast<double>(points));
}

}  // namespace

struct PoseVerifier::Scratch {
  synth::Renderer renderer;
  Image<float> z_buffer;                  // the crop's rendered depth, metres, 0 = nothing
  std::vector<Eigen::Vector3d> points;    // a point model's points in the camera frame
  std::vector<Eigen::Vector3d> corners;   // the box corners in the camera frame

  explicit Scratch(const VerifyParams& p) : renderer(render_params(p)) {}

  static synth::RenderParams render_params(const VerifyParams& p) {
    synth::RenderParams r;
    r.near_m = p.near_m;
    r.shade = false;
    return r;
  }
};

PoseVerifier::PoseVerifier(const VerifyParams& params) : params_(params) {
  params_.validate();
  scratch_ = std::make_unique<Scratch>(params_);
}
PoseVerifier::~PoseVerifier() = default;
PoseVerifier::PoseVerifier(PoseVerifier&&) noexcept = default;
PoseVerifier& PoseVerifier::operator=(PoseVerifier&&) noexcept = default;

namespace {

// The pixels whose centres the projections of `points` (camera frame, all at z >= near), each grown
// by `grow_m` metres sideways (a splat's half side), can cover, clamped to the image; empty when
// outside it.
PixelRect bounding_rect(const std::vector<Eigen::Vector3d>& points, const CameraIntrinsics& camera, double grow_m) {
  double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
  for (const Eigen::Vector3d& p : points) {
    const double gu = camera.fx * grow_m / p.z(), gv = camera.fy * grow_m / p.z();
    const double u = camera.fx * p.x() / p.z() + camera.cx, v = camera.fy * p.y() / p.z() + camera.cy;
    u_lo = std::min(u_lo, u - gu), u_hi = std::max(u_hi, u + gu);
    v_lo = std::min(v_lo, v - gv), v_hi = std::max(v_hi, v + gv);
  }
  // Pixel (u, v) is sampled at its centre, the integer point: one pixel of margin for rounding.
  const double u0 = std::max(0.0, std::floor(u_lo) - 1.0), v0 = std::max(0.0, std::floor(v_lo) - 1.0);
  const double u1 = std::min(camera.width - 1.0, std::ceil(u_hi) + 1.0);
  const double v1 = std::min(camera.height - 1.0, std::ceil(v_hi) + 1.0);
  PixelRect r;
  if (!(u1 >= u0 && v1 >= v0)) return r;
  r.u0 = static_cast<int>(u0);
  r.v0 = static_cast<int>(v0);
  r.width = static_cast<int>(u1 - u0) + 1;
  r.height = static_cast<int>(v1 - v0) + 1;
  return r;
}

// Square splats facing the camera, half side s metres, into the crop's z-buffer (nearest wins).
void draw_splats(const std::vector<Eigen::Vector3d>& points, double s, const CameraIntrinsics& crop_camera, double near_m,
                 Image<float>& z_buffer) {
  const int w = z_buffer.width, h = z_buffer.height;
  for (const Eigen::Vector3d& p : points) {
    if (!(p.z() >= near_m)) continue;
    const double u = crop_camera.fx * p.x() / p.z() + crop_camera.cx, v = crop_camera.fy * p.y() / p.z() + crop_camera.cy;
    const double hu = crop_camera.fx * s / p.z(), hv = crop_camera.fy * s / p.z();
    // At least the pixel the point falls in, however small the splat.
    const int a0 = std::max(0, static_cast<int>(std::ceil(std::min(u - hu, std::round(u))))),
              a1 = std::min(w - 1, static_cast<int>(std::floor(std::max(u + hu, std::round(u)))));
    const int b0 = std::max(0, static_cast<int>(std::ceil(std::min(v - hv, std::round(v))))),
              b1 = std::min(h - 1, static_cast<int>(std::floor(std::max(v + hv, std::round(v)))));
    const float z = static_cast<float>(p.z());
    for (int b = b0; b <= b1; ++b) {
      float* row = &z_buffer.data[static_cast<std::size_t>(b) * w];
      for (int a = a0; a <= a1; ++a) {
        if (row[a] == 0.0f || z < row[a]) row[a] = z;
      }
    }
  }
}

}  // namespace

VerifyResult PoseVerifier::verify(const CameraIntrinsics& camera, const DepthImage& depth, const model::ObjectModel& model,
                                  const Eigen::Isometry3d& T_cam_obj, const Image<std::uint8_t>* mask) {
  camera.validate();
  if (camera.width <= 0 || camera.height <= 0) {
    throw InvalidArgument("verify: the camera's size is unknown (" + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height) + "); give the depth image's size");
  }
  if (depth.width != camera.width || depth.height != camera.height || depth.channels != 1 ||
      depth.data.size() != static_cast<std::size_t>(depth.width) * depth.height) {
    throw InvalidArgument("verify: the depth image is " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                          " (" + std::to_string(depth.channels) + " channel(s)), the camera " + std::to_string(camera.width) +
                          "x" + std::to_string(camera.height) + " (1 channel)");
  }
  if (mask && (mask->width != camera.width || mask->height != camera.height || mask->channels != 1 ||
               mask->data.size() != static_cast<std::size_t>(mask->width) * mask->height)) {
    throw InvalidArgument("verify: the mask is " + std::to_string(mask->width) + "x" + std::to_string(mask->height) +
                          ", the depth image " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  if (model.mesh.vertices.empty()) throw InvalidArgument("verify: " + model_name(model) + " has no vertices (an empty model)");
  check_pose(T_cam_obj, model);

  Scratch& s = *scratch_;
  const bool splats = model.mesh.faces.empty();
  const double half = splats ? (params_.splat_half_size_m > 0.0 ? params_.splat_half_size_m
                                                                 : auto_splat_half_size(model, model.mesh.vertices.size()))
                             : 0.0;

  // The crop: the box's corners (a mesh) or the points themselves (splats) in the camera frame.
  std::vector<Eigen::Vector3d>& bound = splats ? s.points : s.corners;
  bound.clear();
  if (splats) {
    for (const Eigen::Vector3f& v : model.mesh.vertices) bound.push_back(T_cam_obj * v.cast<double>());
  } else {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d f((c & 1) ? 1.0 : 0.0, (c & 2) ? 1.0 : 0.0, (c & 4) ? 1.0 : 0.0);
      bound.push_back(T_cam_obj * (model.bbox_min + model.bbox_size.cwiseProduct(f)));
    }
  }
  int nearer = 0;
  for (const Eigen::Vector3d& p : bound) nearer += p.z() < params_.near_m ? 1 : 0;
  if (nearer == static_cast<int>(bound.size())) {
    throw InvalidArgument("verify: " + model_name(model) + " lies wholly behind the camera at this pose (z < " +
                          param_value_text(params_.near_m) + " m, translation z " +
                          param_value_text(T_cam_obj.translation().z()) + " m)");
  }

  VerifyResult r;
  if (nearer > 0) {
    r.crop = {0, 0, camera.width, camera.height};  // straddles the near plane: its projection is unbounded
  } else {
    r.crop = bounding_rect(bound, camera, half);
  }
  if (r.crop.width <= 0 || r.crop.height <= 0) return r;  // outside the image: nothing to compare

  CameraIntrinsics crop_camera = camera;
  crop_camera.cx -= r.crop.u0;
  crop_camera.cy -= r.crop.v0;
  crop_camera.width = r.crop.width;
  crop_camera.height = r.crop.height;
  if (splats) {
    s.z_buffer.width = r.crop.width;
    s.z_buffer.height = r.crop.height;
    s.z_buffer.channels = 1;
    s.z_buffer.data.assign(static_cast<std::size_t>(r.crop.width) * r.crop.height, 0.0f);
    draw_splats(s.points, half, crop_camera, params_.near_m, s.z_buffer);
  } else {
    synth::RenderObject object;
    object.mesh = &model.mesh;
    object.T_cam_obj = T_cam_obj;
    object.closed = model.closed;
    s.renderer.render_depth(crop_camera, object, s.z_buffer);
  }

  // Per pixel: agree, violation, occluded or unknown (header comment).
  const double metres_per_unit = camera.metres_per_unit();
  const double k = params_.tolerance_sigmas * params_.noise_at_1m_m;
  const double min_tol = std::max(params_.min_tolerance_m, params_.tolerance_diameter_fraction * model.diameter_m);
  double fit_sum = 0.0;
  long long mask_and_visible = 0;
  for (int b = 0; b < r.crop.height; ++b) {
    const float* zr_row = &s.z_buffer.data[static_cast<std::size_t>(b) * r.crop.width];
    const std::size_t image_row = static_cast<std::size_t>(b + r.crop.v0) * camera.width + r.crop.u0;
    const std::uint16_t* zm_row = &depth.data[image_row];
    const std::uint8_t* mask_row = mask ? &mask->data[image_row] : nullptr;
    for (int a = 0; a < r.crop.width; ++a) {
      const double zr = zr_row[a];
      if (!(zr > 0.0)) continue;
      ++r.drawn_pixels;
      if (zm_row[a] == 0) continue;
      ++r.measured_pixels;
      const double zm = zm_row[a] * metres_per_unit;
      const double tol = std::max(min_tol, k * zr * zr);
      const double e = zm - zr;
      if (e < -tol) {
        ++r.occluded_pixels;
        continue;
      }
      if (e > tol) {
        ++r.violation_pixels;
      } else {
        ++r.agree_pixels;
        const double q = tol > 0.0 ? e / tol : 0.0;
        fit_sum += 1.0 - q * q;
      }
      if (mask_row && mask_row[a] != 0) ++mask_and_visible;
    }
  }

  const int visible = r.agree_pixels + r.violation_pixels;
  if (visible > 0) {
    r.agree_fraction = static_cast<double>(r.agree_pixels) / visible;
    r.violation_fraction = static_cast<double>(r.violation_pixels) / visible;
    r.fit = fit_sum / visible;
  }
  if (r.measured_pixels > 0) r.occluded_fraction = static_cast<double>(r.occluded_pixels) / r.measured_pixels;
  if (r.drawn_pixels > 0) {
    r.support = std::min(1.0, (r.drawn_pixels - r.occluded_pixels) / (params_.min_visible_fraction * r.drawn_pixels));
  }
  if (mask) {
    r.has_mask = true;
    long long mask_pixels = 0;
    for (std::uint8_t m : mask->data) mask_pixels += m != 0 ? 1 : 0;
    const long long united = mask_pixels + visible - mask_and_visible;
    r.silhouette_iou = united > 0 ? static_cast<double>(mask_and_visible) / static_cast<double>(united) : 0.0;
  }
  r.score = std::clamp(r.fit * r.support * r.silhouette_iou, 0.0, 1.0);
  return r;
}

VerifyResult verify_pose(const CameraIntrinsics& camera, const DepthImage& depth, const model::ObjectModel& model,
                         const Eigen::Isometry3d& T_cam_obj, const VerifyParams& params, const Image<std::uint8_t>* mask) {
  PoseVerifier verifier(params);
  return verifier.verify(camera, depth, model, T_cam_obj, mask);
}

std::vector<VerifyResult> verify_poses(const CameraIntrinsics& camera, const DepthImage& depth,
                                       const std::vector<PoseHypothesis>& hypotheses, const VerifyParams& params) {
  params.validate();
  for (std::size_t i = 0; i < hypotheses.size(); ++i) {
    if (!hypotheses[i].model) throw InvalidArgument("verify_poses: hypothesis " + std::to_string(i) + " has no model");
  }
  std::vector<VerifyResult> results(hypotheses.size());
  const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(params.threads), hypotheses.size());
  std::atomic<std::size_t> next{0};
  // The first failure by index, so the message does not depend on the thread count.
  std::vector<std::exception_ptr> errors(hypotheses.size());
  auto work = [&]() {
    PoseVerifier verifier(params);
    for (std::size_t i = next++; i < hypotheses.size(); i = next++) {
      try {
        const PoseHypothesis& h = hypotheses[i];
        results[i] = verifier.verify(camera, depth, *h.model, h.T_cam_obj, h.mask);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(work);
    for (std::thread& t : pool) t.join();
  }
  for (std::size_t i = 0; i < errors.size(); ++i) {
    if (!errors[i]) continue;
    try {
      std::rethrow_exception(errors[i]);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("verify_poses: hypothesis " + std::to_string(i) + ": " + e.what());
    }
  }
  return results;
}

}  // namespace pose6d::registration
