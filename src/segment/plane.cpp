#include "pose6d/segment/plane.hpp"

#include <Eigen/Eigenvalues>

#include "detail.hpp"
#include "scratch.hpp"

namespace pose6d::segment {
namespace {

constexpr std::size_t kIterationsPerChunk = 16;
constexpr std::size_t kPlanePointsPerChunk = 1u << 15;
constexpr std::uint64_t kStreamSubset = 1, kStreamHypotheses = 2, kStreamRefit = 3;
// The bail-out test of the scoring ([Capel05]): a hypothesis is first counted on this many points
// of the random subset (a multiple of the vector width) and dropped when its count there is more
// than kBailOutSigmas standard deviations below the best ratio so far; 4 sigmas drop a hypothesis
// as good as the best with a probability of about 3e-5. The best so far is the chunk's own and
// that of the epochs of kChunksPerEpoch chunks before its own.
constexpr std::size_t kBailOutPoints = 256;
constexpr std::size_t kChunksPerEpoch = 4;
constexpr double kBailOutSigmas = 4.0;

// A small, fast generator with a 64-bit state (splitmix64), one per stream: seeding costs nothing,
// which matters when a frame's RANSAC has a hundred chunks.
struct Rng {
  std::uint64_t state;
  explicit Rng(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) (Lemire's multiply-shift on 32 bits; n < 2^32).
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }
};

// Plane through three points, or false when they are (nearly) collinear.
bool plane_from(const float* px, const float* py, const float* pz, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                Plane& out) {
  const Eigen::Vector3f pa(px[a], py[a], pz[a]), pb(px[b], py[b], pz[b]), pc(px[c], py[c], pz[c]);
  const Eigen::Vector3f e1 = pb - pa, e2 = pc - pa;
  Eigen::Vector3f n = e1.cross(e2);
  const float len = n.norm();
  // Degenerate when the triangle's area is tiny against its edge lengths (collinear triples).
  if (!(len > 1e-6f * e1.squaredNorm() + 1e-6f * e2.squaredNorm()) || !(len > 0.0f)) return false;
  n /= len;
  out.normal = n;
  out.d = -n.dot(pa);
  return true;
}

// Scoring is most of RANSAC's cost (every hypothesis against the whole subset). The count is kept
// in 32 bits (the subset is far below 2^32 points): with a 64-bit counter the vectorised loop
// widened every comparison mask to 64-bit lanes, half again as many instructions a point.
std::size_t count_inliers(const Plane& h, const float* x, const float* y, const float* z, std::size_t m, float t) {
  const float nx = h.normal.x(), ny = h.normal.y(), nz = h.normal.z(), d = h.d;
  std::uint32_t count = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const float dist = nx * x[j] + ny * y[j] + nz * z[j] + d;
    count += static_cast<std::uint32_t>(std::fabs(dist) <= t);
  }
  return count;
}

// Sums over the inliers of `h` (|distance| <= t) among the given points, relative to `origin`, in
// double precision, accumulated per chunk and added in chunk order (deterministic).
struct Moments {
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  void add(const Moments& o) {
    n += o.n;
    sx += o.sx;
    sy += o.sy;
    sz += o.sz;
    sxx += o.sxx;
    sxy += o.sxy;
    sxz += o.sxz;
    syy += o.syy;
    syz += o.syz;
    szz += o.szz;
  }
};

Moments inlier_moments(const PointCloud& cloud, const std::uint32_t* idx, std::size_t n, const Plane& h, float t,
                       const Eigen::Vector3f& origin, int threads) {
  const std::size_t chunks = detail::chunk_count(n, kPlanePointsPerChunk);
  std::vector<Moments> parts(chunks);
  const float* X = cloud.x.data();
  const float* Y = cloud.y.data();
  const float* Z = cloud.z.data();
  const float nx = h.normal.x(), ny = h.normal.y(), nz = h.normal.z(), d = h.d;
  const float ox = origin.x(), oy = origin.y(), oz = origin.z();
  detail::parallel_chunks(chunks, threads, [&](std::size_t c) {
    const std::size_t from = c * kPlanePointsPerChunk, to = std::min(n, from + kPlanePointsPerChunk);
    // Float sums over blocks of 256 points, then doubles: fast and accurate enough (centred data).
    Moments m;
    for (std::size_t b = from; b < to; b += 256) {
      const std::size_t e = std::min(to, b + 256);
      float fn = 0, fx = 0, fy = 0, fz = 0, fxx = 0, fxy = 0, fxz = 0, fyy = 0, fyz = 0, fzz = 0;
      for (std::size_t k = b; k < e; ++k) {
        const std::uint32_t i = idx ? idx[k] : static_cast<std::uint32_t>(k);
        const float x = X[i], y = Y[i], z = Z[i];
        const float dist = nx * x + ny * y + nz * z + d;
        // A select, not a multiply by 0/1: invalid points (NaN) must add nothing.
        const bool in = std::fabs(dist) <= t;
        const float cx = in ? x - ox : 0.0f, cy = in ? y - oy : 0.0f, cz = in ? z - oz : 0.0f;
        fn += in ? 1.0f : 0.0f;
        fx += cx;
        fy += cy;
        fz += cz;
        fxx += cx * cx;
        fxy += cx * cy;
        fxz += cx * cz;
        fyy += cy * cy;
        fyz += cy * cz;
        fzz += cz * cz;
      }
      m.n += fn;
      m.sx += fx;
      m.sy += fy;
      m.sz += fz;
      m.sxx += fxx;
      m.sxy += fxy;
      m.sxz += fxz;
      m.syy += fyy;
      m.syz += fyz;
      m.szz += fzz;
    }
    parts[c] = m;
  });
  Moments total;
  for (const Moments& m : parts) total.add(m);
  return total;
}

// Total least squares from moments: the plane through the mean with the normal of least variance,
// oriented towards the origin of the cloud. rms = sqrt(smallest eigenvalue / n).
bool plane_from_moments(const Moments& m, const Eigen::Vector3f& origin, Plane& out, float& rms) {
  if (m.n < 3) return false;
  const Eigen::Vector3d mean(m.sx / m.n, m.sy / m.n, m.sz / m.n);
  Eigen::Matrix3d cov;
  cov(0, 0) = m.sxx / m.n - mean.x() * mean.x();
  cov(0, 1) = m.sxy / m.n - mean.x() * mean.y();
  cov(0, 2) = m.sxz / m.n - mean.x() * mean.z();
  cov(1, 1) = m.syy / m.n - mean.y() * mean.y();
  cov(1, 2) = m.syz / m.n - mean.y() * mean.z();
  cov(2, 2) = m.szz / m.n - mean.z() * mean.z();
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (es.info() != Eigen::Success) return false;
  // Collinear inliers have two vanishing eigenvalues: no plane.
  if (!(es.eigenvalues()(1) > 1e-12)) return false;
  Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  const Eigen::Vector3d centre = mean + origin.cast<double>();
  double d = -n.dot(centre);
  if (d < 0) {
    n = -n;
    d = -d;
  }
  if (!n.allFinite() || !std::isfinite(d)) return false;
  out.normal = n.cast<float>();
  out.d = static_cast<float>(d);
  rms = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()(0))));
  return true;
}

void orient_towards_origin(Plane& p) {
  if (p.d < 0) {
    p.normal = -p.normal;
    p.d = -p.d;
  }
}

struct ChunkBest {
  std::size_t inliers = 0;
  Plane plane;
  bool found = false;
};

// The fit on the points idx[0..n) (idx == nullptr: the points 0..n-1 of the cloud), which need not
// all be valid: hypotheses come from valid points only, and invalid ones never count as inliers.
PlaneFitResult fit_plane_impl(const PointCloud& cloud, const std::uint32_t* idx, std::size_t n, const PlaneFitParams& params) {
  PlaneFitResult result;
  const auto at = [idx](std::size_t k) { return idx ? idx[k] : static_cast<std::uint32_t>(k); };
  const auto too_few = [&](std::size_t valid) {
    result.reason = Reason::too_few_points;
    result.message = "fit_plane: " + std::to_string(valid) + " valid points, a plane needs at least 3";
    return result;
  };
  if (n < 3) return too_few(n);

  // [PlaneIso] Algorithm 1 line 1: the random subset that hypotheses come from and are scored on
  // (drawn with replacement, invalid draws rejected), copied into contiguous arrays so that the
  // scoring loop vectorises.
  std::vector<float> sx, sy, sz;
  const auto take = [&](std::uint32_t i) {
    sx.push_back(cloud.x[i]);
    sy.push_back(cloud.y[i]);
    sz.push_back(cloud.z[i]);
  };
  const auto take_all_valid = [&] {
    sx.clear();
    sy.clear();
    sz.clear();
    for (std::size_t k = 0; k < n; ++k)
      if (detail::valid_point(cloud, at(k))) take(at(k));
  };
  bool random_subset = false;
  if (params.sample_size == 0 || params.sample_size >= n) {
    take_all_valid();
  } else {
    const std::size_t want = params.sample_size;
    sx.reserve(want);
    sy.reserve(want);
    sz.reserve(want);
    Rng rng(detail::stream_seed(params.seed, kStreamSubset, 0));
    for (std::size_t attempt = 0; attempt < 8 * want + 64 && sx.size() < want; ++attempt) {
      const std::uint32_t i = at(rng.below(static_cast<std::uint32_t>(n)));
      if (detail::valid_point(cloud, i)) take(i);
    }
    // Mostly invalid input: fall back to every valid point.
    random_subset = sx.size() == want;
    if (!random_subset) take_all_valid();
  }
  const std::size_t m = sx.size();
  if (m < 3) return too_few(m);
  result.sample_size = m;
  const float t = static_cast<float>(params.distance_threshold_m);
  const bool use_axis = params.axis.squaredNorm() > 0.0f;
  const Eigen::Vector3f axis = use_axis ? params.axis.normalized() : Eigen::Vector3f::UnitZ();
  const float min_axis_cos = static_cast<float>(std::cos(std::min(std::max(params.max_axis_angle_rad, 0.0), 1.5707963267948966)));

  // Only a subset drawn at random has random first points (take_all_valid keeps pixel order).
  const bool bail_out = random_subset && m >= 4 * kBailOutPoints;
  const std::size_t max_iter = static_cast<std::size_t>(params.max_iterations);
  const std::size_t chunks_total = detail::chunk_count(max_iter, kIterationsPerChunk);
  // reference: the inliers of the best hypothesis of the chunks before this one's epoch (below).
  const auto run_chunk = [&](std::size_t c, std::size_t reference) {
    ChunkBest best;
    Rng rng(detail::stream_seed(params.seed, kStreamHypotheses, c));
    const std::size_t from = c * kIterationsPerChunk, to = std::min(max_iter, from + kIterationsPerChunk);
    const auto mm = static_cast<std::uint32_t>(m);
    for (std::size_t it = from; it < to; ++it) {
      // Algorithm 1 line 5: three distinct random points of the subset.
      const std::uint32_t a = rng.below(mm);
      std::uint32_t b = rng.below(mm - 1);
      b += b >= a ? 1u : 0u;
      std::uint32_t c2 = rng.below(mm - 2);
      const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
      c2 += c2 >= lo ? 1u : 0u;
      c2 += c2 >= hi ? 1u : 0u;
      Plane h;
      if (!plane_from(sx.data(), sy.data(), sz.data(), a, b, c2, h)) continue;
      if (use_axis && std::fabs(h.normal.dot(axis)) < min_axis_cos) continue;
      // Lines 9-12: count the subset's points within t. [Capel05]'s bail-out first: the random
      // subset's first kBailOutPoints are a random sample of it, and a hypothesis whose count there
      // lies kBailOutSigmas binomial deviations below what the best so far would give cannot
      // realistically beat it. Most hypotheses of the later planes of a room are such (their best
      // holds 10-30 % of the points, a random triple's plane 1-5 %), and skip most of the scoring.
      const std::size_t bar = std::max(best.inliers, reference);
      std::size_t inl = 0;
      if (bail_out && bar > 0) {
        inl = count_inliers(h, sx.data(), sy.data(), sz.data(), kBailOutPoints, t);
        const double ratio = static_cast<double>(bar) / static_cast<double>(m);
        const double expected = ratio * static_cast<double>(kBailOutPoints);
        if (static_cast<double>(inl) < expected - kBailOutSigmas * std::sqrt(expected * (1.0 - ratio))) continue;
        inl += count_inliers(h, sx.data() + kBailOutPoints, sy.data() + kBailOutPoints, sz.data() + kBailOutPoints,
                             m - kBailOutPoints, t);
      } else {
        inl = count_inliers(h, sx.data(), sy.data(), sz.data(), m, t);
      }
      if (inl > best.inliers) {
        best.inliers = inl;
        best.plane = h;
        best.found = true;
      }
    }
    return best;
  };

  // Chunks run in waves of `threads`; the stopping rule is applied chunk by chunk in order, so the
  // chunks that count (and the plane) are the same for any thread count. The bail-out's reference
  // is fixed per epoch of kChunksPerEpoch chunks (the best of the epochs before; a wave does not
  // cross an epoch's end), so it too is the same for any thread count.
  const double log_fail = params.confidence < 1.0 ? std::log(1.0 - params.confidence) : 0.0;
  const std::size_t wave = static_cast<std::size_t>(params.threads);
  std::vector<ChunkBest> wave_best(wave);
  ChunkBest best;
  std::size_t done_iterations = 0, reference = 0;
  bool stop = false;
  for (std::size_t first = 0, count = 0; first < chunks_total && !stop; first += count) {
    if (first % kChunksPerEpoch == 0) reference = best.inliers;
    const std::size_t epoch_end = (first / kChunksPerEpoch + 1) * kChunksPerEpoch;
    count = std::min({wave, chunks_total - first, epoch_end - first});
    detail::parallel_chunks(count, params.threads, [&](std::size_t k) { wave_best[k] = run_chunk(first + k, reference); });
    for (std::size_t k = 0; k < count && !stop; ++k) {
      const std::size_t c = first + k;
      if (wave_best[k].found && wave_best[k].inliers > best.inliers) best = wave_best[k];
      done_iterations = std::min(max_iter, (c + 1) * kIterationsPerChunk);
      if (done_iterations >= max_iter) {
        stop = true;
      } else if (params.confidence < 1.0 && best.found && done_iterations >= static_cast<std::size_t>(params.min_iterations)) {
        const double w = static_cast<double>(best.inliers) / static_cast<double>(m);
        const double p_good = w * w * w;
        if (p_good >= 1.0) {
          stop = true;
        } else if (p_good > 0.0) {
          const double needed = log_fail / std::log(1.0 - p_good);
          if (static_cast<double>(done_iterations) >= needed) stop = true;
        }
      }
    }
  }
  result.iterations = static_cast<int>(done_iterations);
  result.sample_inliers = best.inliers;

  const std::size_t min_inliers = std::max<std::size_t>(
      3, static_cast<std::size_t>(std::ceil(params.min_inlier_fraction * static_cast<double>(m))));
  if (!best.found || best.inliers < min_inliers) {
    result.reason = Reason::no_plane_found;
    result.message = "fit_plane: the best of " + std::to_string(done_iterations) + " hypotheses holds " +
                     std::to_string(best.inliers) + " of " + std::to_string(m) + " sampled points within " +
                     detail::num(params.distance_threshold_m) + " m, fewer than min_inlier_fraction " +
                     detail::num(params.min_inlier_fraction) + " requires (" + std::to_string(min_inliers) + ")";
    return result;
  }

  Plane plane = best.plane;
  orient_towards_origin(plane);
  result.refit_inliers = best.inliers;
  {
    // rms of the hypothesis on its subset inliers, in case no refit runs.
    double s = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const float dist = plane.signed_distance(sx[j], sy[j], sz[j]);
      if (std::fabs(dist) <= t) s += double(dist) * dist;
    }
    result.rms_m = static_cast<float>(std::sqrt(s / static_cast<double>(best.inliers)));
  }

  if (params.refit_rounds > 0) {
    // The refit set: every candidate, or a random sample of them.
    Indices refit_sample;
    const std::uint32_t* refit_idx = idx;
    std::size_t rn = n;
    if (params.refit_sample_size != 0 && params.refit_sample_size < n) {
      refit_sample.resize(params.refit_sample_size);
      Rng rng(detail::stream_seed(params.seed, kStreamRefit, 0));
      for (auto& i : refit_sample) i = at(rng.below(static_cast<std::uint32_t>(n)));
      refit_idx = refit_sample.data();
      rn = refit_sample.size();
    }
    const Eigen::Vector3f origin(sx[0], sy[0], sz[0]);  // centring for the float sums
    for (int round = 0; round < params.refit_rounds; ++round) {
      const Moments mo = inlier_moments(cloud, refit_idx, rn, plane, t, origin, params.threads);
      Plane refined;
      float rms = 0;
      if (!plane_from_moments(mo, origin, refined, rms)) break;
      plane = refined;
      result.refit_inliers = static_cast<std::size_t>(mo.n);
      result.rms_m = rms;
    }
  }
  result.plane = plane;
  return result;
}

}  // namespace

void PlaneFitParams::validate() const { validate("PlaneFitParams"); }

void PlaneFitParams::validate(const std::string& path) const {
  detail::check_finite_positive(distance_threshold_m, path, "distance_threshold_m");
  detail::check_at_least(max_iterations, 1, path, "max_iterations");
  detail::check_at_least(min_iterations, 0, path, "min_iterations");
  // +inf is accepted: like any confidence >= 1 it disables the adaptive stop.
  detail::check_field(!std::isnan(confidence) && confidence > 0.0, path, "confidence",
                      "> 0 (>= 1 disables adaptive stopping)", detail::num(confidence));
  detail::check_at_least(refit_rounds, 0, path, "refit_rounds");
  detail::check_field(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0, path, "min_inlier_fraction",
                      "in [0, 1]", detail::num(min_inlier_fraction));
  detail::check_field(axis.allFinite(), path, "axis", "finite",
                      "(" + detail::num(axis.x()) + ", " + detail::num(axis.y()) + ", " + detail::num(axis.z()) + ")");
  detail::check_not_nan(max_axis_angle_rad, path, "max_axis_angle_rad");
  detail::check_threads(threads, path);
}

PlaneFitResult fit_plane(const PointCloud& cloud, const PlaneFitParams& params) {
  params.validate();
  detail::check_cloud(cloud, "fit_plane: cloud");
  return fit_plane_impl(cloud, nullptr, cloud.size(), params);
}

PlaneFitResult fit_plane(const PointCloud& cloud, const Indices& indices, const PlaneFitParams& params) {
  params.validate();
  detail::check_cloud(cloud, "fit_plane: cloud");
  detail::check_indices(cloud, indices, "fit_plane: indices");
  return fit_plane_impl(cloud, indices.data(), indices.size(), params);
}

namespace {

// The moments of the indexed points that `keep` accepts, about the first of them (`origin`):
// centred sums keep the normal equations well conditioned at a table's 1-2 m from the camera.
template <class Keep>
void centred_moments(const PointCloud& cloud, const Indices& indices, Keep keep, Moments& m, Eigen::Vector3f& origin) {
  origin = Eigen::Vector3f::Zero();
  bool have_origin = false;
  for (std::uint32_t i : indices) {
    if (!keep(i)) continue;
    if (!have_origin) {
      origin = Eigen::Vector3f(cloud.x[i], cloud.y[i], cloud.z[i]);
      have_origin = true;
    }
    const double x = cloud.x[i] - origin.x(), y = cloud.y[i] - origin.y(), z = cloud.z[i] - origin.z();
    m.n += 1;
    m.sx += x;
    m.sy += y;
    m.sz += z;
    m.sxx += x * x;
    m.sxy += x * y;
    m.sxz += x * z;
    m.syy += y * y;
    m.syz += y * z;
    m.szz += z * z;
  }
}

}  // namespace

bool fit_plane_least_squares(const PointCloud& cloud, const Indices& indices, Plane& plane) {
  detail::check_cloud(cloud, "fit_plane_least_squares: cloud");
  detail::check_indices(cloud, indices, "fit_plane_least_squares: indices");
  Moments m;
  Eigen::Vector3f origin;
  centred_moments(cloud, indices, [&](std::uint32_t i) { return detail::valid_point(cloud, i); }, m, origin);
  float rms = 0;
  return plane_from_moments(m, origin, plane, rms);
}

bool fit_plane_least_squares_near(const PointCloud& cloud, const Indices& indices, const Plane& near,
                                  float max_distance_m, Plane& plane, std::size_t& used, float& rms_m) {
  detail::check_cloud(cloud, "fit_plane_least_squares_near: cloud");
  detail::check_indices(cloud, indices, "fit_plane_least_squares_near: indices");
  Moments m;
  Eigen::Vector3f origin;
  // A NaN coordinate fails the comparison: invalid points are never near.
  centred_moments(cloud, indices, [&](std::uint32_t i) {
    return std::fabs(near.signed_distance(cloud.x[i], cloud.y[i], cloud.z[i])) <= max_distance_m;
  }, m, origin);
  Plane fitted;
  float rms = 0;
  if (!plane_from_moments(m, origin, fitted, rms)) return false;
  plane = fitted;
  used = static_cast<std::size_t>(m.n);
  rms_m = rms;
  return true;
}

// ---- removal ------------------------------------------------------------------------------------

namespace {

// The plane is an input of remove_plane, not a parameter: checked here, not in PlaneRemovalParams.
void check_plane(const Plane& plane) {
  detail::require(plane.normal.allFinite() && std::isfinite(plane.d) && std::fabs(plane.normal.norm() - 1.0f) < 1e-3f,
                  "remove_plane: plane must have a finite unit normal and a finite d");
}

void split(const PointCloud& cloud, const std::uint32_t* idx, std::size_t n, const Plane& plane,
           const PlaneRemovalParams& p, PlaneRemovalResult& out) {
  const float t = static_cast<float>(p.distance_m);
  const float hmax = p.max_height_m > 3.0e38 ? INFINITY : static_cast<float>(p.max_height_m);
  const bool below = p.keep_below;
  const float nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z(), d = plane.d;
  const float* X = cloud.x.data();
  const float* Y = cloud.y.data();
  const float* Z = cloud.z.data();
  // An infinite coordinate makes the distance infinite or NaN: such a point is invalid, never on the
  // plane nor kept (with the default max_height_m = inf, +inf once passed as "above the plane").
  const auto finite = [](float dist) { return dist - dist == 0.0f; };
  // Classifies [from, to) into the two outputs with branch-free compaction; returns the counts.
  // Blocks of 1024: the class of every point in a loop that vectorises on contiguous input (bit 0:
  // on the plane, bit 1: kept), then the two branch-free compactions.
  const auto classify = [&](std::size_t from, std::size_t to, std::uint32_t* on, std::uint32_t* rest, std::size_t& kon,
                            std::size_t& krest, std::size_t& kvalid) {
    alignas(64) std::uint8_t cls[1024];
    for (std::size_t b = from; b < to; b += 1024) {
      const std::size_t len = std::min(to, b + 1024) - b;
      if (idx) {
        for (std::size_t j = 0; j < len; ++j) {
          const std::uint32_t i = idx[b + j];
          const float dist = nx * X[i] + ny * Y[i] + nz * Z[i] + d;  // NaN for invalid points: neither
          const bool is_on = std::fabs(dist) <= t;
          const bool is_rest = finite(dist) & (((dist > t) & (dist <= hmax)) | (below & (dist < -t)));
          cls[j] = static_cast<std::uint8_t>((is_on ? 1u : 0u) | (is_rest ? 2u : 0u) | (finite(dist) ? 4u : 0u));
        }
      } else {
        const float* xb = X + b;
        const float* yb = Y + b;
        const float* zb = Z + b;
        for (std::size_t j = 0; j < len; ++j) {
          const float dist = nx * xb[j] + ny * yb[j] + nz * zb[j] + d;
          const bool is_on = std::fabs(dist) <= t;
          const bool is_rest = finite(dist) & (((dist > t) & (dist <= hmax)) | (below & (dist < -t)));
          cls[j] = static_cast<std::uint8_t>((is_on ? 1u : 0u) | (is_rest ? 2u : 0u) | (finite(dist) ? 4u : 0u));
        }
      }
      for (std::size_t j = 0; j < len; ++j) {
        const std::uint32_t i = idx ? idx[b + j] : static_cast<std::uint32_t>(b + j);
        on[kon] = i;
        kon += cls[j] & 1u;
        rest[krest] = i;
        krest += (cls[j] >> 1) & 1u;
        kvalid += cls[j] >> 2;
      }
    }
  };
  const std::size_t chunks = detail::chunk_count(n, kPlanePointsPerChunk);
  // Classified into scratch buffers that only ever grow (resizing the outputs up to n every frame
  // would zero-fill them), then copied out: the copies are only as long as the results.
  Indices& on_buf = scratch::indices(3);
  Indices& rest_buf = scratch::indices(4);
  if (on_buf.size() < n) on_buf.resize(n);
  if (rest_buf.size() < n) rest_buf.resize(n);
  std::size_t kon = 0, krest = 0, valid = 0;
  if (p.threads <= 1 || chunks <= 1) {
    classify(0, n, on_buf.data(), rest_buf.data(), kon, krest, valid);
  } else {
    // Each chunk classifies into its own slice of the outputs; the slices are then packed in order.
    std::vector<std::size_t> con(chunks), crest(chunks), cvalid(chunks);
    detail::parallel_chunks(chunks, p.threads, [&](std::size_t c) {
      const std::size_t from = c * kPlanePointsPerChunk, to = std::min(n, from + kPlanePointsPerChunk);
      std::size_t a = 0, b = 0, e = 0;
      classify(from, to, on_buf.data() + from, rest_buf.data() + from, a, b, e);
      con[c] = a;
      crest[c] = b;
      cvalid[c] = e;
    });
    for (std::size_t c = 0; c < chunks; ++c) valid += cvalid[c];
    for (std::size_t c = 0; c < chunks; ++c) {
      const std::size_t from = c * kPlanePointsPerChunk;
      std::copy_n(on_buf.begin() + static_cast<std::ptrdiff_t>(from), con[c], on_buf.begin() + static_cast<std::ptrdiff_t>(kon));
      std::copy_n(rest_buf.begin() + static_cast<std::ptrdiff_t>(from), crest[c], rest_buf.begin() + static_cast<std::ptrdiff_t>(krest));
      kon += con[c];
      krest += crest[c];
    }
  }
  out.plane.assign(on_buf.begin(), on_buf.begin() + static_cast<std::ptrdiff_t>(kon));
  out.rest.assign(rest_buf.begin(), rest_buf.begin() + static_cast<std::ptrdiff_t>(krest));
  out.dropped = valid - kon - krest;  // valid points below the plane or above max_height_m
  if (out.rest.empty()) {
    out.reason = Reason::nothing_found;
    out.message = "remove_plane: no point off the plane (" + std::to_string(kon) + " on it, " +
                  std::to_string(out.dropped) + " dropped)";
  } else {
    out.reason = Reason::ok;
    out.message.clear();
  }
}

}  // namespace

void PlaneRemovalParams::validate() const { validate("PlaneRemovalParams"); }

void PlaneRemovalParams::validate(const std::string& path) const {
  detail::check_finite_non_negative(distance_m, path, "distance_m");
  detail::check_field(!std::isnan(max_height_m) && max_height_m >= distance_m, path, "max_height_m",
                      ">= distance_m (" + detail::num(distance_m) + ")", detail::num(max_height_m));
  detail::check_threads(threads, path);
}

PlaneRemovalResult remove_plane(const PointCloud& cloud, const Plane& plane, const PlaneRemovalParams& params) {
  params.validate();
  check_plane(plane);
  detail::check_cloud(cloud, "remove_plane: cloud");
  PlaneRemovalResult out;
  split(cloud, nullptr, cloud.size(), plane, params, out);
  return out;
}

void remove_plane(const PointCloud& cloud, const Plane& plane, const PlaneRemovalParams& params, PlaneRemovalResult& out) {
  params.validate();
  check_plane(plane);
  detail::check_cloud(cloud, "remove_plane: cloud");
  split(cloud, nullptr, cloud.size(), plane, params, out);
}

void remove_plane(const PointCloud& cloud, const Indices& indices, const Plane& plane, const PlaneRemovalParams& params,
                  PlaneRemovalResult& out) {
  params.validate();
  check_plane(plane);
  detail::check_cloud(cloud, "remove_plane: cloud");
  detail::check_indices(cloud, indices, "remove_plane: indices");
  split(cloud, indices.data(), indices.size(), plane, params, out);
}

}  // namespace pose6d::segment
