#include "detail.hpp"

#include <numeric>

namespace pose6d::segment {

const char* to_string(Reason reason) {
  switch (reason) {
    case Reason::ok: return "ok";
    case Reason::too_few_points: return "too few points";
    case Reason::no_plane_found: return "no plane found";
    case Reason::nothing_found: return "nothing found";
  }
  return "unknown";
}

namespace detail {

void check_cloud(const PointCloud& cloud, const char* what) {
  require(cloud.y.size() == cloud.x.size() && cloud.z.size() == cloud.x.size(),
          std::string(what) + ": x, y and z must have the same size");
}

void check_indices(const PointCloud& cloud, const Indices& indices, const char* what) {
  const std::size_t n = cloud.size();
  for (std::uint32_t i : indices) {
    if (i >= n) {
      throw InvalidArgument(std::string(what) + ": index " + std::to_string(i) + " is out of range (cloud has " +
                            std::to_string(n) + " points)");
    }
  }
}

void valid_indices(const PointCloud& cloud, Indices& out) {
  const std::size_t n = cloud.size();
  out.resize(n);
  std::size_t k = 0;
  const float* x = cloud.x.data();
  const float* y = cloud.y.data();
  const float* z = cloud.z.data();
  for (std::size_t i = 0; i < n; ++i) {
    out[k] = static_cast<std::uint32_t>(i);
    // Branch-free compaction: NaN/inf fail x - x == 0.
    k += ((x[i] - x[i]) == 0.0f) & ((y[i] - y[i]) == 0.0f) & ((z[i] - z[i]) == 0.0f);
  }
  out.resize(k);
}

double focal_for(const PointCloud& cloud, const NeighbourhoodParams& p) {
  if (p.focal_px > 0.0) return p.focal_px;
  const double f = estimate_focal_px(cloud);
  // A cloud that is organised but not from a pinhole camera: fall back to a typical 640x480 sensor.
  return f > 0.0 ? f : 525.0;
}

static void sort_ring(std::vector<int>& du, std::vector<int>& dv, std::size_t from) {
  std::vector<std::size_t> order(du.size() - from);
  std::iota(order.begin(), order.end(), from);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return du[a] * du[a] + dv[a] * dv[a] < du[b] * du[b] + dv[b] * dv[b];
  });
  std::vector<int> u2, v2;
  for (std::size_t o : order) {
    u2.push_back(du[o]);
    v2.push_back(dv[o]);
  }
  std::copy(u2.begin(), u2.end(), du.begin() + static_cast<std::ptrdiff_t>(from));
  std::copy(v2.begin(), v2.end(), dv.begin() + static_cast<std::ptrdiff_t>(from));
}

void WindowOffsets::build(int max_ring) {
  du.clear();
  dv.clear();
  ring_end.assign(1, 0);
  for (int r = 1; r <= max_ring; ++r) {
    const std::size_t from = du.size();
    for (int y = -r; y <= r; ++y) {
      for (int x = -r; x <= r; ++x) {
        if (std::max(std::abs(x), std::abs(y)) != r) continue;
        du.push_back(x);
        dv.push_back(y);
      }
    }
    sort_ring(du, dv, from);
    ring_end.push_back(du.size());
  }
}

void WindowOffsets::build_forward(int max_ring) {
  du.clear();
  dv.clear();
  ring_end.assign(1, 0);
  for (int r = 1; r <= max_ring; ++r) {
    const std::size_t from = du.size();
    for (int y = 0; y <= r; ++y) {
      for (int x = -r; x <= r; ++x) {
        if (std::max(std::abs(x), std::abs(y)) != r) continue;
        if (y == 0 && x <= 0) continue;
        du.push_back(x);
        dv.push_back(y);
      }
    }
    sort_ring(du, dv, from);
    ring_end.push_back(du.size());
  }
}

std::uint64_t HashGrid::key(std::int32_t ix, std::int32_t iy, std::int32_t iz) {
  const auto bias = [](std::int32_t v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(v) + (1 << 20)) & 0x1FFFFFu; };
  return (bias(ix) << 42) | (bias(iy) << 21) | bias(iz);
}

std::size_t HashGrid::slot(std::uint64_t k) const { return static_cast<std::size_t>(splitmix64(k)) & mask_; }

void HashGrid::build(const PointCloud& cloud, const Indices& indices, float cell_m) {
  inv_cell_ = 1.0f / cell_m;
  const std::size_t n = indices.size();
  std::size_t table = 16;
  while (table < 2 * n) table <<= 1;
  mask_ = table - 1;
  table_keys_.assign(table, ~0ull);
  table_cells_.assign(table, -1);
  coords_.clear();
  cell_of_.resize(n);
  std::vector<std::size_t> counts;
  const auto coord = [&](float v) {
    float c = std::floor(v * inv_cell_);
    c = std::min(std::max(c, -1048576.0f), 1048575.0f);
    return static_cast<std::int32_t>(c);
  };
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint32_t i = indices[p];
    const std::int32_t ix = coord(cloud.x[i]), iy = coord(cloud.y[i]), iz = coord(cloud.z[i]);
    const std::uint64_t k = key(ix, iy, iz);
    std::size_t s = slot(k);
    while (table_cells_[s] >= 0 && table_keys_[s] != k) s = (s + 1) & mask_;
    if (table_cells_[s] < 0) {
      table_keys_[s] = k;
      table_cells_[s] = static_cast<std::int64_t>(counts.size());
      counts.push_back(0);
      coords_.push_back(ix);
      coords_.push_back(iy);
      coords_.push_back(iz);
    }
    const auto c = static_cast<std::uint32_t>(table_cells_[s]);
    cell_of_[p] = c;
    ++counts[c];
  }
  cell_start_.assign(counts.size() + 1, 0);
  for (std::size_t c = 0; c < counts.size(); ++c) cell_start_[c + 1] = cell_start_[c] + counts[c];
  std::vector<std::size_t> cursor(cell_start_.begin(), cell_start_.end() - 1);
  order_.resize(n);
  for (std::size_t p = 0; p < n; ++p) order_[cursor[cell_of_[p]]++] = static_cast<std::uint32_t>(p);
}

std::int64_t HashGrid::find(std::int32_t ix, std::int32_t iy, std::int32_t iz) const {
  if (table_cells_.empty()) return -1;
  if (ix < -1048576 || ix > 1048575 || iy < -1048576 || iy > 1048575 || iz < -1048576 || iz > 1048575) return -1;
  const std::uint64_t k = key(ix, iy, iz);
  std::size_t s = slot(k);
  while (table_cells_[s] >= 0) {
    if (table_keys_[s] == k) return table_cells_[s];
    s = (s + 1) & mask_;
  }
  return -1;
}

void project_for_grid(const PointCloud& cloud, const Indices& indices, OrganisedProjection& out) {
  ProjectionParams params;
  params.pixel_density = 1.0;
  organise_by_projection(cloud, indices, params, out);
  if (!out.ok()) return;
  // Points that share their pixel with another: few on a depth camera's grid.
  std::size_t projected = 0, shown = 0;
  for (std::uint32_t pix : out.pixel_of) projected += pix != OrganisedProjection::kNone ? 1u : 0u;
  for (std::uint32_t s : out.source) shown += s != OrganisedProjection::kNone ? 1u : 0u;
  if (projected > 0 && static_cast<double>(projected - shown) > 0.1 * static_cast<double>(projected)) {
    params.pixel_density = 0.7;
    organise_by_projection(cloud, indices, params, out);
  }
}

void sort_clusters(std::vector<Indices>& clusters, std::size_t count) {
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (clusters[a].size() != clusters[b].size()) return clusters[a].size() > clusters[b].size();
    return clusters[a].front() < clusters[b].front();
  });
  std::vector<Indices> sorted(count);
  for (std::size_t k = 0; k < count; ++k) sorted[k].swap(clusters[order[k]]);
  for (std::size_t k = 0; k < count; ++k) clusters[k].swap(sorted[k]);
}

}  // namespace detail
}  // namespace pose6d::segment
