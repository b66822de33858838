#include "pose6d/segment/clip.hpp"

#include "detail.hpp"
#include "scratch.hpp"

namespace pose6d::segment {
namespace {

struct Window {
  std::uint32_t u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // [u0, u1) x [v0, v1)
  bool all = true;
};

// The pixel window of the roi on this cloud (the whole cloud when there is none).
Window roi_window(const PointCloud& cloud, const ZClipParams& p) {
  Window w;
  if (p.roi_width == 0 || p.roi_height == 0) return w;
  detail::require(cloud.height > 1, "clip_z: roi_* needs an organised cloud (this one is " +
                                        std::to_string(cloud.width) + " x " + std::to_string(cloud.height) + ")");
  w.all = false;
  w.u0 = std::min(p.roi_u, cloud.width);
  w.v0 = std::min(p.roi_v, cloud.height);
  w.u1 = static_cast<std::uint32_t>(std::min<std::uint64_t>(std::uint64_t{p.roi_u} + p.roi_width, cloud.width));
  w.v1 = static_cast<std::uint32_t>(std::min<std::uint64_t>(std::uint64_t{p.roi_v} + p.roi_height, cloud.height));
  return w;
}

void finish(ZClipResult& out) {
  if (out.indices.empty()) {
    out.reason = Reason::nothing_found;
    out.message = "clip_z: no valid point within the z range";
  } else {
    out.reason = Reason::ok;
    out.message.clear();
  }
}

}  // namespace

void ZClipParams::validate() const { validate("ZClipParams"); }

void ZClipParams::validate(const std::string& path) const {
  detail::check_not_nan(min_z_m, path, "min_z_m");
  detail::check_not_nan(max_z_m, path, "max_z_m");
  detail::check_field(min_z_m <= max_z_m, path, "min_z_m", "<= max_z_m (" + detail::num(max_z_m) + ")",
                      detail::num(min_z_m));
}

void clip_z(const PointCloud& cloud, const ZClipParams& params, ZClipResult& out) {
  params.validate();
  detail::check_cloud(cloud, "clip_z: cloud");
  const Window w = roi_window(cloud, params);
  // Comparisons against float bounds: NaN fails both, so validity comes for free.
  const float lo = params.min_z_m < -3.0e38 ? -INFINITY : static_cast<float>(params.min_z_m);
  const float hi = params.max_z_m > 3.0e38 ? INFINITY : static_cast<float>(params.max_z_m);
  const float* x = cloud.x.data();
  const float* y = cloud.y.data();
  const float* z = cloud.z.data();
  // Blocks of 1024 points: the keep flags in a loop that vectorises (compares only), then the
  // indices of the kept ones (NaN fails every comparison, so validity comes for free).
  // Into a scratch buffer that only ever grows (see plane.cpp), then copied out.
  Indices& buf = scratch::indices(5);
  if (buf.size() < cloud.size()) buf.resize(cloud.size());
  std::uint32_t* dst = buf.data();
  std::size_t k = 0;
  alignas(64) std::uint8_t keep[1024];
  const auto scan = [&](std::size_t from, std::size_t to) {
    for (std::size_t b = from; b < to; b += 1024) {
      const std::size_t e = std::min(to, b + 1024), len = e - b;
      const float* xb = x + b;
      const float* yb = y + b;
      const float* zb = z + b;
      for (std::size_t j = 0; j < len; ++j) {
        const bool in = (zb[j] >= lo) & (zb[j] <= hi) & (xb[j] - xb[j] == 0.0f) & (yb[j] - yb[j] == 0.0f) &
                        (zb[j] - zb[j] == 0.0f);
        keep[j] = in ? 1 : 0;
      }
      for (std::size_t j = 0; j < len; ++j) {
        dst[k] = static_cast<std::uint32_t>(b + j);
        k += keep[j];
      }
    }
  };
  if (w.all) {
    scan(0, cloud.size());
  } else {
    for (std::uint32_t v = w.v0; v < w.v1; ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * cloud.width;
      scan(row + w.u0, row + w.u1);
    }
  }
  out.indices.assign(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(k));
  finish(out);
}

ZClipResult clip_z(const PointCloud& cloud, const ZClipParams& params) {
  ZClipResult out;
  clip_z(cloud, params, out);
  return out;
}

void clip_z(const PointCloud& cloud, const Indices& indices, const ZClipParams& params, ZClipResult& out) {
  params.validate();
  detail::check_cloud(cloud, "clip_z: cloud");
  const Window w = roi_window(cloud, params);
  detail::check_indices(cloud, indices, "clip_z: indices");
  const float lo = params.min_z_m < -3.0e38 ? -INFINITY : static_cast<float>(params.min_z_m);
  const float hi = params.max_z_m > 3.0e38 ? INFINITY : static_cast<float>(params.max_z_m);
  out.indices.resize(indices.size());
  std::size_t k = 0;
  for (std::uint32_t i : indices) {
    const float zi = cloud.z[i];
    bool keep = zi >= lo && zi <= hi && std::isfinite(zi) && std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]);
    if (keep && !w.all) {
      const std::uint32_t u = i % cloud.width, v = i / cloud.width;
      keep = u >= w.u0 && u < w.u1 && v >= w.v0 && v < w.v1;
    }
    if (keep) out.indices[k++] = i;
  }
  out.indices.resize(k);
  finish(out);
}

}  // namespace pose6d::segment
