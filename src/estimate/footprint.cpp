#include "pose6d/estimate/footprint.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::estimate {

namespace {

constexpr float kPi = 3.14159265358979f;

float wrap_half_turn(float yaw) {
  yaw = std::fmod(yaw, kPi);
  return yaw < 0 ? yaw + kPi : yaw;
}

// Scratch for one angle of the sweep: the points' coordinates along the rotated axes, and a
// histogram of them.
struct SweepScratch {
  std::vector<float> u, v;
  std::vector<std::uint32_t> prefix;
};

// The most values inside any window of `length`, on a histogram of `bin` metres: O(n + bins)
// instead of find_segment's sort, which matters when the sweep evaluates a few hundred angles.
// Binning moves a window end by at most one bin, below the sensor noise at the default 0.1 mm.
// One sliding sum over the histogram gives each window's count (the same counts as differences of
// its prefix sums, with one pass over the bins instead of two: the sweep's histograms have more
// bins than points).
std::size_t best_window_count(const std::vector<float>& values, float length, float bin,
                              std::vector<std::uint32_t>& histogram) {
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const float lo = *lo_it, hi = *hi_it;
  const std::size_t bins = static_cast<std::size_t>((hi - lo) / bin) + 2;
  const std::size_t span = std::max<std::size_t>(1, static_cast<std::size_t>(length / bin));
  if (span >= bins) return values.size();
  histogram.assign(bins, 0);
  for (float x : values) ++histogram[static_cast<std::size_t>((x - lo) / bin)];
  std::uint32_t window = 0;
  for (std::size_t b = 0; b < span; ++b) window += histogram[b];
  std::uint32_t best = window;
  for (std::size_t b = span; b < bins; ++b) {
    window += histogram[b] - histogram[b - span];
    best = std::max(best, window);
  }
  return best;
}

// The window of `length` holding the most values, on a histogram of `bin` metres, as its centre:
// the middle of the first and the last best window (a count has plateaus, and with noisy edges the
// best windows form a run around the true position; its middle is the robust centre, where
// find_segment's first-best would sit at one end). O(n + bins).
float best_window_centre(const std::vector<float>& values, float length, float bin, std::vector<std::uint32_t>& prefix) {
  const auto [lo_it, hi_it] = std::minmax_element(values.begin(), values.end());
  const float lo = *lo_it;
  const std::size_t bins = static_cast<std::size_t>((*hi_it - lo) / bin) + 2;
  const std::size_t span = std::max<std::size_t>(1, static_cast<std::size_t>(length / bin + 0.5f));
  if (span >= bins) return (lo + *hi_it) / 2;
  prefix.assign(bins + 1, 0);
  for (float x : values) ++prefix[static_cast<std::size_t>((x - lo) / bin) + 1];
  for (std::size_t b = 1; b <= bins; ++b) prefix[b] += prefix[b - 1];
  std::uint32_t best = 0;
  std::size_t first = 0, last = 0;
  for (std::size_t b = 0; b + span <= bins; ++b) {
    const std::uint32_t count = prefix[b + span] - prefix[b];
    if (count > best) best = count, first = last = b;
    else if (count == best) last = b;
  }
  return lo + (0.5f * static_cast<float>(first + last) + 0.5f * static_cast<float>(span)) * bin;
}

void rotate_into(const std::vector<Eigen::Vector2f>& points, float yaw, SweepScratch& s) {
  const float c = std::cos(yaw), sn = std::sin(yaw);
  s.u.resize(points.size());
  s.v.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    s.u[i] = c * points[i].x() + sn * points[i].y();   // along the candidate x axis
    s.v[i] = -sn * points[i].x() + c * points[i].y();  // along the candidate y axis
  }
}

// Score of one yaw: the points inside the best length-window along the rotated x plus those inside
// the best width-window along the rotated y.
std::size_t score_yaw(const std::vector<Eigen::Vector2f>& points, float yaw, float length, float width, float bin,
                      SweepScratch& s) {
  rotate_into(points, yaw, s);
  return best_window_count(s.u, length, bin, s.prefix) + best_window_count(s.v, width, bin, s.prefix);
}

float cross(const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Akl-Toussaint: the points strictly inside the octagon of the extreme points along x, y, x + y
// and x - y cannot be on the hull; dropping them in one O(n) pass leaves a thin ring of an
// object's footprint for the O(n log n) sort.
std::vector<Eigen::Vector2f> drop_interior(const std::vector<Eigen::Vector2f>& p) {
  if (p.size() < 64) return p;
  // argmax of x, x + y, y, y - x, -x, -x - y, -y, x - y (counter-clockwise), each key computed once
  // per point in straight-line code: a switch on the key inside the point loop cost ~400
  // instructions a point, most of the pose step on a large object.
  std::array<std::size_t, 8> ext{};
  std::array<float, 8> best{};
  const auto keys = [](const Eigen::Vector2f& q, std::array<float, 8>& k) {
    k[0] = q.x();
    k[1] = q.x() + q.y();
    k[2] = q.y();
    k[3] = q.y() - q.x();
    k[4] = -q.x();
    k[5] = -q.x() - q.y();
    k[6] = -q.y();
    k[7] = q.x() - q.y();
  };
  keys(p[0], best);
  std::array<float, 8> key{};
  for (std::size_t i = 1; i < p.size(); ++i) {
    keys(p[i], key);
    for (std::size_t k = 0; k < 8; ++k) {
      if (key[k] > best[k]) {
        best[k] = key[k];
        ext[k] = i;
      }
    }
  }
  // ext in angular order: +x, +(x+y), +y, +(y-x), -x, -(x+y), -y, +(x-y): a convex polygon, ccw.
  std::vector<Eigen::Vector2f> octagon;
  for (std::size_t e : ext)
    if (octagon.empty() || p[e] != octagon.back()) octagon.push_back(p[e]);
  while (octagon.size() > 1 && octagon.back() == octagon.front()) octagon.pop_back();
  if (octagon.size() < 3) return p;
  // Strictly left of every edge: inside. Most points are, so the test runs on all eight edges of
  // every point without a branch (an octagon of fewer vertices repeats its first edge, which
  // changes nothing), and the few outside are packed in a second pass.
  std::array<float, 8> ax{}, ay{}, ex{}, ey{};
  for (std::size_t k = 0; k < 8; ++k) {
    const std::size_t e = k < octagon.size() ? k : 0;
    const Eigen::Vector2f& a = octagon[e];
    const Eigen::Vector2f& b = octagon[(e + 1) % octagon.size()];
    ax[k] = a.x(), ay[k] = a.y(), ex[k] = b.x() - a.x(), ey[k] = b.y() - a.y();
  }
  std::vector<std::uint8_t> outside(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const float qx = p[i].x(), qy = p[i].y();
    bool inside = true;
    for (std::size_t k = 0; k < 8; ++k) inside &= ex[k] * (qy - ay[k]) - ey[k] * (qx - ax[k]) > 0;
    outside[i] = inside ? 0 : 1;
  }
  std::vector<Eigen::Vector2f> kept;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (outside[i] != 0) kept.push_back(p[i]);
  return kept;
}

// Andrew's monotone chain, counter-clockwise, no repeated or collinear points.
std::vector<Eigen::Vector2f> convex_hull(std::vector<Eigen::Vector2f> p) {
  p = drop_interior(p);
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2f> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

}  // namespace

Segment find_segment(std::vector<float>& values, float max_length) {
  Segment best;
  if (values.empty()) return best;
  std::sort(values.begin(), values.end());
  const float median = values[values.size() / 2];
  float best_offset = 0.0f;
  // Two pointers: for each end j, advance the begin i until the window fits ([PlaneIso] Alg. 2,
  // lines 4-10); each index moves forward only, hence linear after the sort.
  std::size_t i = 0;
  for (std::size_t j = 0; j < values.size(); ++j) {
    while (values[j] - values[i] > max_length) ++i;
    const std::size_t count = j - i + 1;
    const float offset = std::abs((values[i] + values[j]) / 2 - median);
    if (count > best.count || (count == best.count && offset < best_offset)) {
      best = {values[i], values[j], count};
      best_offset = offset;
    }
  }
  return best;
}

void YawSweepParams::validate() const {
  require_param(coarse_step_rad > 0, "YawSweepParams.coarse_step_rad", "> 0", coarse_step_rad);
  require_param(fine_step_rad > 0, "YawSweepParams.fine_step_rad", "> 0", fine_step_rad);
  require_param(bin_m > 0, "YawSweepParams.bin_m", "> 0 metres", bin_m);
  require_param(coarse_bin_m > 0, "YawSweepParams.coarse_bin_m", "> 0 metres", coarse_bin_m);
  require_param(max_sweep_points >= 1, "YawSweepParams.max_sweep_points", ">= 1", static_cast<long long>(max_sweep_points));
  require_param(coarse_max_points >= 1, "YawSweepParams.coarse_max_points", ">= 1", static_cast<long long>(coarse_max_points));
  require_param(search_half_range_rad > 0, "YawSweepParams.search_half_range_rad", "> 0", search_half_range_rad);
  require_param(std::isfinite(search_centre_rad), "YawSweepParams.search_centre_rad", "finite", search_centre_rad);
}

namespace {
void check_sweep_size(const char* what, float length, float width) {
  if (!(length > 0) || !(width > 0)) {
    throw InvalidArgument(std::string(what) + ": length and width must be > 0 metres, got " + std::to_string(length) +
                          " and " + std::to_string(width));
  }
}

// The sweep's yaw before wrapping into [0, pi) (fit_footprint_with_size places the segments at it);
// `points` is not empty.
float swept_yaw(const std::vector<Eigen::Vector2f>& points, float length, float width, const YawSweepParams& params,
                SweepScratch& scratch) {
  // The sweeps run on evenly strided subsets (deterministic); the final segments use every point.
  const auto strided = [&points](std::size_t max_points) {
    std::vector<Eigen::Vector2f> subset;
    const std::size_t stride = std::max<std::size_t>(1, (points.size() + max_points - 1) / max_points);
    subset.reserve(points.size() / stride + 1);
    for (std::size_t i = 0; i < points.size(); i += stride) subset.push_back(points[i]);
    return subset;
  };
  const std::vector<Eigen::Vector2f> coarse = strided(params.coarse_max_points);
  const std::vector<Eigen::Vector2f> subset = strided(params.max_sweep_points);

  // A rectangle repeats after half a turn: sweep [0, pi).
  float best_yaw = 0.0f;
  std::size_t best_score = 0;
  // The whole half turn, or the window around a prior yaw.
  const float range = std::min(kPi, 2.0f * params.search_half_range_rad);
  const float first = range >= kPi ? 0.0f : params.search_centre_rad - range / 2;
  const int coarse_steps = std::max(1, static_cast<int>(std::ceil(range / params.coarse_step_rad)));
  for (int k = 0; k < coarse_steps; ++k) {
    const float yaw = first + static_cast<float>(k) * params.coarse_step_rad;
    const std::size_t score = score_yaw(coarse, yaw, length, width, params.coarse_bin_m, scratch);
    if (score > best_score) best_score = score, best_yaw = yaw;
  }
  // Refine within one coarse step either side. The score is a count, so it has plateaus: take the
  // middle of the best plateau rather than its first angle.
  const int fine_steps = static_cast<int>(std::ceil(params.coarse_step_rad / params.fine_step_rad));
  std::size_t fine_best = 0;
  int plateau_first = 0, plateau_last = 0;
  for (int k = -fine_steps; k <= fine_steps; ++k) {
    const float candidate = best_yaw + static_cast<float>(k) * params.fine_step_rad;
    const std::size_t score = score_yaw(subset, candidate, length, width, params.bin_m, scratch);
    if (score > fine_best) {
      fine_best = score;
      plateau_first = plateau_last = k;
    } else if (score == fine_best && plateau_last == k - 1) {
      plateau_last = k;
    }
  }
  return best_yaw + 0.5f * static_cast<float>(plateau_first + plateau_last) * params.fine_step_rad;
}
}  // namespace

float fit_yaw_with_size(const std::vector<Eigen::Vector2f>& points, float length, float width,
                        const YawSweepParams& params) {
  check_sweep_size("fit_yaw_with_size", length, width);
  params.validate();
  if (points.empty()) return 0.0f;
  SweepScratch scratch;
  return wrap_half_turn(swept_yaw(points, length, width, params, scratch));
}

Footprint fit_footprint_with_size(const std::vector<Eigen::Vector2f>& points, float length, float width,
                                  const YawSweepParams& params) {
  check_sweep_size("fit_footprint_with_size", length, width);
  params.validate();
  Footprint result;
  result.length = length;
  result.width = width;
  if (points.empty()) return result;
  SweepScratch scratch;
  const float yaw = swept_yaw(points, length, width, params, scratch);
  // Position: the centre of the two segments ([PlaneIso] Alg. 2) at that yaw, on all points, with
  // the segments found on the fine histogram (O(n) where the sort of find_segment is O(n log n)).
  rotate_into(points, yaw, scratch);
  const Eigen::Vector2f centre_rotated(best_window_centre(scratch.u, length, params.bin_m, scratch.prefix),
                                       best_window_centre(scratch.v, width, params.bin_m, scratch.prefix));
  const float c = std::cos(yaw), s = std::sin(yaw);
  result.centre = {c * centre_rotated.x() - s * centre_rotated.y(), s * centre_rotated.x() + c * centre_rotated.y()};
  result.yaw = wrap_half_turn(yaw);
  // Support: the points inside the final rectangle.
  for (const auto& p : points) {
    const Eigen::Vector2f d = p - result.centre;
    const float u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
    result.support += (std::abs(u) <= length / 2 + 1e-6f && std::abs(v) <= width / 2 + 1e-6f) ? 1u : 0u;
  }
  return result;
}

Footprint fit_footprint_min_area(const std::vector<Eigen::Vector2f>& points) {
  Footprint best;
  best.support = points.size();
  const std::vector<Eigen::Vector2f> hull = convex_hull(points);
  if (hull.empty()) return best;
  if (hull.size() < 3) {
    const Eigen::Vector2f d = hull.back() - hull.front();
    best.centre = (hull.front() + hull.back()) / 2;
    best.length = d.norm();
    best.yaw = wrap_half_turn(std::atan2(d.y(), d.x()));
    return best;
  }
  // The minimum-area rectangle has a side along one hull edge (Freeman & Shapira): try each edge
  // direction and measure the hull's extent along it and across it.
  float best_area = std::numeric_limits<float>::infinity();
  for (std::size_t e = 0; e < hull.size(); ++e) {
    const Eigen::Vector2f dir = (hull[(e + 1) % hull.size()] - hull[e]).normalized();
    const Eigen::Vector2f normal(-dir.y(), dir.x());
    float lo_u = std::numeric_limits<float>::infinity(), hi_u = -lo_u, lo_v = lo_u, hi_v = -lo_u;
    for (const auto& p : hull) {
      const float u = p.dot(dir), v = p.dot(normal);
      lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u);
      lo_v = std::min(lo_v, v), hi_v = std::max(hi_v, v);
    }
    const float area = (hi_u - lo_u) * (hi_v - lo_v);
    if (area < best_area) {
      best_area = area;
      const float mu = (lo_u + hi_u) / 2, mv = (lo_v + hi_v) / 2;
      best.centre = mu * dir + mv * normal;
      const bool along = (hi_u - lo_u) >= (hi_v - lo_v);
      best.length = along ? hi_u - lo_u : hi_v - lo_v;
      best.width = along ? hi_v - lo_v : hi_u - lo_u;
      const Eigen::Vector2f axis = along ? dir : normal;
      best.yaw = wrap_half_turn(std::atan2(axis.y(), axis.x()));
    }
  }
  return best;
}

}  // namespace pose6d::estimate
