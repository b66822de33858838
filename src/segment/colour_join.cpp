// Joining the pieces of a cluster whose colours agree across the boundary the crease cut
// (colour_join.hpp; SurfaceBreakParams::join_same_colour says why and with which defaults).
//
// Every 4-adjacent pair of pixels of one cluster whose pieces differ, and which touch (within
// max_gap), is a boundary edge; so is a pair of clustered pixels of different pieces (of any
// cluster) on one row or column with only pixels without depth between them, at most join_hole_px
// of them, within join_max_hole_m in space: the D435 leaves such a hole beside every occluding edge
// (the far side of a small cylinder standing on a larger one, the channel of an I-beam lying on its
// side), which DBSCAN does not bridge. From each such edge the pixels 1..join_band_px away,
// straight across the boundary, give colour samples to their own piece's side of that pair of
// pieces, as long as they stay in that piece. Per pair, each side's per-channel median is its colour; the pair is
// joined when both medians are bright enough to have a hue, the angle between them as RGB vectors
// is small (shading scales all three channels alike) and their brightness ratio is bounded.
// Joins are transitive (a union-find over the pieces).
#include "colour_join.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "detail.hpp"
#include "union_find.hpp"

namespace pose6d::segment::detail {
namespace {

// A side needs this many samples to be judged (a boundary of a pixel or two is no evidence).
constexpr std::size_t kColourJoinMinSamples = 8;
// A median whose largest channel is below this (of 255) has no reliable hue: dark pixels are
// mostly sensor noise and the rounding of small values.
constexpr double kColourJoinMinBrightness = 24.0;

// The colour samples of both sides of one boundary, the smaller piece id's side first.
struct BoundarySamples {
  std::array<std::vector<std::uint32_t>, 2> side;
};

// The per-channel median of packed colours (upper median for an even count).
std::array<double, 3> colour_join_median(std::vector<std::uint32_t>& colours) {
  std::array<double, 3> m{};
  std::vector<std::uint8_t> channel(colours.size());
  for (int c = 0; c < 3; ++c) {
    for (std::size_t i = 0; i < colours.size(); ++i) {
      const std::uint32_t x = colours[i];
      channel[i] = c == 0 ? red(x) : c == 1 ? green(x) : blue(x);
    }
    const auto mid = channel.begin() + static_cast<std::ptrdiff_t>(channel.size() / 2);
    std::nth_element(channel.begin(), mid, channel.end());
    m[static_cast<std::size_t>(c)] = *mid;
  }
  return m;
}

// Whether two median colours agree (SurfaceBreakParams::join_*).
bool colours_agree(const std::array<double, 3>& a, const std::array<double, 3>& b, const SurfaceBreakParams& params) {
  const double max_a = std::max({a[0], a[1], a[2]}), max_b = std::max({b[0], b[1], b[2]});
  if (max_a < kColourJoinMinBrightness || max_b < kColourJoinMinBrightness) return false;
  const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  const double angle = std::acos(std::clamp(dot / (na * nb), -1.0, 1.0));
  if (angle > params.join_max_colour_angle_rad) return false;
  return std::max(na, nb) <= params.join_max_brightness_ratio * std::min(na, nb);
}

}  // namespace

void join_pieces_by_colour(const PointCloud& cloud, const PieceGrid& grid, const SurfaceBreakParams& params,
                           std::size_t piece_count, std::vector<std::int32_t>& piece) {
  const auto at = [&grid](int u, int v) -> std::int32_t {
    if (u < 0 || v < 0 || u >= grid.width || v >= grid.height) return -1;
    return grid.position_at[static_cast<std::ptrdiff_t>(v) * grid.width + u];
  };
  const auto distance2 = [&grid](std::size_t p, std::size_t q) {
    const float dx = grid.xyz[3 * p] - grid.xyz[3 * q], dy = grid.xyz[3 * p + 1] - grid.xyz[3 * q + 1];
    const float dz = grid.xyz[3 * p + 2] - grid.xyz[3 * q + 2];
    return dx * dx + dy * dy + dz * dz;
  };
  const auto touching = [&](std::size_t p, std::size_t q) { return distance2(p, q) <= grid.max_gap2_m2; };
  // Samples of one side: from position `from` (in piece `own`) onwards along (du, dv), pixels
  // 1..band away, while they stay in the piece.
  const int band = params.join_band_px;
  const auto sample_side = [&](std::size_t from, int du, int dv, std::vector<std::uint32_t>& out) {
    const std::int32_t own = piece[from];
    const int u = grid.uv[2 * from], v = grid.uv[2 * from + 1];
    for (int j = 1; j <= band; ++j) {
      const std::int32_t r = at(u + du * j, v + dv * j);
      if (r < 0 || piece[static_cast<std::size_t>(r)] != own) break;
      out.push_back(cloud.rgba[grid.point[r]]);
    }
  };

  // The clustered point across a hole from position p along (du, dv): past 1 to join_hole_px
  // pixels without depth, within join_max_hole_m of p; -1 for none.
  const float hole2 = static_cast<float>(params.join_max_hole_m * params.join_max_hole_m);
  const auto across_hole = [&](std::size_t p, int du, int dv) -> std::int32_t {
    const int u = grid.uv[2 * p], v = grid.uv[2 * p + 1];
    for (int j = 1; j <= params.join_hole_px + 1; ++j) {
      const int x = u + du * j, y = v + dv * j;
      if (x >= grid.width || y >= grid.height) return -1;
      const std::int32_t r = at(x, y);
      if (r >= 0) return j > 1 && distance2(p, static_cast<std::size_t>(r)) <= hole2 ? r : -1;
      if (valid_point(cloud, static_cast<std::uint32_t>(y * grid.width + x))) return -1;  // a measured surface
    }
    return -1;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, BoundarySamples> boundaries;
  for (std::size_t p = 0; p < grid.count; ++p) {
    const int u = grid.uv[2 * p], v = grid.uv[2 * p + 1];
    for (int e = 0; e < 2; ++e) {
      const int du = e == 0 ? 1 : 0, dv = e == 0 ? 0 : 1;
      std::int32_t q = at(u + du, v + dv);
      if (q >= 0) {  // a neighbour: another piece of the same cluster, touching
        if (grid.cluster[q] != grid.cluster[p] || piece[static_cast<std::size_t>(q)] == piece[p]) continue;
        if (!touching(p, static_cast<std::size_t>(q))) continue;
      } else {  // a hole or another surface: across a hole only, to a piece of any cluster
        q = across_hole(p, du, dv);
        if (q < 0 || piece[static_cast<std::size_t>(q)] == piece[p]) continue;
      }
      const std::int32_t a = piece[p], b = piece[static_cast<std::size_t>(q)];
      BoundarySamples& s = boundaries[{std::min(a, b), std::max(a, b)}];
      // p's side looks back (-e), q's side onwards (+e).
      sample_side(p, -du, -dv, s.side[a < b ? 0 : 1]);
      sample_side(static_cast<std::size_t>(q), du, dv, s.side[a < b ? 1 : 0]);
    }
  }

  std::vector<std::int32_t> parent;
  UnionFind sets(parent, piece_count);
  bool joined = false;
  for (auto& [pair, samples] : boundaries) {
    if (samples.side[0].size() < kColourJoinMinSamples || samples.side[1].size() < kColourJoinMinSamples) continue;
    if (colours_agree(colour_join_median(samples.side[0]), colour_join_median(samples.side[1]), params)) {
      joined |= sets.unite(static_cast<std::uint32_t>(pair.first), static_cast<std::uint32_t>(pair.second));
    }
  }
  if (!joined) return;
  for (std::size_t p = 0; p < grid.count; ++p) {
    piece[p] = static_cast<std::int32_t>(sets.find(static_cast<std::uint32_t>(piece[p])));
  }
}

}  // namespace pose6d::segment::detail
