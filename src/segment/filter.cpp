#include "pose6d/segment/filter.hpp"

#include "detail.hpp"
#include "scratch.hpp"

namespace pose6d::segment {
namespace {

constexpr std::size_t kFilterPointsPerChunk = 4096;

}  // namespace

void RadiusFilterParams::validate() const { validate("RadiusFilterParams"); }

void RadiusFilterParams::validate(const std::string& path) const {
  detail::check_finite_positive(radius_m, path, "radius_m");
  detail::check_at_least(min_neighbours, 0, path, "min_neighbours");
  neighbourhood.validate(path + ".neighbourhood");
  detail::check_threads(threads, path);
}

void radius_filter(const PointCloud& cloud, const Indices& indices, const RadiusFilterParams& params,
                   RadiusFilterResult& out) {
  params.validate();
  detail::check_cloud(cloud, "radius_filter: cloud");
  detail::check_indices(cloud, indices, "radius_filter: indices");
  out.kept.clear();
  out.removed.clear();
  const std::size_t n = indices.size();
  if (n == 0) {
    out.reason = Reason::too_few_points;
    out.message = "radius_filter: no input points";
    return;
  }
  const float r2 = static_cast<float>(params.radius_m * params.radius_m);
  const auto need = static_cast<std::size_t>(params.min_neighbours);
  std::vector<std::uint8_t>& keep = scratch::bytes(0, n);

  if (detail::use_organised(cloud, params.neighbourhood)) {
    // Membership image of the input points; cleared again below.
    std::vector<std::uint8_t>& member = scratch::member_image(cloud.size());
    for (std::uint32_t i : indices) member[i] = detail::valid_point(cloud, i) ? 1 : 0;
    const double f = detail::focal_for(cloud, params.neighbourhood);
    const int cap = params.neighbourhood.max_window_px;
    detail::WindowOffsets win;
    win.build(cap);
    const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
    detail::parallel_chunks(detail::chunk_count(n, kFilterPointsPerChunk), params.threads, [&](std::size_t c) {
      const std::size_t from = c * kFilterPointsPerChunk, to = std::min(n, from + kFilterPointsPerChunk);
      for (std::size_t p = from; p < to; ++p) {
        const std::uint32_t i = indices[p];
        if (!member[i]) {
          keep[p] = 0;
          continue;
        }
        if (need == 0) {
          keep[p] = 1;
          continue;
        }
        const int u = static_cast<int>(i % cloud.width), v = static_cast<int>(i / cloud.width);
        const int w = detail::window_for(params.radius_m, f, cloud.z[i], cap);
        std::size_t count = 0;
        const std::size_t end = win.ring_end[static_cast<std::size_t>(w)];
        for (std::size_t o = 0; o < end && count < need; ++o) {
          const int uu = u + win.du[o], vv = v + win.dv[o];
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const std::uint32_t q = static_cast<std::uint32_t>(vv * W + uu);
          if (member[q] && detail::dist2(cloud, i, q) <= r2) ++count;
        }
        keep[p] = count >= need ? 1 : 0;
      }
    });
    for (std::uint32_t i : indices) member[i] = 0;
  } else {
    // Valid input points in a grid of cells of the radius: the 27 cells around a point hold all
    // its neighbours within the radius.
    Indices& valid = scratch::indices(0);
    valid.clear();
    std::vector<std::uint32_t>& pos_of_valid = scratch::indices(1);
    pos_of_valid.clear();
    for (std::size_t p = 0; p < n; ++p) {
      keep[p] = 0;
      if (detail::valid_point(cloud, indices[p])) {
        valid.push_back(indices[p]);
        pos_of_valid.push_back(static_cast<std::uint32_t>(p));
      }
    }
    detail::HashGrid grid;
    grid.build(cloud, valid, static_cast<float>(params.radius_m));
    const std::size_t nv = valid.size();
    detail::parallel_chunks(detail::chunk_count(nv, kFilterPointsPerChunk), params.threads, [&](std::size_t c) {
      const std::size_t from = c * kFilterPointsPerChunk, to = std::min(nv, from + kFilterPointsPerChunk);
      for (std::size_t k = from; k < to; ++k) {
        const std::uint32_t i = valid[k];
        std::size_t count = 0;
        if (need > 0) {
          const std::size_t cell = grid.cell_of()[k];
          const std::int32_t cx = grid.cx(cell), cy = grid.cy(cell), cz = grid.cz(cell);
          // The point's own cell first (where its neighbours mostly are), then the other 26.
          for (int cell_k = 0; cell_k < 27 && count < need; ++cell_k) {
            const int o = cell_k == 0 ? 13 : (cell_k <= 13 ? cell_k - 1 : cell_k);
            const int dx = o % 3 - 1, dy = (o / 3) % 3 - 1, dz = o / 9 - 1;
            const std::int64_t nc = cell_k == 0 ? static_cast<std::int64_t>(cell) : grid.find(cx + dx, cy + dy, cz + dz);
            if (nc < 0) continue;
            const auto cc = static_cast<std::size_t>(nc);
            for (std::size_t e = grid.begin(cc); e < grid.end(cc) && count < need; ++e) {
              const std::uint32_t k2 = grid.order()[e];
              if (k2 != k && detail::dist2(cloud, i, valid[k2]) <= r2) ++count;
            }
          }
        }
        keep[pos_of_valid[k]] = count >= need ? 1 : 0;
      }
    });
  }
  for (std::size_t p = 0; p < n; ++p) (keep[p] ? out.kept : out.removed).push_back(indices[p]);
  if (out.kept.empty()) {
    out.reason = Reason::nothing_found;
    out.message = "radius_filter: no point has " + std::to_string(need) + " neighbours within " +
                  detail::num(params.radius_m) + " m";
  } else {
    out.reason = Reason::ok;
    out.message.clear();
  }
}

RadiusFilterResult radius_filter(const PointCloud& cloud, const Indices& indices, const RadiusFilterParams& params) {
  RadiusFilterResult out;
  radius_filter(cloud, indices, params, out);
  return out;
}

}  // namespace pose6d::segment
