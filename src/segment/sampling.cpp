#include "pose6d/segment/sampling.hpp"

#include <limits>

#include "detail.hpp"

namespace pose6d::segment {
namespace {

constexpr std::size_t kSamplingPointsPerChunk = 8192;
// The distance of a selected point: below every real distance (>= 0) and below Best's start (-1),
// so that a point is never selected twice. Without it, once every remaining point coincides with a
// selected one (duplicate points: all distances 0) the earliest position was selected again and
// again, though the selection is documented as min(count, inputs) of the given points.
constexpr float kSelected = -2.0f;

struct Best {
  float distance = -1.0f;
  std::uint32_t position = 0;
};

// Updates the distance to the selection for positions [from, to) with the newly selected point
// (px, py, pz) and returns the farthest of them (ties: the smallest position).
Best update_chunk(const float* x, const float* y, const float* z, float* mind, std::size_t from, std::size_t to,
                  float px, float py, float pz) {
  for (std::size_t k = from; k < to; ++k) {
    const float dx = x[k] - px, dy = y[k] - py, dz = z[k] - pz;
    const float d = dx * dx + dy * dy + dz * dz;
    mind[k] = d < mind[k] ? d : mind[k];
  }
  Best b;
  for (std::size_t k = from; k < to; ++k) {
    if (mind[k] > b.distance) {
      b.distance = mind[k];
      b.position = static_cast<std::uint32_t>(k);
    }
  }
  return b;
}

// A barrier for a fixed set of threads that spins briefly, then yields (the other core is shared).
class Barrier {
 public:
  explicit Barrier(std::size_t n) : n_(n) {}
  void wait() {
    const std::size_t gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_acq_rel);
      return;
    }
    for (int spin = 0; generation_.load(std::memory_order_acquire) == gen; ++spin) {
      if (spin > 64) std::this_thread::yield();
    }
  }

 private:
  std::size_t n_;
  std::atomic<std::size_t> arrived_{0};
  std::atomic<std::size_t> generation_{0};
};

}  // namespace

void FarthestPointParams::validate() const { validate("FarthestPointParams"); }

void FarthestPointParams::validate(const std::string& path) const {
  detail::check_field(count >= 1, path, "count", ">= 1", std::to_string(count));
  detail::check_threads(threads, path);
}

void farthest_point_sampling(const PointCloud& cloud, const Indices& indices, const FarthestPointParams& params,
                             FarthestPointResult& out) {
  params.validate();
  detail::check_cloud(cloud, "farthest_point_sampling: cloud");
  detail::check_indices(cloud, indices, "farthest_point_sampling: indices");
  out.indices.clear();
  out.last_distance_m = 0.0f;
  // The valid inputs as contiguous arrays.
  std::vector<std::uint32_t> src;
  src.reserve(indices.size());
  for (std::uint32_t i : indices)
    if (detail::valid_point(cloud, i)) src.push_back(i);
  const std::size_t n = src.size();
  if (n == 0) {
    out.reason = Reason::too_few_points;
    out.message = "farthest_point_sampling: no valid input point";
    return;
  }
  std::vector<float> x(n), y(n), z(n), mind(n, std::numeric_limits<float>::infinity());
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = cloud.x[src[k]];
    y[k] = cloud.y[src[k]];
    z[k] = cloud.z[src[k]];
  }
  const std::size_t count = std::min(params.count, n);
  out.indices.reserve(count);
  std::uint64_t s = detail::stream_seed(params.seed, 11, 0);
  std::size_t current = static_cast<std::size_t>(detail::splitmix64(s) % n);
  const std::size_t chunks = detail::chunk_count(n, kSamplingPointsPerChunk);
  std::vector<Best> chunk_best(chunks);
  const auto reduce = [&] {
    Best b;
    for (const Best& c : chunk_best)
      if (c.distance > b.distance) b = c;  // chunk order = position order: ties keep the earlier
    return b;
  };
  const std::size_t workers = std::min<std::size_t>(chunks, static_cast<std::size_t>(params.threads));
  // Threads pay only when a pass is long enough to hide the per-iteration synchronisation.
  if (workers <= 1 || n < 4 * kSamplingPointsPerChunk) {
    for (std::size_t it = 0; it < count; ++it) {
      out.indices.push_back(src[current]);
      mind[current] = kSelected;
      if (it + 1 == count) break;
      for (std::size_t c = 0; c < chunks; ++c)
        chunk_best[c] = update_chunk(x.data(), y.data(), z.data(), mind.data(), c * kSamplingPointsPerChunk,
                                     std::min(n, (c + 1) * kSamplingPointsPerChunk), x[current], y[current], z[current]);
      const Best b = reduce();
      out.last_distance_m = std::sqrt(b.distance);
      current = b.position;
    }
  } else {
    Barrier start(workers), finish(workers);
    std::atomic<bool> done{false};
    std::atomic<std::size_t> selected{current};
    const auto work = [&](std::size_t w) {
      const std::size_t cur = selected.load(std::memory_order_acquire);
      for (std::size_t c = w; c < chunks; c += workers)
        chunk_best[c] = update_chunk(x.data(), y.data(), z.data(), mind.data(), c * kSamplingPointsPerChunk,
                                     std::min(n, (c + 1) * kSamplingPointsPerChunk), x[cur], y[cur], z[cur]);
    };
    std::vector<std::thread> pool;
    for (std::size_t w = 1; w < workers; ++w) {
      pool.emplace_back([&, w] {
        for (;;) {
          start.wait();
          if (done.load(std::memory_order_acquire)) return;
          work(w);
          finish.wait();
        }
      });
    }
    for (std::size_t it = 0; it < count; ++it) {
      out.indices.push_back(src[current]);
      mind[current] = kSelected;  // before the barrier: the workers see it
      if (it + 1 == count) break;
      selected.store(current, std::memory_order_release);
      start.wait();
      work(0);
      finish.wait();
      const Best b = reduce();
      out.last_distance_m = std::sqrt(b.distance);
      current = b.position;
    }
    done.store(true, std::memory_order_release);
    start.wait();
    for (auto& t : pool) t.join();
  }
  out.reason = Reason::ok;
  out.message.clear();
}

FarthestPointResult farthest_point_sampling(const PointCloud& cloud, const Indices& indices,
                                            const FarthestPointParams& params) {
  FarthestPointResult out;
  farthest_point_sampling(cloud, indices, params, out);
  return out;
}

UnitSphereResult normalise_unit_sphere(const PointCloud& cloud, const Indices& indices) {
  detail::check_cloud(cloud, "normalise_unit_sphere: cloud");
  detail::check_indices(cloud, indices, "normalise_unit_sphere: indices");
  UnitSphereResult out;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::uint32_t i : indices) {
    if (!detail::valid_point(cloud, i)) continue;
    sum += Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    ++n;
  }
  if (n == 0) {
    out.reason = Reason::too_few_points;
    out.message = "normalise_unit_sphere: no valid input point";
    return out;
  }
  const Eigen::Vector3d mean = sum / static_cast<double>(n);
  double r2 = 0.0;
  for (std::uint32_t i : indices) {
    if (!detail::valid_point(cloud, i)) continue;
    r2 = std::max(r2, (Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]) - mean).squaredNorm());
  }
  out.centroid = mean.cast<float>();
  const double r = std::sqrt(r2);
  out.radius_m = static_cast<float>(r);
  if (!(r > 0.0)) {
    out.reason = Reason::too_few_points;
    out.message = "normalise_unit_sphere: all " + std::to_string(n) + " points coincide (radius 0)";
    return out;
  }
  PointCloud& p = out.points;
  p.x.reserve(n);
  p.y.reserve(n);
  p.z.reserve(n);
  const bool colour = cloud.has_color(), labels = cloud.has_labels();
  for (std::uint32_t i : indices) {
    if (!detail::valid_point(cloud, i)) continue;
    p.x.push_back(static_cast<float>((cloud.x[i] - mean.x()) / r));
    p.y.push_back(static_cast<float>((cloud.y[i] - mean.y()) / r));
    p.z.push_back(static_cast<float>((cloud.z[i] - mean.z()) / r));
    if (colour) p.rgba.push_back(cloud.rgba[i]);
    if (labels) p.label.push_back(cloud.label[i]);
  }
  p.width = static_cast<std::uint32_t>(p.x.size());
  p.height = 1;
  return out;
}

UnitSphereResult normalise_unit_sphere(const PointCloud& cloud) {
  Indices all(cloud.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  return normalise_unit_sphere(cloud, all);
}

}  // namespace pose6d::segment
