#include "pose6d/synth/sensor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "pose6d/core/error.hpp"
#include "pose6d/geometry/ray_table.hpp"
#include "pose6d/core/param_check.hpp"
#include "random.hpp"
#include "require.hpp"

namespace pose6d::synth {

namespace {

constexpr double kHalfPi = 1.57079632679489661923;

using detail::require;

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
bool finite_non_negative(double v) { return std::isfinite(v) && v >= 0.0; }
bool unit_interval(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

// min_depth_m >= 0 and max_depth_m above it, both finite: the range both sensors share.
void require_depth_range(const char* min_field, const char* max_field, double min_m, double max_m) {
  require_param(finite_non_negative(min_m), min_field, "finite and >= 0", min_m);
  if (!(std::isfinite(max_m) && max_m > min_m)) {
    throw_bad_param(max_field, std::string("finite and > min_depth_m = ") + param_value_text(min_m), param_value_text(max_m));
  }
}

}  // namespace

void D435Params::validate() const {
  require_param(finite_positive(baseline_m), "D435Params.baseline_m", "finite and > 0", baseline_m);
  require_param(std::isfinite(depth_hfov_rad) && depth_hfov_rad > 0.0 && depth_hfov_rad < 3.0, "D435Params.depth_hfov_rad",
                "in (0, 3)", depth_hfov_rad);
  require_param(depth_xres_px >= 1, "D435Params.depth_xres_px", ">= 1", depth_xres_px);
  require_param(finite_non_negative(subpixel_rms_px), "D435Params.subpixel_rms_px", "finite and >= 0", subpixel_rms_px);
  require_param(finite_non_negative(disparity_step_px), "D435Params.disparity_step_px", "finite and >= 0", disparity_step_px);
  require_param(unit_interval(lateral_sigma_px), "D435Params.lateral_sigma_px", "in [0, 1]", lateral_sigma_px);
  require_param(finite_positive(edge_jump_rel), "D435Params.edge_jump_rel", "finite and > 0", edge_jump_rel);
  require_param(unit_interval(edge_hole_probability), "D435Params.edge_hole_probability", "in [0, 1]", edge_hole_probability);
  require_param(unit_interval(flying_pixel_probability), "D435Params.flying_pixel_probability", "in [0, 1]",
                flying_pixel_probability);
  require_param(std::isfinite(grazing_full_rad) && grazing_full_rad > 0.0 && grazing_full_rad <= kHalfPi,
                "D435Params.grazing_full_rad", "in (0, pi/2]", grazing_full_rad);
  if (!(std::isfinite(grazing_start_rad) && grazing_start_rad >= 0.0 && grazing_start_rad < grazing_full_rad)) {
    throw_bad_param("D435Params.grazing_start_rad", "in [0, grazing_full_rad = " + param_value_text(grazing_full_rad) + ")",
                    param_value_text(grazing_start_rad));
  }
  require_depth_range("D435Params.min_depth_m", "D435Params.max_depth_m", min_depth_m, max_depth_m);
}

void KinectParams::validate() const {
  require_param(finite_positive(inverse_depth_step_per_m), "KinectParams.inverse_depth_step_per_m", "finite and > 0",
                inverse_depth_step_per_m);
  require_param(finite_non_negative(disparity_sigma_units), "KinectParams.disparity_sigma_units", "finite and >= 0",
                disparity_sigma_units);
  require_param(std::isfinite(projector_offset_m), "KinectParams.projector_offset_m", "finite", projector_offset_m);
  require_param(unit_interval(lateral_sigma_px), "KinectParams.lateral_sigma_px", "in [0, 1]", lateral_sigma_px);
  require_param(finite_positive(edge_jump_rel), "KinectParams.edge_jump_rel", "finite and > 0", edge_jump_rel);
  require_depth_range("KinectParams.min_depth_m", "KinectParams.max_depth_m", min_depth_m, max_depth_m);
}

void SensorParams::validate() const {
  const int k = static_cast<int>(kind);
  require_param(kind == SensorKind::none || kind == SensorKind::d435 || kind == SensorKind::kinect, "SensorParams.kind",
                "none, d435 or kinect", k);
  d435.validate();
  kinect.validate();
}

namespace {

void check_input(const Image<float>& depth, const CameraIntrinsics& camera) {
  camera.validate();
  require(depth.channels == 1, "sensor: depth must have 1 channel");
  require(depth.width > 0 && depth.height > 0, "sensor: depth image is empty");
  require((camera.width == 0 && camera.height == 0) || (camera.width == depth.width && camera.height == depth.height),
          "sensor: camera is " + std::to_string(camera.width) + "x" + std::to_string(camera.height) + " but the depth is " +
              std::to_string(depth.width) + "x" + std::to_string(depth.height));
}

// Raw depth units from metres: 0 for nothing, beyond the range, or beyond 16 bits.
inline std::uint16_t to_raw(double z_m, double units_per_m) {
  const double r = z_m * units_per_m;
  return (r >= 0.5 && r < 65535.5) ? static_cast<std::uint16_t>(r + 0.5) : std::uint16_t{0};
}

// Pixel offsets round(sigma * n), n standard normal, clamped to [-2, 2], from 10 random bits: a
// table of the offset at each of 1024 equally likely quantiles (probabilities to 1/1024; sigma <= 1
// makes |offset| > 2 rarer than 0.7 %).
struct Jitter {
  std::array<std::int8_t, 1024> table{};
  explicit Jitter(double sigma_px) {
    if (!(sigma_px > 0.0)) return;
    for (int b = 0; b < 1024; ++b) {
      const double p = (b + 0.5) / 1024.0;
      // The offset k with Phi((k - 0.5) / sigma) <= p < Phi((k + 0.5) / sigma).
      int k = -2;
      while (k < 2 && 0.5 * std::erfc(-((k + 0.5) / sigma_px) / std::sqrt(2.0)) <= p) ++k;
      table[static_cast<std::size_t>(b)] = static_cast<std::int8_t>(k);
    }
  }
  int offset(std::uint32_t bits10) const { return table[bits10 & 1023u]; }
};

// Per-pixel flags of passes 1a and 1b.
enum : std::uint8_t {
  kOccluded = 1,  // hidden from the second view (right imager, projector)
  kEdge = 2,      // beside a depth edge
  kSteep = 4,     // smooth but steeper than grazing_start_rad (D435)
  kNearEdge = 8,  // within kJitterReach pixels of an edge: lateral noise applies
};
// Lateral noise moves a pixel by at most 2 (Jitter); a pixel farther than that from every depth edge
// would only take the depth of its own smooth surface a pixel away, so it is left in place.
constexpr int kJitterReach = 2;

}  // namespace

const char* sensor_name(SensorKind kind) {
  switch (kind) {
    case SensorKind::none: return "none";
    case SensorKind::d435: return "d435";
    case SensorKind::kinect: return "kinect";
  }
  return "unknown";
}

struct SensorSimulator::Scratch {
  std::vector<float> inverse;       // 1 / z (+inf where nothing)
  std::vector<std::uint8_t> flags;  // kOccluded, kEdge, kSteep, kNearEdge
  std::vector<float> other_z;       // edge pixels: the depth across the largest jump (0 = nothing there)
  std::vector<std::uint8_t> graze;  // steep pixels: hole probability from the incidence angle, in 1/255
  geometry::RayTable rays;          // (u - cx) / fx per column, (v - cy) / fy per row
  std::vector<std::uint16_t> lut;   // raw depth of each disparity level
  Eigen::ArrayXf row_score;         // pass 1b: > 0 where a pixel may be an edge or steep
  Jitter jitter{0.0};
};

SensorSimulator::SensorSimulator(const SensorParams& params) : params_(params), scratch_(std::make_unique<Scratch>()) {
  params_.validate();
  scratch_->jitter = Jitter(params_.kind == SensorKind::kinect ? params_.kinect.lateral_sigma_px : params_.d435.lateral_sigma_px);
}
SensorSimulator::~SensorSimulator() = default;
SensorSimulator::SensorSimulator(SensorSimulator&&) noexcept = default;
SensorSimulator& SensorSimulator::operator=(SensorSimulator&&) noexcept = default;

void quantise_depth(const Image<float>& depth_m, const CameraIntrinsics& camera, DepthImage& out) {
  check_input(depth_m, camera);
  const double units_per_m = 1000.0 / camera.depth_scale;
  out.width = depth_m.width;
  out.height = depth_m.height;
  out.channels = 1;
  out.data.resize(depth_m.data.size());
  for (std::size_t i = 0; i < depth_m.data.size(); ++i) {
    const float z = depth_m.data[i];
    out.data[i] = std::isfinite(z) && z > 0.0f ? to_raw(z, units_per_m) : std::uint16_t{0};
  }
}

void SensorSimulator::simulate(const Image<float>& depth_m, const CameraIntrinsics& camera, std::uint64_t seed,
                               DepthImage& out) {
  if (params_.kind == SensorKind::none) {
    quantise_depth(depth_m, camera, out);
    return;
  }
  check_input(depth_m, camera);
  const int W = depth_m.width;
  const int H = depth_m.height;
  const std::size_t N = static_cast<std::size_t>(W) * static_cast<std::size_t>(H);
  const std::size_t stride = static_cast<std::size_t>(W);
  const float* z = depth_m.data.data();
  Scratch& s = *scratch_;
  const bool d435 = params_.kind == SensorKind::d435;
  const D435Params& dp = params_.d435;
  const KinectParams& kp = params_.kinect;

  // Pass 0: inverse depth. An Eigen expression, explicitly vectorised (the compiler does not
  // vectorise a loop with a condition or a float min/max without fast-math). +inf where nothing
  // was drawn: every reader tests z > 0 first.
  s.inverse.resize(N);
  {
    const Eigen::Map<const Eigen::ArrayXf> zz(z, static_cast<Eigen::Index>(N));
    Eigen::Map<Eigen::ArrayXf>(s.inverse.data(), static_cast<Eigen::Index>(N)) = zz.inverse();
  }
  const float* inv = s.inverse.data();
  s.flags.assign(N, 0);
  std::uint8_t* flags = s.flags.data();

  // Pass 1a: what the second view (D435: right imager; Kinect: projector) cannot see. A point at
  // column u, depth z appears there at u - fx b / z; scanning each row from the side of that view,
  // a point is hidden when a point already passed appears at or beyond it.
  const double baseline = d435 ? (dp.occlusion_holes ? dp.baseline_m : 0.0) : kp.projector_offset_m;
  if (baseline != 0.0) {
    const float shift = static_cast<float>(camera.fx * std::abs(baseline));
    // The running extreme is a chain of dependent min/max operations along each row, which would
    // make the scan wait on each one in turn: kRows rows are scanned side by side (independent
    // chains the processor overlaps), each exactly as alone. Branch-free: an empty pixel leaves
    // the extreme as it is and is not flagged.
    constexpr int kRows = 4;
    const auto scan = [&](int v0, auto rows) {
      constexpr int n = decltype(rows)::value;
      std::size_t base[n];
      float extreme[n];
      for (int r = 0; r < n; ++r) base[r] = static_cast<std::size_t>(v0 + r) * stride;
      if (baseline > 0.0) {  // the right imager: scan from the right
        for (int r = 0; r < n; ++r) extreme[r] = INFINITY;
        for (int u = W - 1; u >= 0; --u) {
          for (int r = 0; r < n; ++r) {
            const std::size_t i = base[r] + static_cast<std::size_t>(u);
            const bool valid = z[i] > 0.0f;
            const float seen_at = static_cast<float>(u) - shift * inv[i];
            flags[i] = static_cast<std::uint8_t>(valid & (seen_at >= extreme[r])) * kOccluded;
            extreme[r] = valid ? std::min(extreme[r], seen_at) : extreme[r];
          }
        }
      } else {
        for (int r = 0; r < n; ++r) extreme[r] = -INFINITY;
        for (int u = 0; u < W; ++u) {
          for (int r = 0; r < n; ++r) {
            const std::size_t i = base[r] + static_cast<std::size_t>(u);
            const bool valid = z[i] > 0.0f;
            const float seen_at = static_cast<float>(u) + shift * inv[i];
            flags[i] = static_cast<std::uint8_t>(valid & (seen_at <= extreme[r])) * kOccluded;
            extreme[r] = valid ? std::max(extreme[r], seen_at) : extreme[r];
          }
        }
      }
    };
    int v = 0;
    for (; v + kRows <= H; v += kRows) scan(v, std::integral_constant<int, kRows>{});
    for (; v < H; ++v) scan(v, std::integral_constant<int, 1>{});
  }

  // Pass 1b: depth edges (both sensors: the lateral noise acts there) and, for the D435, the
  // incidence angle where the surface is smooth. The surface P(x, y) = z(x, y) (x, y, 1) in
  // normalised image coordinates (x = (u - cx) / fx) has the normal dP/dx x dP/dy =
  // z (-p, -q, z + x p + y q), p = dz/dx, q = dz/dy, whose product with the ray (x, y, 1) is z^2:
  // cos^2(incidence) = z^2 / ((p^2 + q^2 + (z + x p + y q)^2) (1 + x^2 + y^2)).
  // Per row, one score per pixel in an Eigen expression (vectorised), max of
  //   edge  = max over the 4 neighbours of |z_n - z| - rel z   (> 0: a depth edge; an empty
  //           neighbour gives z - rel z > 0)
  //   steep = cos^2(grazing_start) * denominator - z^2         (> 0: steeper than grazing_start)
  // and the few pixels scoring > 0 are looked at one by one. Neighbours outside the image count as
  // equal to the pixel (no edge at the border).
  if (d435) s.graze.resize(N);
  s.other_z.resize(N);
  geometry::fill_ray_table(camera, W, H, s.rays);
  {
    const float rel = static_cast<float>(d435 ? dp.edge_jump_rel : kp.edge_jump_rel);
    const float cos2_start = d435 ? static_cast<float>(std::cos(dp.grazing_start_rad) * std::cos(dp.grazing_start_rad)) : 0.0f;
    const double graze_span = dp.grazing_full_rad - dp.grazing_start_rad;
    const float half_fx = static_cast<float>(0.5 * camera.fx);
    const float half_fy = static_cast<float>(0.5 * camera.fy);
    s.row_score.resize(W);
    const float* xs = s.rays.x_per_z.data();
    float* score = s.row_score.data();
    for (int v = 0; v < H; ++v) {
      const float y = s.rays.y_per_z[static_cast<std::size_t>(v)];
      const float* zc_row = z + static_cast<std::size_t>(v) * stride;
      const float* zu_row = v > 0 ? zc_row - stride : zc_row;
      const float* zd_row = v + 1 < H ? zc_row + stride : zc_row;
      // The score of pixels u .. u + n - 1 from their depth c, neighbours r, l, d, up and x. One
      // template for Eigen's SIMD packets and for single floats (the borders, the tail), so both
      // compute the same thing.
      const auto scores = [&](const auto& c, const auto& r, const auto& l, const auto& d, const auto& up, const auto& x,
                              auto pabs, auto pmax, auto set) {
        using P = std::decay_t<decltype(c)>;
        const P edge = pmax(pmax(pabs(r - c), pabs(l - c)), pmax(pabs(d - c), pabs(up - c))) - set(rel) * c;
        if (!d435) return edge;
        const P p = (r - l) * set(half_fx);
        const P q = (d - up) * set(half_fy);
        const P t = c + x * p + set(y) * q;
        const P steep = set(cos2_start) * (p * p + q * q + t * t) * (set(1.0f + y * y) + x * x) - c * c;
        return pmax(edge, steep);  // an empty pixel scores >= 0: tested below
      };
      const auto scalar = [&](int u) {
        const float c = zc_row[u];
        return scores(c, zc_row[u + 1 < W ? u + 1 : u], zc_row[u > 0 ? u - 1 : u], zd_row[u], zu_row[u], xs[u],
                      [](float a) { return std::abs(a); }, [](float a, float b) { return a > b ? a : b; },
                      [](float a) { return a; });
      };
      using Packet = Eigen::internal::packet_traits<float>::type;
      constexpr int kLanes = Eigen::internal::packet_traits<float>::size;
      // Eigen's packets (SSE/AVX/NEON) with the GCC/Clang vector operators + - *.
      score[0] = scalar(0);
      int u0 = 1;
      for (; u0 + kLanes < W; u0 += kLanes) {
        namespace ei = Eigen::internal;
        const Packet c = ei::ploadu<Packet>(zc_row + u0);
        const Packet result = scores(c, ei::ploadu<Packet>(zc_row + u0 + 1), ei::ploadu<Packet>(zc_row + u0 - 1),
                                     ei::ploadu<Packet>(zd_row + u0), ei::ploadu<Packet>(zu_row + u0),
                                     ei::ploadu<Packet>(xs + u0), [](const Packet& a) { return ei::pabs(a); },
                                     [](const Packet& a, const Packet& b) { return ei::pmax(a, b); },
                                     [](float a) { return ei::pset1<Packet>(a); });
        ei::pstoreu(score + u0, result);
      }
      for (; u0 < W; ++u0) score[u0] = scalar(u0);
      for (int u = 0; u < W; ++u) {
        if (!(s.row_score[u] > 0.0f)) continue;
        const float zp = zc_row[u];
        if (!(zp > 0.0f)) continue;
        const std::size_t i = static_cast<std::size_t>(v) * stride + static_cast<std::size_t>(u);
        const float zr = zc_row[u + 1 < W ? u + 1 : u];
        const float zl = zc_row[u > 0 ? u - 1 : u];
        bool edge = false;
        float worst = 0.0f, other = 0.0f;
        for (const float zn : {zr, zl, zd_row[u], zu_row[u]}) {
          const float jump = std::abs(zn - zp);
          if (jump > rel * zp) {
            edge = true;
            if (zn > 0.0f && jump > worst) worst = jump, other = zn;
          }
        }
        if (edge) {
          flags[i] |= kEdge;
          s.other_z[i] = other;
          // The pixels that lateral noise can move onto or off this edge.
          for (int vv = std::max(0, v - kJitterReach); vv <= std::min(H - 1, v + kJitterReach); ++vv) {
            std::uint8_t* near = flags + static_cast<std::size_t>(vv) * stride;
            for (int uu = std::max(0, u - kJitterReach); uu <= std::min(W - 1, u + kJitterReach); ++uu) near[uu] |= kNearEdge;
          }
          continue;
        }
        if (!d435) continue;
        const double x = s.rays.x_per_z[static_cast<std::size_t>(u)];
        const double p = (static_cast<double>(zr) - zl) * half_fx;
        const double q = (static_cast<double>(zd_row[u]) - zu_row[u]) * half_fy;
        const double t = zp + x * p + y * q;
        const double denominator = (p * p + q * q + t * t) * (1.0 + x * x + static_cast<double>(y) * y);
        const double angle = std::acos(std::min(1.0, std::sqrt(static_cast<double>(zp) * zp / denominator)));
        const long prob = std::lround(255.0 * std::clamp((angle - dp.grazing_start_rad) / graze_span, 0.0, 1.0));
        if (prob > 0) {
          flags[i] |= kSteep;
          s.graze[i] = static_cast<std::uint8_t>(prob);
        }
      }
    }
  }

  // The depth, in raw units, of each integer disparity step k: D435 d = k * step pixels of the
  // depth imager (F B / d, F = 0.5 Xres / tan(HFOV / 2)); Kinect 1/Z = k * q. 0 beyond the range.
  const double units_per_m = 1000.0 / camera.depth_scale;
  const double min_z = d435 ? dp.min_depth_m : kp.min_depth_m;
  const double max_z = d435 ? dp.max_depth_m : kp.max_depth_m;
  const double FB = 0.5 * dp.depth_xres_px / std::tan(0.5 * dp.depth_hfov_rad) * dp.baseline_m;
  const bool lattice = !d435 || dp.disparity_step_px > 0.0;
  // Per pixel: k = round(a / z + sigma n), depth = a / k.
  const double a = d435 ? (dp.disparity_step_px > 0.0 ? FB / dp.disparity_step_px : FB) : 1.0 / kp.inverse_depth_step_per_m;
  const float sigma = d435 ? static_cast<float>(dp.disparity_step_px > 0.0 ? dp.subpixel_rms_px / dp.disparity_step_px
                                                                              : dp.subpixel_rms_px)
                           : static_cast<float>(std::sqrt(std::max(0.0, kp.disparity_sigma_units * kp.disparity_sigma_units - 1.0 / 12.0)));
  if (lattice) {
    const std::size_t levels = static_cast<std::size_t>(std::ceil(a / std::max(min_z, 1e-3))) + 2;
    s.lut.resize(levels);
    for (std::size_t k = 0; k < levels; ++k) {
      const double depth = k > 0 ? a / static_cast<double>(k) : INFINITY;
      s.lut[k] = depth >= min_z && depth <= max_z ? to_raw(depth, units_per_m) : std::uint16_t{0};
    }
  }
  const float af = static_cast<float>(a);
  const std::size_t lut_size = s.lut.size();

  // Pass 2: per pixel, the depth of a jittered neighbour near edges, dropped or mixed at edges,
  // dropped on grazing surfaces, with axial noise in disparity (D435) or inverse depth (Kinect),
  // quantised.
  detail::Rng rng(detail::stream_seed(seed, detail::kPurposeSensor));
  const detail::FastNormal& normal = detail::FastNormal::instance();
  const Jitter& jitter = s.jitter;
  const double p_hole = d435 ? dp.edge_hole_probability : 0.0;
  const double p_fly = d435 ? dp.flying_pixel_probability * (1.0 - dp.edge_hole_probability) : 0.0;
  out.width = W;
  out.height = H;
  out.channels = 1;
  out.data.assign(N, 0);
  std::uint16_t* o = out.data.data();
  // 32 random bits per pixel: 12 for the normal variate, 10 + 10 for the jitter (one generator call
  // serves two pixels); the rare edge and slope decisions draw more.
  for (int v = 0; v < H; ++v) {
    std::uint64_t r = 0;
    for (int u = 0; u < W; ++u) {
      if ((u & 1) == 0) r = rng.next();
      const auto bits = static_cast<std::uint32_t>((u & 1) == 0 ? r : r >> 32);
      const std::size_t i = static_cast<std::size_t>(v) * stride + static_cast<std::size_t>(u);
      std::size_t src = i;
      std::uint8_t f = flags[i];
      if (f & kNearEdge) {
        const int su = std::clamp(u + jitter.offset(bits >> 12), 0, W - 1);
        const int sv = std::clamp(v + jitter.offset(bits >> 22), 0, H - 1);
        src = static_cast<std::size_t>(sv) * stride + static_cast<std::size_t>(su);
        f = flags[src];
      }
      if (!(z[src] > 0.0f)) continue;
      float w = inv[src];
      if (f & (kOccluded | kEdge | kSteep)) {
        if (f & kOccluded) continue;
        if (f & kEdge) {
          const double e = rng.uniform();
          if (e < p_hole) continue;
          const float other = s.other_z[src];
          if (other > 0.0f && e - p_hole < p_fly) w = 1.0f / (z[src] + static_cast<float>(rng.uniform()) * (other - z[src]));
        }
        if ((f & kSteep) && rng.uniform() * 255.0 < s.graze[src]) continue;
      }
      const float k = af * w + sigma * normal(bits);
      if (lattice) {
        if (!(k > 0.5f)) continue;
        const auto level = static_cast<std::size_t>(k + 0.5f);
        o[i] = level < lut_size ? s.lut[level] : std::uint16_t{0};
      } else {
        if (!(k > 0.0f)) continue;
        const double depth = a / k;
        o[i] = depth >= min_z && depth <= max_z ? to_raw(depth, units_per_m) : std::uint16_t{0};
      }
    }
  }
}

DepthImage simulate_sensor(const Image<float>& depth_m, const CameraIntrinsics& camera, const SensorParams& params,
                           std::uint64_t seed) {
  SensorSimulator simulator(params);
  DepthImage out;
  simulator.simulate(depth_m, camera, seed, out);
  return out;
}

}  // namespace pose6d::synth
