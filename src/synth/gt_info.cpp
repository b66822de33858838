#include "pose6d/synth/gt_info.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::synth {

namespace {

struct Box {
  int x_min = INT_MAX, y_min = INT_MAX, x_max = INT_MIN, y_max = INT_MIN;
  void add(int x, int y) {
    x_min = std::min(x_min, x);
    y_min = std::min(y_min, y);
    x_max = std::max(x_max, x);
    y_max = std::max(y_max, y);
  }
  // misc.calc_2d_bbox (clip = False): [x, y, x_max - x_min, y_max - y_min].
  std::array<int, 4> bop() const { return {x_min, y_min, x_max - x_min, y_max - y_min}; }
};

bool same_camera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.width == b.width && a.height == b.height;
}

}  // namespace

void GtInfoParams::validate() const {
  require_param(std::isfinite(delta_mm) && delta_mm >= 0.0, "GtInfoParams.delta_mm", "finite and >= 0", delta_mm);
}

GtInfoCalculator::GtInfoCalculator(const GtInfoParams& params, const RenderParams& render)
    : params_(params), renderer_([&render] {
        RenderParams r = render;
        r.shade = false;
        return r;
      }()) {
  params_.validate();
  ray_camera_.width = 0;
  ray_camera_.height = 0;
}

void GtInfoCalculator::compute(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects,
                               const DepthImage& measured, std::vector<io::GtInfo>& info,
                               std::vector<Image<std::uint8_t>>* masks, std::vector<Image<std::uint8_t>>* masks_visib) {
  camera.validate();
  const int W = camera.width;
  const int H = camera.height;
  if (W <= 0 || H <= 0) throw InvalidArgument("gt_info: the camera needs the image size (width, height > 0)");
  for (std::size_t k = 0; k < objects.size(); ++k) {
    if (!objects[k].T_cam_obj.matrix().allFinite()) {
      throw InvalidArgument("gt_info: object " + std::to_string(k) + "'s pose T_cam_obj holds NaN or Inf");
    }
  }
  if (measured.width != W || measured.height != H || measured.channels != 1) {
    throw InvalidArgument("gt_info: measured depth is " + std::to_string(measured.width) + "x" +
                          std::to_string(measured.height) + ", the camera " + std::to_string(W) + "x" + std::to_string(H));
  }
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  if (!same_camera(camera, ray_camera_)) {
    ray_scale_.resize(N);
    for (int v = 0; v < H; ++v) {
      const double y = (v - camera.cy) / camera.fy;
      for (int u = 0; u < W; ++u) {
        const double x = (u - camera.cx) / camera.fx;
        ray_scale_[static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u)] =
            std::sqrt(1.0 + x * x + y * y);
      }
    }
    ray_camera_ = camera;
  }
  const double mm_per_unit = camera.depth_scale;
  const float delta = static_cast<float>(params_.delta_mm);

  info.assign(objects.size(), io::GtInfo{});
  // Reuse the caller's mask images: fresh 300 kB allocations per mask and frame cost more in page
  // faults than the rest of this function.
  for (std::vector<Image<std::uint8_t>>* list : {masks, masks_visib}) {
    if (list == nullptr) continue;
    list->resize(objects.size());
    for (Image<std::uint8_t>& m : *list) {
      if (m.width == W && m.height == H && m.channels == 1 && m.data.size() == N) {
        std::fill(m.data.begin(), m.data.end(), std::uint8_t{0});
      } else {
        m = Image<std::uint8_t>(W, H, 1, 0);
      }
    }
  }
  const double near = renderer_.params().near_m;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const RenderObject& object = objects[k];
    if (object.mesh == nullptr) throw InvalidArgument("gt_info: object " + std::to_string(k) + " has no mesh");
    // The canvas: the toolkit's 3x canvas (the image plus its size on every side), cut down to the
    // projection of the model's bounding box (the silhouette lies inside it when the box lies in
    // front of the camera), so that a small object costs a small render.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
    for (const Eigen::Vector3f& v : object.mesh->vertices) {
      lo = lo.cwiseMin(v.cast<double>());
      hi = hi.cwiseMax(v.cast<double>());
    }
    int u0 = -W, u1 = 2 * W - 1, v0 = -H, v1 = 2 * H - 1;
    if (!object.mesh->vertices.empty()) {
      double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
      bool in_front = true;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
        const Eigen::Vector3d p = object.T_cam_obj * corner;
        if (!(p.z() >= near)) {
          in_front = false;
          break;
        }
        const double u = camera.fx * p.x() / p.z() + camera.cx, v = camera.fy * p.y() / p.z() + camera.cy;
        u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u), v_lo = std::min(v_lo, v), v_hi = std::max(v_hi, v);
      }
      if (in_front) {
        // One pixel of margin beyond the box: the clamps keep the numbers in int range.
        u0 = std::max(u0, static_cast<int>(std::floor(std::max(u_lo, -2.0 * W))) - 1);
        u1 = std::min(u1, static_cast<int>(std::ceil(std::min(u_hi, 3.0 * W))) + 1);
        v0 = std::max(v0, static_cast<int>(std::floor(std::max(v_lo, -2.0 * H))) - 1);
        v1 = std::min(v1, static_cast<int>(std::ceil(std::min(v_hi, 3.0 * H))) + 1);
      }
    }
    io::GtInfo& g = info[k];
    if (u0 > u1 || v0 > v1) continue;  // out of the toolkit's canvas: nothing to count
    CameraIntrinsics canvas = camera;
    canvas.cx = camera.cx - u0;
    canvas.cy = camera.cy - v0;
    canvas.width = u1 - u0 + 1;
    canvas.height = v1 - v0 + 1;
    renderer_.render_depth(canvas, object, depth_);

    Box whole, visible;
    for (int cv = 0; cv < canvas.height; ++cv) {
      const int v = cv + v0;
      const float* row = depth_.data.data() + static_cast<std::size_t>(cv) * static_cast<std::size_t>(canvas.width);
      for (int cu = 0; cu < canvas.width; ++cu) {
        const float z = row[cu];
        if (!(z > 0.0f)) continue;
        const int u = cu + u0;
        ++g.px_count_all;
        whole.add(u, v);
        if (u < 0 || u >= W || v < 0 || v >= H) continue;
        const std::size_t i = static_cast<std::size_t>(v) * static_cast<std::size_t>(W) + static_cast<std::size_t>(u);
        const std::uint16_t raw = measured.data[i];
        if (raw > 0) ++g.px_count_valid;
        // visibility.py, bop19: (d_model - d_test <= delta) or d_test == 0, on float32 distances.
        const float dist_model = static_cast<float>(z * 1000.0 * ray_scale_[i]);
        const float dist_test = static_cast<float>(raw * mm_per_unit * ray_scale_[i]);
        const bool seen = raw == 0 || dist_model - dist_test <= delta;
        if (seen) {
          ++g.px_count_visib;
          visible.add(u, v);
        }
        if (masks != nullptr) (*masks)[k].data[i] = 255;
        if (masks_visib != nullptr && seen) (*masks_visib)[k].data[i] = 255;
      }
    }
    g.visib_fract = g.px_count_all > 0 ? static_cast<double>(g.px_count_visib) / g.px_count_all : 0.0;
    if (g.px_count_visib > 0) {
      g.bbox_obj = whole.bop();
      g.bbox_visib = visible.bop();
    }
  }
}

}  // namespace pose6d::synth
