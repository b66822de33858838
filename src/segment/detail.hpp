#pragma once
// Internals shared by the segment stage's sources: input checks, deterministic chunked
// parallelism, seeded generators, and the two neighbourhood searches (organised pixel window,
// unorganised hash grid). Not installed.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/neighbourhood.hpp"
#include "pose6d/segment/types.hpp"
#include "param_checks.hpp"

namespace pose6d::segment::detail {

// ---- input checks: InvalidArgument naming the input ---------------------------------------------
// (Parameter structs check themselves: Params::validate(), param_checks.hpp; num() is there too.)

inline void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument(what);
}
inline void require_threads(int threads, const char* name) {
  require(threads >= 1, std::string(name) + " must be >= 1, got " + std::to_string(threads));
}

// ---- deterministic parallelism -----------------------------------------------------------------

// Runs f(chunk) for chunk in [0, chunks) on up to `threads` threads (the caller's included).
// Work is split in chunks whose boundaries do not depend on the thread count, and every chunk
// writes only its own outputs, so results are bit-identical for any thread count. The first
// exception thrown by a chunk is rethrown here.
template <typename F>
void parallel_chunks(std::size_t chunks, int threads, F&& f) {
  const std::size_t workers = std::min<std::size_t>(chunks, threads < 1 ? 1u : static_cast<std::size_t>(threads));
  if (workers <= 1) {
    for (std::size_t c = 0; c < chunks; ++c) f(c);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto run = [&] {
    for (;;) {
      const std::size_t c = next.fetch_add(1);
      if (c >= chunks) return;
      try {
        f(c);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// Number of chunks of `chunk` items covering n items.
inline std::size_t chunk_count(std::size_t n, std::size_t chunk) { return (n + chunk - 1) / chunk; }

// ---- seeded generators: one stream per (seed, purpose, chunk), never shared --------------------

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
inline std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t purpose, std::uint64_t chunk) {
  return splitmix64(splitmix64(splitmix64(seed) ^ purpose) ^ chunk);
}

// ---- point access ------------------------------------------------------------------------------

inline bool valid_point(const PointCloud& c, std::uint32_t i) {
  return std::isfinite(c.x[i]) && std::isfinite(c.y[i]) && std::isfinite(c.z[i]);
}
inline float dist2(const PointCloud& c, std::uint32_t a, std::uint32_t b) {
  const float dx = c.x[a] - c.x[b], dy = c.y[a] - c.y[b], dz = c.z[a] - c.z[b];
  return dx * dx + dy * dy + dz * dz;
}
// Throws InvalidArgument when an index is out of range (names the caller's argument).
void check_indices(const PointCloud& cloud, const Indices& indices, const char* what);
// All valid points, ascending.
void valid_indices(const PointCloud& cloud, Indices& out);
// Checks the cloud's arrays agree (x, y, z the same size; width * height = size when organised).
void check_cloud(const PointCloud& cloud, const char* what);

// ---- organised window search -------------------------------------------------------------------

// The organised path is taken when the cloud has rows and the caller allows it.
inline bool use_organised(const PointCloud& c, const NeighbourhoodParams& p) {
  return p.use_organisation && c.height > 1 && c.width > 0 &&
         static_cast<std::size_t>(c.width) * c.height == c.size();
}

// The stack buffers of the window searches hold kMaxWindowOffsets, enough for the largest window
// NeighbourhoodParams::validate() accepts (max_window_px = 15: 31 x 31 pixels).
constexpr std::size_t kMaxWindowOffsets = 31 * 31;

// Pixel offsets of a window, grouped in Chebyshev rings 1..max_ring, each ring ordered by
// distance from the centre (so early-exit searches look at the nearest pixels first).
struct WindowOffsets {
  std::vector<int> du, dv;
  std::vector<std::size_t> ring_end;  // offsets of rings 1..r are [0, ring_end[r])
  void build(int max_ring);
  // Only the "forward" half (dv > 0, or dv == 0 and du > 0) of every ring: each unordered pair
  // of pixels appears once.
  void build_forward(int max_ring);
};

// Half-window (pixels) covering a ball of radius r at depth z, in [1, cap].
inline int window_for(double radius_m, double focal_px, float z, int cap) {
  if (!(z > 0.0f)) return cap;
  const double w = std::ceil(radius_m * focal_px / static_cast<double>(z));
  if (!(w < cap)) return cap;
  return w < 1.0 ? 1 : static_cast<int>(w);
}

// Pixel (u, v) of index i of a row-major image of width w without an integer division per point:
// (i + 0.5) / w in double precision is never within 1e-5 of an integer (w < 2^16), far beyond its
// rounding error, so the truncation is exact.
struct PixelOf {
  std::uint32_t width;
  double inv_width;
  explicit PixelOf(std::uint32_t w) : width(w), inv_width(1.0 / static_cast<double>(w)) {}
  int v(std::uint32_t i) const { return static_cast<int>((static_cast<double>(i) + 0.5) * inv_width); }
  int u(std::uint32_t i, int v) const { return static_cast<int>(i - static_cast<std::uint32_t>(v) * width); }
};

// Linear offsets (dv * width + du) of a set of window offsets.
inline std::vector<std::ptrdiff_t> linear_offsets(const WindowOffsets& w, std::uint32_t width) {
  std::vector<std::ptrdiff_t> off(w.du.size());
  for (std::size_t o = 0; o < off.size(); ++o)
    off[o] = static_cast<std::ptrdiff_t>(w.dv[o]) * static_cast<std::ptrdiff_t>(width) + w.du[o];
  return off;
}

// The focal length used for an organised search: the caller's, or estimated once.
double focal_for(const PointCloud& cloud, const NeighbourhoodParams& p);

// ---- unorganised hash grid ---------------------------------------------------------------------

// Points (a subset of a cloud) bucketed in cubic cells; the cells' points are stored contiguously
// (CSR), in input order within a cell, and cells are numbered in order of first appearance, so
// everything is deterministic.
class HashGrid {
 public:
  void build(const PointCloud& cloud, const Indices& indices, float cell_m);
  // Cell id of integer cell coordinates, or -1.
  std::int64_t find(std::int32_t ix, std::int32_t iy, std::int32_t iz) const;
  std::int32_t cell_coord(float v) const { return static_cast<std::int32_t>(std::floor(v * inv_cell_)); }
  std::size_t cells() const { return cell_start_.empty() ? 0 : cell_start_.size() - 1; }
  // Points of cell c as positions into `indices` given to build: [begin, end) of order().
  std::size_t begin(std::size_t c) const { return cell_start_[c]; }
  std::size_t end(std::size_t c) const { return cell_start_[c + 1]; }
  const std::vector<std::uint32_t>& order() const { return order_; }  // positions into indices
  const std::vector<std::uint32_t>& cell_of() const { return cell_of_; }  // per position
  std::int32_t cx(std::size_t c) const { return coords_[3 * c]; }
  std::int32_t cy(std::size_t c) const { return coords_[3 * c + 1]; }
  std::int32_t cz(std::size_t c) const { return coords_[3 * c + 2]; }

 private:
  static std::uint64_t key(std::int32_t ix, std::int32_t iy, std::int32_t iz);
  std::size_t slot(std::uint64_t k) const;
  float inv_cell_ = 1.0f;
  std::vector<std::uint64_t> table_keys_;
  std::vector<std::int64_t> table_cells_;
  std::size_t mask_ = 0;
  std::vector<std::int32_t> coords_;
  std::vector<std::size_t> cell_start_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> cell_of_;
};

// Projects the points of an unorganised cloud onto a virtual grid for the surface operations: the
// sensor's own grid (pixel density 1) when the points lie on one, else a coarser one (0.7) so that
// surfaces have no holes. `out.ok()` is false when fewer than 3 points are in front of the origin.
void project_for_grid(const PointCloud& cloud, const Indices& indices, OrganisedProjection& out);

// ---- results -----------------------------------------------------------------------------------

// Sorts clusters largest first (ties: smaller first index first); each cluster must be ascending.
void sort_clusters(std::vector<Indices>& clusters, std::size_t count);

}  // namespace pose6d::segment::detail
