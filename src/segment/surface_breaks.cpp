// Splitting clusters where the surface breaks (cluster.hpp, split_surface_breaks).
//
// On the organised grid every point gets a normal from its neighbours s pixels away (s covers
// normal_radius_m at the point's depth; one-sided differences where a side is missing). The edge
// between two 4-adjacent pixels p, q = p + e is judged from the normals at a = p - s e and
// b = q + s e, which do not share support, and from the positions of a and b (about 2 s pixels
// apart, so that the sensor's noise does not decide): the crease is convex when
// (n_a - n_b) . (x_a - x_b) > 0 (the criterion of [LCCP]), concave otherwise,
// and a concave crease whose normals differ by more than concave_angle_rad cuts the edge. Edges that
// cannot be judged (no normal on a side) and edges longer than max_gap_m are cut too. A crease thus
// cuts a band about 2 s pixels wide; the band falls apart into small pieces, which are given back
// to the large pieces they touch (breadth-first from all large pieces at once), so that no point is
// lost and the seam is shared out between the objects on either side.
//
// Unorganised clouds are first given a pixel grid by organise_by_projection (one viewpoint at the
// origin, as for a depth camera's cloud whose NaNs were dropped); every point then takes the piece
// of its pixel.
//
// With colour (SurfaceBreakParams::use_colour), the same judging pair also decides a colour cut: a
// large colour difference between a and b, with a weaker crease or a step between them.
// With colour and SurfaceBreakParams::join_same_colour, pieces of one cluster whose colours agree
// on either side of their shared boundary are joined again last (colour_join.cpp): one object of one
// material cut at the crease where one part stands on another.
#include <Eigen/Geometry>
#include <cmath>
#include <deque>

#include "colour_join.hpp"
#include "detail.hpp"
#include "pose6d/segment/cluster.hpp"
#include "scratch.hpp"
#include "union_find.hpp"

namespace pose6d::segment {
namespace {

constexpr std::size_t kBreaksPointsPerChunk = 4096;
constexpr int kMaxNormalStep = 8;  // pixels

// The organised split of `clusters` (lists of pixels of `cloud`) into pieces, appended to `result`
// (unsorted; a piece never holds pixels of two clusters).
void split_organised(const PointCloud& cloud, const std::vector<Indices>& clusters, const SurfaceBreakParams& params,
                     double focal, std::vector<Indices>& result) {
  const std::size_t N = cloud.size();
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  // Per pixel: its position among the clustered points (-1 elsewhere); per position: the cluster.
  std::vector<std::int32_t>& pos_of = scratch::position_image(N);
  Indices& pts = scratch::indices(2);
  pts.clear();
  std::vector<std::int32_t>& pos_cluster = scratch::ints(5, 0);
  pos_cluster.clear();
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    for (std::uint32_t i : clusters[k]) {
      if (!detail::valid_point(cloud, i) || pos_of[i] >= 0) continue;
      pos_of[i] = static_cast<std::int32_t>(pts.size());
      pts.push_back(i);
      pos_cluster.push_back(static_cast<std::int32_t>(k));
    }
  }
  const std::size_t n = pts.size();
  const float gap2 = static_cast<float>(params.max_gap_m * params.max_gap_m);
  // Raw pointers in locals (byte stores below may alias anything; see dbscan.cpp), and each
  // point's coordinates by position.
  const std::int32_t* POS = pos_of.data();
  const std::int32_t* PC = pos_cluster.data();
  const std::uint32_t* PTS = pts.data();
  std::vector<float>& coords = scratch::floats(2, 3 * n);
  float* XYZ = coords.data();
  std::vector<std::int32_t>& uv = scratch::ints(3, 2 * n);
  std::int32_t* UV = uv.data();
  {
    const detail::PixelOf pixel(cloud.width);
    for (std::size_t p = 0; p < n; ++p) {
      const std::uint32_t i = PTS[p];
      XYZ[3 * p] = cloud.x[i];
      XYZ[3 * p + 1] = cloud.y[i];
      XYZ[3 * p + 2] = cloud.z[i];
      UV[2 * p + 1] = pixel.v(i);
      UV[2 * p] = pixel.u(i, UV[2 * p + 1]);
    }
  }
  // The position of the point at pixel (u, v) when it belongs to cluster k, else -1.
  const auto at = [POS, PC, W, H](int u, int v, std::int32_t k) -> std::int32_t {
    if (u < 0 || v < 0 || u >= W || v >= H) return -1;
    const std::int32_t p = POS[static_cast<std::ptrdiff_t>(v) * W + u];
    return (p >= 0 && PC[p] == k) ? p : -1;
  };
  const auto point = [XYZ](std::int32_t p) {
    return Eigen::Vector3f(XYZ[3 * static_cast<std::ptrdiff_t>(p)], XYZ[3 * static_cast<std::ptrdiff_t>(p) + 1],
                           XYZ[3 * static_cast<std::ptrdiff_t>(p) + 2]);
  };
  const auto dist2 = [XYZ](std::size_t a, std::size_t b) {
    const float dx = XYZ[3 * a] - XYZ[3 * b], dy = XYZ[3 * a + 1] - XYZ[3 * b + 1], dz = XYZ[3 * a + 2] - XYZ[3 * b + 2];
    return dx * dx + dy * dy + dz * dz;
  };

  // Normals towards the sensor (NaN without support) and their steps.
  std::vector<std::uint8_t>& step = scratch::bytes(2, n);
  std::vector<float>& normals = scratch::floats(0, 3 * n);
  const std::size_t chunks = detail::chunk_count(n, kBreaksPointsPerChunk);
  detail::parallel_chunks(chunks, params.threads, [&](std::size_t ch) {
    const std::size_t from = ch * kBreaksPointsPerChunk, to = std::min(n, from + kBreaksPointsPerChunk);
    for (std::size_t p = from; p < to; ++p) {
      const std::int32_t k = PC[p];
      const int u = UV[2 * p], v = UV[2 * p + 1];
      const int s = detail::window_for(params.normal_radius_m, focal, XYZ[3 * p + 2], kMaxNormalStep);
      step[p] = static_cast<std::uint8_t>(s);
      normals[3 * p] = normals[3 * p + 1] = normals[3 * p + 2] = NAN;
      // A neighbour s pixels away counts when it is at most s * max_gap away in space.
      const float lim2 = gap2 * static_cast<float>(s * s);
      const Eigen::Vector3f P = point(static_cast<std::int32_t>(p));
      const auto tangent = [&](int du, int dv, Eigen::Vector3f& t) {
        const std::int32_t fa = at(u + du * s, v + dv * s, k), fb = at(u - du * s, v - dv * s, k);
        const bool ha = fa >= 0 && (point(fa) - P).squaredNorm() <= lim2;
        const bool hb = fb >= 0 && (point(fb) - P).squaredNorm() <= lim2;
        if (!ha && !hb) return false;
        t = (ha ? point(fa) : P) - (hb ? point(fb) : P);
        return true;
      };
      Eigen::Vector3f tu, tv;
      if (!tangent(1, 0, tu) || !tangent(0, 1, tv)) continue;
      Eigen::Vector3f nrm = tu.cross(tv);
      const float len = nrm.norm();
      if (!(len > 0.0f)) continue;
      nrm /= len;
      if (nrm.dot(P) > 0.0f) nrm = -nrm;
      normals[3 * p] = nrm.x();
      normals[3 * p + 1] = nrm.y();
      normals[3 * p + 2] = nrm.z();
    }
  });

  // Cut flags of the right (bit 0) and down (bit 1) edges.
  const float cos_concave = static_cast<float>(std::cos(params.concave_angle_rad));
  const bool use_colour = params.use_colour && cloud.has_color();
  const float cos_colour_crease = static_cast<float>(std::cos(params.colour_crease_rad));
  const auto colour_step = static_cast<float>(params.colour_step_m);
  const auto colour_diff2 = static_cast<float>(params.min_colour_difference * params.min_colour_difference);
  const auto colour_difference2 = [&cloud](std::uint32_t i, std::uint32_t j) {
    const std::uint32_t ci = cloud.rgba[i], cj = cloud.rgba[j];
    const float dr = static_cast<float>(red(ci)) - static_cast<float>(red(cj));
    const float dg = static_cast<float>(green(ci)) - static_cast<float>(green(cj));
    const float db = static_cast<float>(blue(ci)) - static_cast<float>(blue(cj));
    return dr * dr + dg * dg + db * db;
  };
  const auto has_normal = [&](std::int32_t p) { return p >= 0 && std::isfinite(normals[3 * static_cast<std::size_t>(p)]); };
  const auto is_cut = [&](std::size_t p, int du, int dv) {
    const std::int32_t k = PC[p];
    const int u = UV[2 * p], v = UV[2 * p + 1];
    const std::int32_t q = at(u + du, v + dv, k);
    if (q < 0) return false;  // no edge
    if (dist2(p, static_cast<std::size_t>(q)) > gap2) return true;
    // The judging pair, moving inwards where the cluster ends or a normal is missing.
    int s = step[p];
    std::int32_t a = -1, b = -1;
    for (; s >= 0; --s) {
      a = at(u - du * s, v - dv * s, k);
      b = at(u + du * (s + 1), v + dv * (s + 1), k);
      if (has_normal(a) && has_normal(b)) break;
    }
    if (s < 0) return true;  // cannot be judged: its pieces are given back below
    const float* na = &normals[3 * static_cast<std::size_t>(a)];
    const float* nb = &normals[3 * static_cast<std::size_t>(b)];
    const Eigen::Vector3f d = point(a) - point(b);
    const float convexity = (na[0] - nb[0]) * d.x() + (na[1] - nb[1]) * d.y() + (na[2] - nb[2]) * d.z();
    const float cosine = na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2];
    const bool concave = !(convexity > 0.0f);
    if (concave && cosine < cos_concave) return true;
    if (!use_colour) return false;
    // Colour with weaker geometric evidence (SurfaceBreakParams::use_colour).
    if (colour_difference2(PTS[a], PTS[b]) <= colour_diff2) return false;
    if (concave && cosine < cos_colour_crease) return true;
    const Eigen::Vector3f nva(na[0], na[1], na[2]), nvb(nb[0], nb[1], nb[2]);
    return std::min(std::abs(nva.dot(d)), std::abs(nvb.dot(d))) > colour_step;
  };
  std::vector<std::uint8_t>& cut = scratch::bytes(3, n);
  detail::parallel_chunks(chunks, params.threads, [&](std::size_t ch) {
    const std::size_t from = ch * kBreaksPointsPerChunk, to = std::min(n, from + kBreaksPointsPerChunk);
    for (std::size_t p = from; p < to; ++p)
      cut[p] = static_cast<std::uint8_t>((is_cut(p, 1, 0) ? 1u : 0u) | (is_cut(p, 0, 1) ? 2u : 0u));
  });

  // Pieces: components over the edges that were not cut.
  UnionFind uf(scratch::ints(4, 0), n);
  for (std::size_t p = 0; p < n; ++p) {
    const std::int32_t k = PC[p];
    const int u = UV[2 * p], v = UV[2 * p + 1];
    if (!(cut[p] & 1u)) {
      const std::int32_t q = at(u + 1, v, k);
      if (q >= 0) uf.unite(static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(q));
    }
    if (!(cut[p] & 2u)) {
      const std::int32_t q = at(u, v + 1, k);
      if (q >= 0) uf.unite(static_cast<std::uint32_t>(p), static_cast<std::uint32_t>(q));
    }
  }
  std::vector<std::int32_t>& piece = scratch::ints(6, n);
  std::vector<std::int32_t>& root_piece = scratch::ints(7, n);
  std::fill(root_piece.begin(), root_piece.end(), -1);
  std::vector<std::size_t> piece_size;
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint32_t r = uf.find(static_cast<std::uint32_t>(p));
    if (root_piece[r] < 0) {
      root_piece[r] = static_cast<std::int32_t>(piece_size.size());
      piece_size.push_back(0);
    }
    piece[p] = root_piece[r];
    ++piece_size[static_cast<std::size_t>(piece[p])];
  }

  // Small pieces go to the large piece that reaches them first, growing breadth-first from every
  // large piece at once through 4-adjacent points of the same cluster within max_gap.
  std::vector<std::int32_t>& owner = root_piece;  // no longer needed as such
  std::fill(owner.begin(), owner.end(), -1);
  std::deque<std::uint32_t> queue;
  for (std::size_t p = 0; p < n; ++p) {
    if (piece_size[static_cast<std::size_t>(piece[p])] >= params.min_piece_points) {
      owner[p] = piece[p];
      queue.push_back(static_cast<std::uint32_t>(p));
    }
  }
  static const int du4[4] = {1, -1, 0, 0}, dv4[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    const std::uint32_t p = queue.front();
    queue.pop_front();
    const int u = UV[2 * p], v = UV[2 * p + 1];
    for (int e = 0; e < 4; ++e) {
      const std::int32_t q = at(u + du4[e], v + dv4[e], PC[p]);
      if (q < 0 || owner[static_cast<std::size_t>(q)] >= 0) continue;
      if (dist2(p, static_cast<std::size_t>(q)) > gap2) continue;
      owner[static_cast<std::size_t>(q)] = owner[p];
      queue.push_back(static_cast<std::uint32_t>(q));
    }
  }
  // What no large piece reached: the cluster's largest piece takes it, and a cluster without a
  // large piece stays whole (its first piece takes everything).
  std::vector<std::int32_t> fallback(clusters.size(), -1);
  std::vector<std::size_t> fallback_size(clusters.size(), 0);
  for (std::size_t p = 0; p < n; ++p) {
    const auto c = static_cast<std::size_t>(pos_cluster[p]);
    const std::size_t size = piece_size[static_cast<std::size_t>(piece[p])];
    const bool large = size >= params.min_piece_points;
    if (fallback[c] < 0 || (large && size > fallback_size[c])) {
      fallback[c] = piece[p];
      fallback_size[c] = large ? size : 0;
    }
  }
  for (std::size_t p = 0; p < n; ++p) {
    if (owner[p] < 0) owner[p] = fallback[static_cast<std::size_t>(pos_cluster[p])];
  }
  // Pieces whose colours agree across their boundary are one object again (join_same_colour).
  if (params.join_same_colour && cloud.has_color()) {
    detail::PieceGrid grid;
    grid.position_at = POS;
    grid.cluster = PC;
    grid.point = PTS;
    grid.uv = UV;
    grid.xyz = XYZ;
    grid.width = W;
    grid.height = H;
    grid.count = n;
    grid.max_gap2_m2 = gap2;
    detail::join_pieces_by_colour(cloud, grid, params, piece_size.size(), owner);
  }
  const std::size_t base = result.size();
  result.resize(base + piece_size.size());
  for (std::size_t p = 0; p < n; ++p) result[base + static_cast<std::size_t>(owner[p])].push_back(pts[p]);
  for (std::uint32_t i : pts) pos_of[i] = -1;
}

// Drops empty pieces, sorts each piece and the list (largest first).
void finish(std::vector<Indices>& result, Clusters& out) {
  std::size_t count = 0;
  for (std::size_t k = 0; k < result.size(); ++k) {
    if (result[k].empty()) continue;
    if (!std::is_sorted(result[k].begin(), result[k].end())) std::sort(result[k].begin(), result[k].end());
    if (k != count) result[count].swap(result[k]);
    ++count;
  }
  result.resize(count);
  detail::sort_clusters(result, count);
  out.clusters.swap(result);
}

}  // namespace

void SurfaceBreakParams::validate() const { validate("SurfaceBreakParams"); }

void SurfaceBreakParams::validate(const std::string& path) const {
  detail::check_finite_positive(normal_radius_m, path, "normal_radius_m");
  // The upper bound is pi rounded up, so that a caller's M_PI (or std::acos(-1)) is accepted.
  detail::check_field(std::isfinite(concave_angle_rad) && concave_angle_rad > 0.0 && concave_angle_rad <= 3.14159266,
                      path, "concave_angle_rad", "in (0, pi]", detail::num(concave_angle_rad));
  detail::check_finite_positive(max_gap_m, path, "max_gap_m");
  if (use_colour) {
    detail::check_field(min_colour_difference >= 0.0, path, "min_colour_difference", ">= 0",
                        detail::num(min_colour_difference));
    detail::check_field(std::isfinite(colour_crease_rad) && colour_crease_rad > 0.0 && colour_crease_rad <= 3.14159266,
                        path, "colour_crease_rad", "in (0, pi]", detail::num(colour_crease_rad));
    detail::check_finite_positive(colour_step_m, path, "colour_step_m");
  }
  if (join_same_colour) {
    detail::check_field(std::isfinite(join_max_colour_angle_rad) && join_max_colour_angle_rad >= 0.0 &&
                            join_max_colour_angle_rad <= 3.14159266,
                        path, "join_max_colour_angle_rad", "in [0, pi]", detail::num(join_max_colour_angle_rad));
    detail::check_field(std::isfinite(join_max_brightness_ratio) && join_max_brightness_ratio >= 1.0, path,
                        "join_max_brightness_ratio", "finite and >= 1", detail::num(join_max_brightness_ratio));
    detail::check_field(join_band_px >= 1 && join_band_px <= 16, path, "join_band_px", "in [1, 16]",
                        std::to_string(join_band_px));
    detail::check_field(join_hole_px >= 0 && join_hole_px <= 16, path, "join_hole_px", "in [0, 16]",
                        std::to_string(join_hole_px));
    detail::check_finite_positive(join_max_hole_m, path, "join_max_hole_m");
  }
  neighbourhood.validate(path + ".neighbourhood");
  detail::check_threads(threads, path);
}

void split_surface_breaks(const PointCloud& cloud, const Clusters& in, const SurfaceBreakParams& params, Clusters& out) {
  params.validate();
  detail::check_cloud(cloud, "split_surface_breaks: cloud");
  for (const Indices& c : in.clusters) detail::check_indices(cloud, c, "split_surface_breaks: cluster");
  if (&out != &in) {
    out.noise = in.noise;
    out.reason = in.reason;
    out.message = in.message;
  }
  std::vector<Indices> result;
  if (detail::use_organised(cloud, params.neighbourhood)) {
    split_organised(cloud, in.clusters, params, detail::focal_for(cloud, params.neighbourhood), result);
    finish(result, out);
    return;
  }

  // Unorganised: the clustered points on a virtual pixel grid.
  Indices pts;
  std::vector<std::int32_t> pos_cluster;
  for (std::size_t k = 0; k < in.clusters.size(); ++k) {
    for (std::uint32_t i : in.clusters[k]) {
      pts.push_back(i);
      pos_cluster.push_back(static_cast<std::int32_t>(k));
    }
  }
  OrganisedProjection proj;
  detail::project_for_grid(cloud, pts, proj);
  if (!proj.ok()) {
    if (&out != &in) out.clusters = in.clusters;
    return;
  }
  constexpr std::uint32_t none = OrganisedProjection::kNone;
  std::vector<Indices> virtual_clusters(in.clusters.size());
  for (std::size_t pix = 0; pix < proj.source.size(); ++pix) {
    const std::uint32_t s = proj.source[pix];
    if (s != none) virtual_clusters[static_cast<std::size_t>(pos_cluster[s])].push_back(static_cast<std::uint32_t>(pix));
  }
  std::vector<Indices> pieces;
  split_organised(proj.cloud, virtual_clusters, params, proj.focal_px, pieces);
  // Pixel -> piece, piece -> cluster, and each cluster's largest piece (for points whose pixel
  // shows another cluster's point).
  std::vector<std::int32_t> piece_of_pixel(proj.source.size(), -1);
  std::vector<std::int32_t> piece_cluster(pieces.size(), -1);
  std::vector<std::int32_t> largest(in.clusters.size(), -1);
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    if (pieces[k].empty()) continue;
    const auto c = static_cast<std::size_t>(pos_cluster[proj.source[pieces[k].front()]]);
    piece_cluster[k] = static_cast<std::int32_t>(c);
    for (std::uint32_t pix : pieces[k]) piece_of_pixel[pix] = static_cast<std::int32_t>(k);
    if (largest[c] < 0 || pieces[static_cast<std::size_t>(largest[c])].size() < pieces[k].size()) {
      largest[c] = static_cast<std::int32_t>(k);
    }
  }
  result.resize(pieces.size() + in.clusters.size());
  for (std::size_t p = 0; p < pts.size(); ++p) {
    const std::uint32_t pix = proj.pixel_of[p];
    const std::int32_t c = pos_cluster[p];
    std::int32_t k = pix != none ? piece_of_pixel[pix] : -1;
    if (k < 0 || piece_cluster[static_cast<std::size_t>(k)] != c) k = largest[static_cast<std::size_t>(c)];
    // A cluster without a pixel of its own (every point hidden or behind the viewpoint) stays whole.
    const std::size_t slot = k >= 0 ? static_cast<std::size_t>(k) : pieces.size() + static_cast<std::size_t>(c);
    result[slot].push_back(pts[p]);
  }
  finish(result, out);
}

Clusters split_surface_breaks(const PointCloud& cloud, const Clusters& in, const SurfaceBreakParams& params) {
  Clusters out;
  split_surface_breaks(cloud, in, params, out);
  return out;
}

}  // namespace pose6d::segment
