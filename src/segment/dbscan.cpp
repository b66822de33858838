#include <numeric>

#include "detail.hpp"
#include "pose6d/segment/cluster.hpp"
#include "scratch.hpp"
#include "union_find.hpp"

namespace pose6d::segment {
namespace {

constexpr std::size_t kDbscanPointsPerChunk = 4096;

// Collects the labelled input positions into clusters (dropping those below min_cluster_points),
// sorts them and reports noise.
void gather(const Indices& indices, const std::vector<std::int32_t>& label, std::size_t clusters,
            std::size_t min_cluster_points, Clusters& out) {
  const std::size_t n = indices.size();
  std::vector<std::size_t> size(clusters, 0);
  for (std::size_t p = 0; p < n; ++p)
    if (label[p] >= 0) ++size[static_cast<std::size_t>(label[p])];
  std::vector<std::int32_t> remap(clusters, -1);
  std::size_t kept = 0;
  for (std::size_t c = 0; c < clusters; ++c)
    if (size[c] >= std::max<std::size_t>(1, min_cluster_points)) remap[c] = static_cast<std::int32_t>(kept++);
  if (out.clusters.size() < kept) out.clusters.resize(kept);
  for (std::size_t c = 0; c < kept; ++c) out.clusters[c].clear();
  out.noise.clear();
  for (std::size_t c = 0, k = 0; c < clusters; ++c)
    if (remap[c] >= 0) out.clusters[k++].reserve(size[c]);
  for (std::size_t p = 0; p < n; ++p) {
    const std::int32_t l = label[p] >= 0 ? remap[static_cast<std::size_t>(label[p])] : -1;
    if (l >= 0) {
      out.clusters[static_cast<std::size_t>(l)].push_back(indices[p]);
    } else {
      out.noise.push_back(indices[p]);
    }
  }
  const bool ascending = std::is_sorted(indices.begin(), indices.end());
  if (!ascending) {
    for (std::size_t c = 0; c < kept; ++c) std::sort(out.clusters[c].begin(), out.clusters[c].end());
    std::sort(out.noise.begin(), out.noise.end());
  }
  out.clusters.resize(kept);
  detail::sort_clusters(out.clusters, kept);
}

void dbscan_organised(const PointCloud& cloud, const Indices& indices, const DbscanParams& params,
                      std::vector<std::int32_t>& label, std::size_t& clusters) {
  const std::size_t n = indices.size();
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  // Raw pointers in locals: stores through the byte buffers below may alias anything, and would
  // otherwise make the compiler reload every vector's data pointer after each store.
  const float* X = cloud.x.data();
  const float* Y = cloud.y.data();
  const float* Z = cloud.z.data();
  const std::uint32_t* I = indices.data();
  std::int32_t* pos = scratch::position_image(cloud.size()).data();
  for (std::size_t p = 0; p < n; ++p)
    if (detail::valid_point(cloud, I[p])) pos[I[p]] = static_cast<std::int32_t>(p);
  const int cap = params.neighbourhood.max_window_px;
  detail::WindowOffsets win, fwd;
  win.build(cap);
  fwd.build_forward(cap);
  const std::vector<std::ptrdiff_t> win_off = detail::linear_offsets(win, cloud.width);
  const std::vector<std::ptrdiff_t> fwd_off = detail::linear_offsets(fwd, cloud.width);
  const std::size_t n_win = win_off.size(), n_fwd = fwd_off.size();
  const float eps2 = static_cast<float>(params.eps_m * params.eps_m);
  const auto min_pts = static_cast<std::size_t>(params.min_points);
  std::uint8_t* core = scratch::bytes(0, n).data();
  const std::size_t chunks = detail::chunk_count(n, kDbscanPointsPerChunk);
  const detail::PixelOf pixel(cloud.width);
  // The positions of the window's neighbours of pixel i (-1: none), bounds-checked only near the
  // image border.
  const auto gather_window = [&](std::uint32_t i, const detail::WindowOffsets& w, const std::vector<std::ptrdiff_t>& off,
                                 std::int32_t* out_q) {
    const int v = pixel.v(i), u = pixel.u(i, v);
    const std::size_t m = off.size();
    if (u >= cap && v >= cap && u < W - cap && v < H - cap) {
      const std::int32_t* P = pos + i;
      for (std::size_t o = 0; o < m; ++o) out_q[o] = P[off[o]];
    } else {
      for (std::size_t o = 0; o < m; ++o) {
        const int uu = u + w.du[o], vv = v + w.dv[o];
        out_q[o] = (uu < 0 || vv < 0 || uu >= W || vv >= H) ? -1 : pos[static_cast<std::ptrdiff_t>(i) + off[o]];
      }
    }
  };

  // Core points: at least min_points points (itself included) within eps in the window.
  detail::parallel_chunks(chunks, params.threads, [&](std::size_t c) {
    const std::size_t from = c * kDbscanPointsPerChunk, to = std::min(n, from + kDbscanPointsPerChunk);
    std::int32_t nq[detail::kMaxWindowOffsets];
    for (std::size_t p = from; p < to; ++p) {
      const std::uint32_t i = I[p];
      std::uint8_t is_core = 0;
      if (pos[i] == static_cast<std::int32_t>(p)) {  // else invalid (or a repeated index)
        gather_window(i, win, win_off, nq);
        const float xi = X[i], yi = Y[i], zi = Z[i];
        std::size_t count = 1;
        for (std::size_t o = 0; o < n_win && count < min_pts; ++o) {
          if (nq[o] < 0) continue;
          const std::uint32_t j = I[nq[o]];
          const float dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
          count += dx * dx + dy * dy + dz * dz <= eps2 ? 1u : 0u;
        }
        is_core = count >= min_pts ? 1 : 0;
      }
      core[p] = is_core;
    }
  });

  // Clusters: connected components of core points within eps of each other.
  UnionFind uf(scratch::ints(0, n), n);
  {
    std::int32_t nq[detail::kMaxWindowOffsets];
    for (std::size_t p = 0; p < n; ++p) {
      if (!core[p]) continue;
      const std::uint32_t i = I[p];
      gather_window(i, fwd, fwd_off, nq);
      const float xi = X[i], yi = Y[i], zi = Z[i];
      std::uint32_t root = uf.find(static_cast<std::uint32_t>(p));
      for (std::size_t o = 0; o < n_fwd; ++o) {
        const std::int32_t q = nq[o];
        if (q < 0 || !core[q]) continue;
        const std::uint32_t j = I[q];
        const float dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
        if (dx * dx + dy * dy + dz * dz > eps2) continue;
        const std::uint32_t rq = uf.find(static_cast<std::uint32_t>(q));
        if (rq != root) {
          uf.unite(root, rq);
          root = std::min(root, rq);
        }
      }
    }
  }
  label.assign(n, -1);
  std::int32_t* L = label.data();
  std::vector<std::int32_t>& root_label = scratch::ints(1, n);
  std::fill(root_label.begin(), root_label.end(), -1);
  clusters = 0;
  for (std::size_t p = 0; p < n; ++p) {
    if (!core[p]) continue;
    const std::uint32_t r = uf.find(static_cast<std::uint32_t>(p));
    if (root_label[r] < 0) root_label[r] = static_cast<std::int32_t>(clusters++);
    L[p] = root_label[r];
  }

  // Border points: the cluster of the nearest core point within eps (ties: the smaller position).
  detail::parallel_chunks(chunks, params.threads, [&](std::size_t c) {
    const std::size_t from = c * kDbscanPointsPerChunk, to = std::min(n, from + kDbscanPointsPerChunk);
    std::int32_t nq[detail::kMaxWindowOffsets];
    for (std::size_t p = from; p < to; ++p) {
      const std::uint32_t i = I[p];
      if (core[p] || pos[i] != static_cast<std::int32_t>(p)) continue;
      gather_window(i, win, win_off, nq);
      const float xi = X[i], yi = Y[i], zi = Z[i];
      float best = eps2;
      std::int32_t best_p = -1;
      for (std::size_t o = 0; o < n_win; ++o) {
        const std::int32_t q = nq[o];
        if (q < 0 || !core[q]) continue;
        const std::uint32_t j = I[q];
        const float dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
        const float d = dx * dx + dy * dy + dz * dz;
        if (d < best || (d == best && (best_p < 0 || q < best_p))) {
          best = d;
          best_p = q;
        }
      }
      if (best_p >= 0) L[p] = L[best_p];
    }
  });
  for (std::size_t p = 0; p < n; ++p) pos[I[p]] = -1;
}

void dbscan_grid(const PointCloud& cloud, const Indices& indices, const DbscanParams& params,
                 std::vector<std::int32_t>& label, std::size_t& clusters) {
  const std::size_t n = indices.size();
  Indices& valid = scratch::indices(0);
  Indices& vpos = scratch::indices(1);
  valid.clear();
  vpos.clear();
  for (std::size_t p = 0; p < n; ++p) {
    if (!detail::valid_point(cloud, indices[p])) continue;
    valid.push_back(indices[p]);
    vpos.push_back(static_cast<std::uint32_t>(p));
  }
  const std::size_t nv = valid.size();
  // Cells of eps / sqrt(3) (a hair less, against rounding): any two points of a cell are within eps,
  // and every eps-neighbour lies within two cells in each axis.
  const float eps = static_cast<float>(params.eps_m);
  const float eps2 = eps * eps;
  detail::HashGrid grid;
  grid.build(cloud, valid, eps / 1.7320508f * 0.9999f);
  const std::size_t cells = grid.cells();
  const auto min_pts = static_cast<std::size_t>(params.min_points);
  std::vector<std::uint8_t>& core = scratch::bytes(0, nv);
  const auto& order = grid.order();
  const auto& cell_of = grid.cell_of();

  // Neighbour cells of a cell: offsets in [-2, 2]^3 (all 125; the pair test does the rest).
  const auto for_neighbour_cells = [&](std::size_t c, auto&& f) {
    const std::int32_t cx = grid.cx(c), cy = grid.cy(c), cz = grid.cz(c);
    for (int dz = -2; dz <= 2; ++dz)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          const std::int64_t nc = grid.find(cx + dx, cy + dy, cz + dz);
          if (nc >= 0 && !f(static_cast<std::size_t>(nc), dx, dy, dz)) return;
        }
  };

  detail::parallel_chunks(detail::chunk_count(nv, kDbscanPointsPerChunk), params.threads, [&](std::size_t ch) {
    const std::size_t from = ch * kDbscanPointsPerChunk, to = std::min(nv, from + kDbscanPointsPerChunk);
    for (std::size_t k = from; k < to; ++k) {
      const std::size_t c = cell_of[k];
      if (grid.end(c) - grid.begin(c) >= min_pts) {
        core[k] = 1;
        continue;
      }
      const std::uint32_t i = valid[k];
      std::size_t count = 0;  // counts the point itself too (distance 0)
      for_neighbour_cells(c, [&](std::size_t nc, int, int, int) {
        for (std::size_t e = grid.begin(nc); e < grid.end(nc) && count < min_pts; ++e)
          if (detail::dist2(cloud, i, valid[order[e]]) <= eps2) ++count;
        return count < min_pts;
      });
      core[k] = count >= min_pts ? 1 : 0;
    }
  });

  // Union of cells: all core points of a cell are connected; two cells are when some pair of their
  // core points is within eps.
  std::vector<std::uint8_t>& cell_core = scratch::bytes(1, cells);
  std::fill(cell_core.begin(), cell_core.end(), 0);
  for (std::size_t k = 0; k < nv; ++k)
    if (core[k]) cell_core[cell_of[k]] = 1;
  UnionFind uf(scratch::ints(0, cells), cells);
  for (std::size_t c = 0; c < cells; ++c) {
    if (!cell_core[c]) continue;
    for_neighbour_cells(c, [&](std::size_t nc, int dx, int dy, int dz) {
      const bool forward = dz > 0 || (dz == 0 && (dy > 0 || (dy == 0 && dx > 0)));
      if (!forward || !cell_core[nc]) return true;
      if (uf.find(static_cast<std::uint32_t>(c)) == uf.find(static_cast<std::uint32_t>(nc))) return true;
      for (std::size_t a = grid.begin(c); a < grid.end(c); ++a) {
        const std::uint32_t ka = order[a];
        if (!core[ka]) continue;
        for (std::size_t b = grid.begin(nc); b < grid.end(nc); ++b) {
          const std::uint32_t kb = order[b];
          if (core[kb] && detail::dist2(cloud, valid[ka], valid[kb]) <= eps2) {
            uf.unite(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(nc));
            return true;
          }
        }
      }
      return true;
    });
  }
  label.assign(n, -1);
  std::vector<std::int32_t>& root_label = scratch::ints(1, cells);
  std::fill(root_label.begin(), root_label.end(), -1);
  clusters = 0;
  for (std::size_t k = 0; k < nv; ++k) {
    if (!core[k]) continue;
    const std::uint32_t r = uf.find(cell_of[k]);
    if (root_label[r] < 0) root_label[r] = static_cast<std::int32_t>(clusters++);
    label[vpos[k]] = root_label[r];
  }
  // Border points: the nearest core point within eps (ties: the earlier input position).
  detail::parallel_chunks(detail::chunk_count(nv, kDbscanPointsPerChunk), params.threads, [&](std::size_t ch) {
    const std::size_t from = ch * kDbscanPointsPerChunk, to = std::min(nv, from + kDbscanPointsPerChunk);
    for (std::size_t k = from; k < to; ++k) {
      if (core[k]) continue;
      const std::uint32_t i = valid[k];
      float best = eps2;
      std::int64_t best_k = -1;
      for_neighbour_cells(cell_of[k], [&](std::size_t nc, int, int, int) {
        for (std::size_t e = grid.begin(nc); e < grid.end(nc); ++e) {
          const std::uint32_t k2 = order[e];
          if (!core[k2]) continue;
          const float d = detail::dist2(cloud, i, valid[k2]);
          if (d < best || (d == best && (best_k < 0 || k2 < best_k))) {
            best = d;
            best_k = k2;
          }
        }
        return true;
      });
      if (best_k >= 0) label[vpos[k]] = label[vpos[static_cast<std::size_t>(best_k)]];
    }
  });
}

}  // namespace

void DbscanParams::validate() const { validate("DbscanParams"); }

void DbscanParams::validate(const std::string& path) const {
  detail::check_finite_positive(eps_m, path, "eps_m");
  detail::check_at_least(min_points, 1, path, "min_points");
  neighbourhood.validate(path + ".neighbourhood");
  detail::check_threads(threads, path);
}

void dbscan(const PointCloud& cloud, const Indices& indices, const DbscanParams& params, Clusters& out) {
  params.validate();
  detail::check_cloud(cloud, "dbscan: cloud");
  detail::check_indices(cloud, indices, "dbscan: indices");
  out.noise.clear();
  if (indices.empty()) {
    out.clusters.clear();
    out.reason = Reason::too_few_points;
    out.message = "dbscan: no input points";
    return;
  }
  std::vector<std::int32_t>& label = scratch::ints(2, 0);
  std::size_t clusters = 0;
  if (detail::use_organised(cloud, params.neighbourhood)) {
    dbscan_organised(cloud, indices, params, label, clusters);
  } else {
    dbscan_grid(cloud, indices, params, label, clusters);
  }
  gather(indices, label, clusters, params.min_cluster_points, out);
  if (out.clusters.empty()) {
    out.reason = Reason::nothing_found;
    out.message = "dbscan: no cluster of at least " + std::to_string(std::max<std::size_t>(1, params.min_cluster_points)) +
                  " points (eps " + detail::num(params.eps_m) + " m, min_points " + std::to_string(params.min_points) + ")";
  } else {
    out.reason = Reason::ok;
    out.message.clear();
  }
}

Clusters dbscan(const PointCloud& cloud, const Indices& indices, const DbscanParams& params) {
  Clusters out;
  dbscan(cloud, indices, params, out);
  return out;
}

}  // namespace pose6d::segment
