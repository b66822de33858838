// Joining the parts of a surface that an occluder cut in two (cluster.hpp, merge_occluded_parts).
#include <Eigen/Core>

#include "detail.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/plane.hpp"
#include "scratch.hpp"
#include "union_find.hpp"

namespace pose6d::segment {
namespace {

// Cosine of the largest angle between the two parts' dominant planes (10 degrees).
constexpr float kMaxNormalCos = 0.98480775f;

struct Part {
  Plane plane;
  bool has_plane = false;
};

// Pixel centroid (u, v) of the points of `cluster` within `dist` of `plane`, and their count.
std::size_t on_plane(const PointCloud& c, const Indices& cluster, const Plane& plane, float dist, double& cu, double& cv) {
  std::size_t n = 0;
  double su = 0, sv = 0;
  for (std::uint32_t i : cluster) {
    if (std::fabs(plane.signed_distance(c.x[i], c.y[i], c.z[i])) > dist) continue;
    su += i % c.width;
    sv += i / c.width;
    ++n;
  }
  if (n > 0) {
    cu = su / static_cast<double>(n);
    cv = sv / static_cast<double>(n);
  }
  return n;
}

// Merges on an organised cloud; `labels` holds per pixel the cluster id (-1 elsewhere).
void merge_organised(const PointCloud& cloud, const std::vector<Indices>& clusters, const std::vector<std::int32_t>& labels,
                     const OcclusionMergeParams& params, UnionFind& uf) {
  const std::size_t k = clusters.size();
  const float dist = static_cast<float>(params.plane_distance_m);
  const float margin = static_cast<float>(params.occluder_margin_m);
  std::vector<Part> parts(k);
  PlaneFitParams fp;
  fp.distance_threshold_m = params.plane_distance_m;
  fp.sample_size = 1000;
  fp.max_iterations = 200;
  fp.min_inlier_fraction = 0.0;
  for (std::size_t a = 0; a < k; ++a) {
    if (clusters[a].size() < params.min_plane_points) continue;
    fp.seed = detail::stream_seed(params.seed, 21, a);
    const PlaneFitResult r = fit_plane(cloud, clusters[a], fp);
    if (!r.ok()) continue;
    parts[a].plane = r.plane;
    parts[a].has_plane = true;
  }
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  for (std::size_t a = 0; a < k; ++a) {
    for (std::size_t b = a + 1; b < k; ++b) {
      if (uf.find(static_cast<std::uint32_t>(a)) == uf.find(static_cast<std::uint32_t>(b))) continue;
      // The shared plane: a's or b's dominant plane, holding enough points of both.
      bool found = false;
      double ua = 0, va = 0, ub = 0, vb = 0;
      Plane plane;
      // Both dominant planes must agree in orientation: a plane that merely slices a curved part
      // can hold a fair share of it.
      if (!parts[a].has_plane || !parts[b].has_plane ||
          std::fabs(parts[a].plane.normal.dot(parts[b].plane.normal)) < kMaxNormalCos) {
        continue;
      }
      for (int which = 0; which < 2 && !found; ++which) {
        const Part& p = parts[which == 0 ? a : b];
        const std::size_t na = on_plane(cloud, clusters[a], p.plane, dist, ua, va);
        const std::size_t nb = on_plane(cloud, clusters[b], p.plane, dist, ub, vb);
        const auto enough = [&](std::size_t on, std::size_t all) {
          return on >= params.min_plane_points && static_cast<double>(on) >= params.min_plane_fraction * static_cast<double>(all);
        };
        if (enough(na, clusters[a].size()) && enough(nb, clusters[b].size())) {
          found = true;
          plane = p.plane;
        }
      }
      if (!found) continue;
      // Walk the image line between the two on-plane centroids.
      const int u0 = static_cast<int>(std::lround(ua)), v0 = static_cast<int>(std::lround(va));
      const int u1 = static_cast<int>(std::lround(ub)), v1 = static_cast<int>(std::lround(vb));
      const int steps = std::max(std::abs(u1 - u0), std::abs(v1 - v0));
      std::size_t hiding = 0;
      bool behind = false;
      for (int t = 0; t <= steps && !behind; ++t) {
        const double f = steps == 0 ? 0.0 : static_cast<double>(t) / steps;
        const int u = static_cast<int>(std::lround(u0 + f * (u1 - u0))), v = static_cast<int>(std::lround(v0 + f * (v1 - v0)));
        if (u < 0 || v < 0 || u >= W || v >= H) continue;
        const std::size_t pix = static_cast<std::size_t>(v) * cloud.width + static_cast<std::size_t>(u);
        const std::int32_t l = labels[pix];
        if (l == static_cast<std::int32_t>(a) || l == static_cast<std::int32_t>(b)) continue;
        const float x = cloud.x[pix], y = cloud.y[pix], z = cloud.z[pix];
        if (!std::isfinite(x) || !std::isfinite(y) || !(z > 0.0f)) continue;
        // Depth of the plane along this pixel's ray (x / z, y / z, 1).
        const float denom = plane.normal.x() * x / z + plane.normal.y() * y / z + plane.normal.z();
        if (std::fabs(denom) < 1e-6f) continue;
        const float zp = -plane.d / denom;
        if (z < zp - margin) {
          ++hiding;
        } else if (z > zp + std::max(dist, margin)) {
          behind = true;
        }
      }
      if (!behind && hiding >= params.min_occluder_pixels) uf.unite(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b));
    }
  }
}

}  // namespace

void OcclusionMergeParams::validate() const { validate("OcclusionMergeParams"); }

void OcclusionMergeParams::validate(const std::string& path) const {
  detail::check_finite_positive(plane_distance_m, path, "plane_distance_m");
  detail::check_finite_positive(occluder_margin_m, path, "occluder_margin_m");
  neighbourhood.validate(path + ".neighbourhood");
}

void merge_occluded_parts(const PointCloud& cloud, const Clusters& in, const OcclusionMergeParams& params, Clusters& out) {
  params.validate();
  detail::check_cloud(cloud, "merge_occluded_parts: cloud");
  for (const Indices& c : in.clusters) detail::check_indices(cloud, c, "merge_occluded_parts: cluster");
  const std::size_t k = in.clusters.size();
  std::vector<std::int32_t> storage;
  UnionFind uf(storage, k);
  if (detail::use_organised(cloud, params.neighbourhood)) {
    std::vector<std::int32_t>& labels = scratch::position_image(cloud.size());
    for (std::size_t c = 0; c < k; ++c)
      for (std::uint32_t i : in.clusters[c]) labels[i] = static_cast<std::int32_t>(c);
    merge_organised(cloud, in.clusters, labels, params, uf);
    for (const Indices& c : in.clusters)
      for (std::uint32_t i : c) labels[i] = -1;
  } else {
    // On the virtual grid of every clustered and noise point; clusters become lists of pixels.
    Indices pts;
    std::vector<std::int32_t> cluster_of;
    for (std::size_t c = 0; c < k; ++c)
      for (std::uint32_t i : in.clusters[c]) {
        pts.push_back(i);
        cluster_of.push_back(static_cast<std::int32_t>(c));
      }
    for (std::uint32_t i : in.noise) {
      pts.push_back(i);
      cluster_of.push_back(-1);
    }
    OrganisedProjection proj;
    detail::project_for_grid(cloud, pts, proj);
    if (proj.ok()) {
      std::vector<std::int32_t> labels(proj.source.size(), -1);
      std::vector<Indices> pixel_clusters(k);
      for (std::size_t pix = 0; pix < proj.source.size(); ++pix) {
        const std::uint32_t s = proj.source[pix];
        if (s == OrganisedProjection::kNone || cluster_of[s] < 0) continue;
        labels[pix] = cluster_of[s];
        pixel_clusters[static_cast<std::size_t>(cluster_of[s])].push_back(static_cast<std::uint32_t>(pix));
      }
      merge_organised(proj.cloud, pixel_clusters, labels, params, uf);
    }
  }
  std::vector<Indices> merged(k);
  for (std::size_t c = 0; c < k; ++c) {
    Indices& m = merged[uf.find(static_cast<std::uint32_t>(c))];
    m.insert(m.end(), in.clusters[c].begin(), in.clusters[c].end());
  }
  std::size_t count = 0;
  for (std::size_t c = 0; c < k; ++c) {
    if (merged[c].empty()) continue;
    std::sort(merged[c].begin(), merged[c].end());
    if (c != count) merged[count].swap(merged[c]);
    ++count;
  }
  merged.resize(count);
  detail::sort_clusters(merged, count);
  if (&out != &in) {
    out.noise = in.noise;
    out.reason = in.reason;
    out.message = in.message;
  }
  out.clusters.swap(merged);
}

}  // namespace pose6d::segment
