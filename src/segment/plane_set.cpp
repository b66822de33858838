#include "pose6d/segment/plane_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail.hpp"
#include "param_checks.hpp"

namespace pose6d::segment {

namespace {

// Andrew's monotone chain: the convex hull, counter-clockwise, without collinear points.
std::vector<Eigen::Vector2f> convex_hull(std::vector<Eigen::Vector2f> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  const auto cross = [](const Eigen::Vector2f& o, const Eigen::Vector2f& a, const Eigen::Vector2f& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2f> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

// The plane's 2-D frame: e1 along the camera's x projected onto the plane (z when x is nearly
// normal to it), origin the plane's point nearest the camera centre.
void plane_frame(const Plane& plane, PlaneExtent& e) {
  const Eigen::Vector3f n = plane.normal;
  Eigen::Vector3f x = Eigen::Vector3f::UnitX() - n.dot(Eigen::Vector3f::UnitX()) * n;
  if (x.norm() < 1e-3f) x = Eigen::Vector3f::UnitZ() - n.dot(Eigen::Vector3f::UnitZ()) * n;
  e.e1 = x.normalized();
  e.e2 = n.cross(e.e1);
  e.origin = -plane.d * n;
}

Eigen::Vector3f point_of(const PointCloud& c, std::uint32_t i) { return {c.x[i], c.y[i], c.z[i]}; }

// Whether pixel i lies on every step-th row and column of the grid (the support choice's and the
// refit's coarse grids).
bool on_grid(std::uint32_t i, std::uint32_t width, std::uint32_t step) {
  return (i / width) % step == 0 && (i % width) % step == 0;
}

// The step of the grid of about grid_width columns on a width-column cloud (at least 1).
std::uint32_t grid_step_for(std::uint32_t width, int grid_width) {
  return std::max<std::uint32_t>(1, width / static_cast<std::uint32_t>(std::max(1, grid_width)));
}

// The 4-connected pieces of `inliers` on the organised grid that hold at least min_fraction of them
// (a table top cut into pieces by the objects on it is all of them; speckle on object bottoms is
// not), as a label per point in `piece` (0: in no large piece; 1, 2, ...: the piece, in the order of
// their first pixel; at most 255 pieces are told apart, later ones share 255); returns their points. Labelled by runs: the ascending
// inliers fall into runs of consecutive pixels of one row, runs of neighbouring rows that share a
// column are joined (union-find), so the work is one pass over the inliers plus one step per run
// (a pixel-by-pixel flood fill of a 60,000-pixel table top cost as much as the rest of the frame).
// With `step` > 1 the inliers lie on every step-th row and column only (on_grid) and the pieces
// are those of that coarser grid: neighbours are step pixels apart.
std::size_t large_pieces(const PointCloud& cloud, const Indices& inliers, double min_fraction,
                         std::vector<std::uint8_t>& piece, std::uint32_t step = 1) {
  const std::uint32_t w = cloud.width;
  struct Run {
    std::uint32_t row, begin, end;  // columns [begin, end): its first pixel to its last + 1
    std::size_t first, count;       // its first point's position in `inliers`, its points
  };
  std::vector<Run> runs;
  for (std::size_t k = 0; k < inliers.size();) {
    const std::uint32_t i = inliers[k], row = i / w;
    // Ascending, so "on this row" is "before the next row's first pixel": no division per point.
    const std::size_t row_end = (static_cast<std::size_t>(row) + 1) * w;
    std::size_t e = k + 1;
    while (e < inliers.size() && inliers[e] == inliers[e - 1] + step && inliers[e] < row_end) ++e;
    runs.push_back({row, i % w, static_cast<std::uint32_t>(i % w + step * (e - k - 1) + 1), k, e - k});
    k = e;
  }
  std::vector<std::size_t> parent(runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r) parent[r] = r;
  const auto find = [&](std::size_t r) {
    while (parent[r] != r) r = parent[r] = parent[parent[r]];
    return r;
  };
  std::size_t prev_begin = 0, prev_end = 0;  // the runs of the row before
  for (std::size_t r = 0; r < runs.size();) {
    std::size_t row_end = r;
    while (row_end < runs.size() && runs[row_end].row == runs[r].row) ++row_end;
    if (prev_end > prev_begin && runs[prev_begin].row + step == runs[r].row) {
      std::size_t p = prev_begin;
      for (std::size_t q = r; q < row_end; ++q) {
        while (p < prev_end && runs[p].end <= runs[q].begin) ++p;
        for (std::size_t o = p; o < prev_end && runs[o].begin < runs[q].end; ++o) parent[find(o)] = find(q);
      }
    }
    prev_begin = r;
    prev_end = row_end;
    r = row_end;
  }
  std::vector<std::size_t> sizes(runs.size(), 0);
  for (std::size_t r = 0; r < runs.size(); ++r) sizes[find(r)] += runs[r].count;
  const double min_size = min_fraction * static_cast<double>(inliers.size());
  piece.assign(cloud.size(), 0);
  std::vector<std::uint8_t> label(runs.size(), 0);  // per root run
  std::uint8_t next = 0;
  std::size_t kept = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const std::size_t root = find(r);
    if (static_cast<double>(sizes[root]) < min_size) continue;
    if (label[root] == 0) label[root] = next < 255 ? ++next : next;
    for (std::size_t k = runs[r].first; k < runs[r].first + runs[r].count; ++k) piece[inliers[k]] = label[root];
    kept += runs[r].count;
  }
  return kept;
}

// The hull of the pieces: on the grid, the hull of each row's first and last pixel is the hull of
// them all (the camera's projection maps the plane's convex sets to convex image regions and
// back), so a few hundred points stand for tens of thousands. With `only`, the hull of the pieces
// whose label it flags.
void extent_of(const PointCloud& cloud, const Indices& members, const std::vector<std::uint8_t>* piece, FoundPlane& f,
               const std::vector<bool>* only = nullptr) {
  plane_frame(f.plane, f.extent);
  std::vector<Eigen::Vector2f> pts;
  const auto add = [&](std::uint32_t i) {
    const Eigen::Vector3f p = point_of(cloud, i) - f.extent.origin;
    pts.emplace_back(p.dot(f.extent.e1), p.dot(f.extent.e2));
  };
  if (piece == nullptr) {
    for (std::uint32_t i : members) add(i);
  } else {
    const std::uint32_t w = cloud.width;
    std::uint32_t row = std::numeric_limits<std::uint32_t>::max(), last = 0;
    std::size_t row_end = 0;  // the first pixel after `row`: ascending members leave a row there
    for (std::uint32_t i : members) {  // ascending: row by row
      if ((*piece)[i] == 0 || (only != nullptr && !(*only)[(*piece)[i]])) continue;
      if (i >= row_end) {
        if (row != std::numeric_limits<std::uint32_t>::max()) add(last);
        row = i / w;
        row_end = (static_cast<std::size_t>(row) + 1) * w;
        add(i);
      }
      last = i;
    }
    if (row != std::numeric_limits<std::uint32_t>::max()) add(last);
  }
  f.extent.hull = convex_hull(std::move(pts));
}

}  // namespace

void PlaneSetParams::validate() const { validate("PlaneSetParams"); }

void PlaneSetParams::validate(const std::string& path) const {
  fit.validate(path + ".fit");
  detail::check_field(max_planes >= 1 && max_planes <= 32, path, "max_planes", "in [1, 32]", std::to_string(max_planes));
  detail::check_field(min_extent_fraction >= 0 && min_extent_fraction <= 1, path, "min_extent_fraction", "in [0, 1]",
                      detail::num(min_extent_fraction));
  detail::check_at_least(static_cast<long long>(std::min<std::size_t>(min_extent_points, 1u << 30)), 3, path,
                         "min_extent_points");
  detail::check_threads(threads, path);
}

float PlaneExtent::inside_m(const Eigen::Vector3f& p) const {
  if (hull.size() < 3) return -std::numeric_limits<float>::infinity();
  const Eigen::Vector3f q3 = p - origin;
  const Eigen::Vector2f q(q3.dot(e1), q3.dot(e2));
  float inside = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2f a = hull[i], b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2f t = (b - a).normalized();
    inside = std::min(inside, (q - a).dot(Eigen::Vector2f(-t.y(), t.x())));  // left of a CCW edge = inside
  }
  return inside;
}

float PlaneExtent::area_m2() const {
  float twice = 0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2f a = hull[i], b = hull[(i + 1) % hull.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5f * std::abs(twice);
}

PlaneSet fit_planes(const PointCloud& cloud, const PlaneSetParams& params) {
  PlaneSet out;
  fit_planes(cloud, params, out);
  return out;
}

namespace {
void fit_planes_impl(const PointCloud& cloud, const Indices* given, const PlaneSetParams& params, PlaneSet& out) {
  params.validate();
  detail::check_cloud(cloud, "fit_planes: cloud");
  if (given != nullptr) detail::check_indices(cloud, *given, "fit_planes: indices");
  out.planes.clear();
  out.reason = Reason::ok;
  out.message.clear();

  Indices remaining;
  if (given != nullptr) {
    for (std::uint32_t i : *given)
      if (detail::valid_point(cloud, i)) remaining.push_back(i);
  } else {
    detail::valid_indices(cloud, remaining);
  }
  const std::size_t min_extent = std::max<std::size_t>(
      params.min_extent_points,
      static_cast<std::size_t>(std::ceil(params.min_extent_fraction * static_cast<double>(remaining.size()))));
  const auto t = static_cast<float>(params.fit.distance_threshold_m);
  Indices inliers, rest;
  std::vector<std::uint8_t> piece;
  // A plane whose extent is too small (a far floor or wall that the sensor's noise breaks into
  // specks, each piece under 2 % of its inliers) is not kept, but its inliers are taken out and the
  // search goes on: stopping there missed the table top behind it in a room (one frame in four of
  // the synthetic rooms found only the floor). Such rejected planes are bounded by max_planes too.
  int rejected = 0;
  for (int k = 0; static_cast<int>(out.planes.size()) < params.max_planes && rejected < params.max_planes; ++k) {
    PlaneFitParams fit = params.fit;
    fit.threads = params.threads;
    // The first plane is exactly fit_plane's (same seed, same points, its inlier rule), so
    // "largest" is the single-plane locator's answer; the others get their own stream and are
    // judged by their extent instead.
    PlaneFitResult r;
    if (k == 0) {
      fit.seed = params.seed;
      r = given != nullptr ? fit_plane(cloud, *given, fit) : fit_plane(cloud, fit);
      if (!r.ok()) {
        out.reason = r.reason;
        out.message = r.message;  // fit_plane's own: the frame has no plane at all
        return;
      }
    } else {
      if (remaining.size() < min_extent) break;
      fit.seed = detail::stream_seed(params.seed, 41, static_cast<std::uint64_t>(k));
      fit.min_inlier_fraction = 0;
      // Only a plane with at least min_extent of the remaining points is kept, so its inlier ratio
      // there is at least w: [HZ]'s sample count for drawing one all-inlier triple with the fit's
      // confidence at that ratio bounds the hypotheses. Most frames end with a few thousand points
      // of objects left (w > 0.5: tens of hypotheses, not the thousand the low ratios of the later
      // planes otherwise run to; the plane set then costs about what the first plane does).
      const double w = static_cast<double>(min_extent) / static_cast<double>(remaining.size());
      if (fit.confidence < 1.0 && w < 1.0) {
        const double needed = std::ceil(std::log(1.0 - fit.confidence) / std::log(1.0 - w * w * w));
        if (needed < static_cast<double>(fit.max_iterations)) {
          fit.max_iterations = std::max(fit.min_iterations, static_cast<int>(needed));
        }
      }
      r = fit_plane(cloud, remaining, fit);
      if (!r.ok()) break;
    }
    // Both lists written for every point and only the right count advanced: no branch and no
    // push_back per point (the same split; the pass runs over every point left for every plane).
    inliers.resize(remaining.size());
    rest.resize(remaining.size());
    {
      std::size_t n_in = 0, n_out = 0;
      std::uint32_t* in_out = inliers.data();
      std::uint32_t* rest_out = rest.data();
      for (std::uint32_t i : remaining) {
        const bool in = std::abs(r.plane.signed_distance(cloud.x[i], cloud.y[i], cloud.z[i])) <= t;
        in_out[n_in] = i;
        rest_out[n_out] = i;
        n_in += in ? 1u : 0u;
        n_out += in ? 0u : 1u;
      }
      inliers.resize(n_in);
      rest.resize(n_out);
    }
    FoundPlane f;
    f.plane = r.plane;
    f.rms_m = r.rms_m;
    f.extent_points = cloud.is_organised() ? large_pieces(cloud, inliers, 0.02, piece) : inliers.size();
    if (k > 0 && f.extent_points < min_extent) {
      ++rejected;
      remaining.swap(rest);
      continue;
    }
    extent_of(cloud, inliers, cloud.is_organised() ? &piece : nullptr, f);
    f.inliers = inliers;
    out.planes.push_back(std::move(f));
    remaining.swap(rest);
  }
}
}  // namespace

void fit_planes(const PointCloud& cloud, const PlaneSetParams& params, PlaneSet& out) {
  fit_planes_impl(cloud, nullptr, params, out);
}

void fit_planes(const PointCloud& cloud, const Indices& indices, const PlaneSetParams& params, PlaneSet& out) {
  fit_planes_impl(cloud, &indices, params, out);
}

const char* to_string(PlaneChoice choice) {
  switch (choice) {
    case PlaneChoice::supporting: return "supporting";
    case PlaneChoice::largest: return "largest";
    case PlaneChoice::nearest: return "nearest";
  }
  return "?";
}

PlaneChoice plane_choice_from_string(const std::string& name, const std::string& what) {
  if (name == "supporting") return PlaneChoice::supporting;
  if (name == "largest") return PlaneChoice::largest;
  if (name == "nearest") return PlaneChoice::nearest;
  throw InvalidArgument(what + " must be supporting, largest or nearest, got '" + name + "'");
}

void WorkspaceParams::validate() const { validate("WorkspaceParams"); }

void WorkspaceParams::validate(const std::string& path) const {
  detail::check_field(max_height_m > 0, path, "max_height_m", "> 0 (may be infinite)", detail::num(max_height_m));
  detail::check_finite_non_negative(margin_m, path, "margin_m");
  detail::check_field(up.allFinite(), path, "up", "finite", "a non-finite vector");
  detail::check_field(max_up_angle_rad >= 0 && max_up_angle_rad <= 3.14159265358979323846, path, "max_up_angle_rad",
                      "in [0, pi]", detail::num(max_up_angle_rad));
  detail::check_field(max_image_up_angle_rad >= 0 && max_image_up_angle_rad <= 3.14159265358979323846, path,
                      "max_image_up_angle_rad", "in [0, pi]", detail::num(max_image_up_angle_rad));
  detail::check_finite_non_negative(min_height_m, path, "min_height_m");
  detail::check_finite_non_negative(min_footprint_m, path, "min_footprint_m");
  detail::check_finite_non_negative(min_support_height_m, path, "min_support_height_m");
  detail::check_field(min_upper_standing_fraction >= 0 && min_upper_standing_fraction <= 1, path,
                      "min_upper_standing_fraction", "in [0, 1]", detail::num(min_upper_standing_fraction));
  detail::check_field(max_footprint_m > 0 && max_footprint_m >= min_footprint_m, path, "max_footprint_m",
                      "> 0 (may be infinite) and >= min_footprint_m", detail::num(max_footprint_m));
  detail::check_at_least(refit_grid_width, 1, path, "refit_grid_width");
  detail::check_at_least(choice_grid_width, 1, path, "choice_grid_width");
}

namespace {
// "Is the foot of p inside the extent grown by the margin", as one affine function per hull edge of
// the 3-D point (the plane's 2-D frame folded in), stopping at the first edge that says no: the
// workspace test runs on every point of the frame.
class ExtentTest {
 public:
  ExtentTest(const PlaneExtent& e, float margin) {
    if (e.hull.size() < 3) return;
    for (std::size_t i = 0; i < e.hull.size(); ++i) {
      const Eigen::Vector2f a = e.hull[i], b = e.hull[(i + 1) % e.hull.size()];
      const Eigen::Vector2f t = (b - a).normalized();
      const Eigen::Vector2f inward(-t.y(), t.x());
      const Eigen::Vector3f w = inward.x() * e.e1 + inward.y() * e.e2;
      // inward . ((p - origin) in 2-D) - inward . a + margin >= 0
      edges_.emplace_back(w.x(), w.y(), w.z(), -w.dot(e.origin) - inward.dot(a) + margin);
    }
  }
  bool inside(const Eigen::Vector3f& p) const {
    if (edges_.empty()) return false;
    for (const Eigen::Vector4f& q : edges_)
      if (q.x() * p.x() + q.y() * p.y() + q.z() * p.z() + q.w() < 0) return false;
    return true;
  }

 private:
  std::vector<Eigen::Vector4f> edges_;
};
}  // namespace

SupportChoice choose_support_plane(const PointCloud& cloud, const PlaneSet& planes, const WorkspaceParams& params,
                                   double band_m) {
  params.validate();
  detail::require(!planes.planes.empty(), "choose_support_plane: the plane set is empty");
  SupportChoice choice;
  const std::size_t n_planes = planes.planes.size();
  choice.standing.assign(n_planes, 0);
  if (params.choice == PlaneChoice::largest) return choice;  // index 0: the first found has the most inliers
  if (params.choice == PlaneChoice::nearest) {
    for (std::size_t k = 1; k < n_planes; ++k) {
      if (std::abs(planes.planes[k].plane.d) < std::abs(planes.planes[choice.index].plane.d)) choice.index = k;
    }
    return choice;
  }

  const auto margin = static_cast<float>(params.margin_m);
  std::vector<ExtentTest> extents;
  for (const FoundPlane& f : planes.planes) extents.emplace_back(f.extent, margin);
  // Object tops (WorkspaceParams::min_support_height_m): judged by the mean of their inliers.
  std::vector<std::uint8_t> object_top(n_planes, 0);
  std::vector<Eigen::Vector3f> centre(n_planes, Eigen::Vector3f::Zero());
  for (std::size_t b = 0; b < n_planes; ++b) {
    const FoundPlane& top = planes.planes[b];
    if (top.inliers.empty()) continue;
    Eigen::Vector3f& c = centre[b];
    for (std::uint32_t i : top.inliers) c += point_of(cloud, i);
    c /= static_cast<float>(top.inliers.size());
    for (std::size_t a = 0; a < b && object_top[b] == 0; ++a) {  // the larger planes, found before it
      const Plane& below = planes.planes[a].plane;
      if (below.normal.dot(top.plane.normal) < 0.7071f) continue;  // 45 degrees
      const float h = below.signed_distance(c);
      if (h > static_cast<float>(band_m) && h < static_cast<float>(params.min_support_height_m) && extents[a].inside(c)) {
        object_top[b] = 1;
      }
    }
  }
  // supporting: the candidates (not object tops; those facing up: the world's up when known, the
  // image's otherwise).
  std::vector<std::size_t> candidates;
  {
    const bool known = params.up.squaredNorm() > 0;  // from T_world_cam; else the image's up
    const Eigen::Vector3f up = known ? Eigen::Vector3f(params.up.normalized()) : Eigen::Vector3f(0, -1, 0);
    const auto cos_max = static_cast<float>(std::cos(known ? params.max_up_angle_rad : params.max_image_up_angle_rad));
    for (std::size_t k = 0; k < n_planes; ++k)
      if (object_top[k] == 0 && planes.planes[k].plane.normal.dot(up) >= cos_max) candidates.push_back(k);
  }
  if (candidates.empty()) {
    for (std::size_t k = 0; k < n_planes; ++k)
      if (object_top[k] == 0) candidates.push_back(k);
  }
  if (candidates.empty()) candidates.push_back(0);  // every plane on another: cannot happen for the lowest
  // A plane's own points, and those of the other planes (a table top is not an object on the
  // floor), are not object-like. Each other point stands on the nearest plane below it whose
  // workspace holds it: a mug on a table 0.45 m above the floor is the table's, not the floor's.
  std::vector<std::uint8_t> on_a_plane(cloud.size(), 0);
  for (std::size_t k = 0; k < n_planes; ++k)
    if (object_top[k] == 0)
      for (std::uint32_t i : planes.planes[k].inliers) on_a_plane[i] = 1;
  const auto lo = static_cast<float>(band_m), hi = static_cast<float>(params.max_height_m);
  // WorkspaceParams::choice_grid_width: only which plane holds the most matters.
  const std::uint32_t step = cloud.is_organised() ? grid_step_for(cloud.width, params.choice_grid_width) : 1;
  const auto count = [&](std::uint32_t i) {
    if (on_a_plane[i] != 0 || !detail::valid_point(cloud, i)) return;
    const Eigen::Vector3f p = point_of(cloud, i);
    std::size_t best = n_planes;  // none yet
    float best_h = std::numeric_limits<float>::infinity();
    std::size_t under = n_planes;  // a support above the point whose extent holds it
    for (std::size_t k = 0; k < n_planes; ++k) {
      if (object_top[k] != 0) continue;
      const float h = planes.planes[k].plane.signed_distance(p);
      if (h > lo && h <= hi && h < best_h && extents[k].inside(p)) {
        best = k;
        best_h = h;
      }
      if (h < -lo && under == n_planes && extents[k].inside(p)) under = k;
    }
    if (best == n_planes) return;
    // Under a support parallel to the one it stands on, inside its extent: the table's own legs
    // and edges, not an object on the floor below (a wall seen from the front is not parallel).
    if (under < n_planes && planes.planes[under].plane.normal.dot(planes.planes[best].plane.normal) > 0.9848f) return;
    ++choice.standing[best];
  };
  if (step == 1) {
    for (std::uint32_t i = 0; i < cloud.size(); ++i) count(i);
  } else {
    for (std::uint32_t v = 0; v < cloud.height; v += step)
      for (std::uint32_t u = 0; u < cloud.width; u += step) count(v * cloud.width + u);
  }
  // Only the candidates compete; a plane that is not one keeps its count for the report.
  choice.index = candidates.front();
  for (std::size_t k : candidates)
    if (choice.standing[k] > choice.standing[choice.index]) choice.index = k;
  // A table over the floor (WorkspaceParams::min_upper_standing_fraction): the floor's count holds
  // the furniture standing on it (chairs, boxes, shelves, other tables), which no table top has, so
  // the most points alone took the floor in about half the synthetic rooms whose top was found. A
  // candidate parallel to the winner (10 degrees), at least min_support_height_m above it, with at
  // least that fraction of the winner's standing points is the support instead (the highest such).
  const std::size_t lower = choice.index;
  float best_above = 0;
  for (std::size_t k : candidates) {
    if (k == lower || planes.planes[k].plane.normal.dot(planes.planes[lower].plane.normal) < 0.9848f) continue;
    const float above = planes.planes[lower].plane.signed_distance(centre[k]);
    const double needed = params.min_upper_standing_fraction * static_cast<double>(choice.standing[lower]);
    if (above >= static_cast<float>(params.min_support_height_m) && above > best_above && choice.standing[k] > 0 &&
        static_cast<double>(choice.standing[k]) >= needed) {
      choice.index = k;
      best_above = above;
    }
  }
  return choice;
}

namespace {
// The valid points of `given`, or of the whole cloud, on every step-th row and column, within
// distance_m of the plane, ascending.
void band_of(const PointCloud& cloud, const Indices* given, std::uint32_t step, const Plane& plane, float distance_m,
             Indices& out) {
  out.clear();
  const auto test = [&](std::uint32_t i) {
    if (detail::valid_point(cloud, i) && std::abs(plane.signed_distance(cloud.x[i], cloud.y[i], cloud.z[i])) <= distance_m) {
      out.push_back(i);
    }
  };
  if (given != nullptr) {
    for (std::uint32_t i : *given)
      if (step == 1 || on_grid(i, cloud.width, step)) test(i);
  } else if (step == 1) {
    // Every point: branch-free, so that the test vectorises (a NaN or infinite coordinate gives a
    // NaN or infinite distance, which fails the comparison as valid_point would).
    const std::size_t n = cloud.size();
    out.resize(n);
    const float nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z(), d = plane.d;
    const float* x = cloud.x.data();
    const float* y = cloud.y.data();
    const float* z = cloud.z.data();
    std::uint32_t* o = out.data();
    std::size_t k = 0;
    for (std::size_t i = 0; i < n; ++i) {
      o[k] = static_cast<std::uint32_t>(i);
      k += std::fabs(nx * x[i] + ny * y[i] + nz * z[i] + d) <= distance_m;
    }
    out.resize(k);
  } else {
    for (std::uint32_t v = 0; v < cloud.height; v += step)
      for (std::uint32_t u = 0; u < cloud.width; u += step) test(v * cloud.width + u);
  }
}

// Of the pieces of `band` (labelled in `piece`), the one holding most of `member`'s points, and
// every piece coplanar with `plane` (its points' mean distance within coplanar_m): `keep` per label.
// False when no piece holds any of them.
bool keep_pieces(const PointCloud& cloud, const Indices& band, const std::vector<std::uint8_t>& piece,
                 const std::vector<std::uint8_t>& member, const Plane& plane, double coplanar_m,
                 std::vector<bool>& keep) {
  std::vector<std::size_t> overlap(256, 0), in_piece(256, 0);
  std::vector<double> sum(256, 0.0);
  for (std::uint32_t i : band) {
    overlap[piece[i]] += member[i];
    ++in_piece[piece[i]];
    sum[piece[i]] += plane.signed_distance(cloud.x[i], cloud.y[i], cloud.z[i]);
  }
  overlap[0] = 0;
  const auto best = static_cast<std::size_t>(std::max_element(overlap.begin(), overlap.end()) - overlap.begin());
  if (best == 0 || overlap[best] == 0) return false;
  keep.assign(256, false);
  for (std::size_t p = 1; p < 256; ++p) {
    keep[p] = p == best || (in_piece[p] > 0 && std::abs(sum[p] / static_cast<double>(in_piece[p])) <= coplanar_m);
  }
  return true;
}

void refit_support_plane_impl(const PointCloud& cloud, const Indices* given, const WorkspaceParams& params, double band_m,
                              double distance_m, std::size_t index, PlaneSet& planes) {
  params.validate();
  detail::require(index < planes.planes.size(), "refit_support_plane: index " + std::to_string(index) +
                                                    " is outside the plane set of " + std::to_string(planes.planes.size()));
  detail::require(std::isfinite(distance_m) && distance_m > 0,
                  "refit_support_plane: distance_m must be finite and > 0, got " + detail::num(distance_m));
  if (given != nullptr) detail::check_indices(cloud, *given, "refit_support_plane: indices");
  if (!cloud.is_organised()) return;  // no grid, no pieces: the plane stays as found
  FoundPlane& f = planes.planes[index];
  // The search (which piece, which plane) runs on every step-th row and column
  // (WorkspaceParams::refit_grid_width): a table top is thousands of points there too, and its
  // pieces are the same surfaces; only the last band, the inliers and the extent are taken on the
  // whole grid. Before, every round ran on every point and cost more than the rest of the chain.
  const std::uint32_t step = grid_step_for(cloud.width, params.refit_grid_width);
  Indices coarse;  // the plane's inliers on the coarse grid
  for (std::uint32_t i : f.inliers)
    if (step == 1 || on_grid(i, cloud.width, step)) coarse.push_back(i);
  std::vector<std::uint8_t> piece;
  if (large_pieces(cloud, coarse, 0.02, piece, step) == 0) return;

  // The piece the objects stand on: the most object-like points (as choose_support_plane counts
  // them, on the coarse grid) with their foot inside its own hull, grown by the margin. One piece
  // (a clear table) needs no count.
  std::uint8_t pieces = 0;
  std::vector<std::size_t> size(256, 0);
  for (std::uint32_t i : coarse) {
    pieces = std::max(pieces, piece[i]);
    ++size[piece[i]];
  }
  std::uint8_t best = 1;
  if (pieces > 1) {
    std::vector<ExtentTest> hulls;
    for (std::uint8_t p = 1; p <= pieces; ++p) {
      FoundPlane one;
      one.plane = f.plane;
      std::vector<bool> just(256, false);
      just[p] = true;
      extent_of(cloud, coarse, &piece, one, &just);
      hulls.emplace_back(one.extent, static_cast<float>(params.margin_m));
    }
    std::vector<std::size_t> standing(pieces + 1u, 0);
    const auto lo = static_cast<float>(band_m), hi = static_cast<float>(params.max_height_m);
    const auto count = [&](std::uint32_t i) {
      if (!detail::valid_point(cloud, i)) return;
      const Eigen::Vector3f q = point_of(cloud, i);
      const float h = f.plane.signed_distance(q);
      if (h <= lo || h > hi) return;
      for (std::uint8_t p = 1; p <= pieces; ++p)
        if (hulls[p - 1u].inside(q)) ++standing[p];
    };
    if (given != nullptr) {
      for (std::uint32_t i : *given)
        if (step == 1 || on_grid(i, cloud.width, step)) count(i);
    } else {
      for (std::uint32_t v = 0; v < cloud.height; v += step)
        for (std::uint32_t u = 0; u < cloud.width; u += step) count(v * cloud.width + u);
    }
    for (std::uint8_t p = 2; p <= pieces; ++p) {
      if (standing[p] > standing[best] || (standing[p] == standing[best] && size[p] > size[best])) best = p;
    }
  }

  // Refit on that piece, then twice: take the refit plane's band again (the band of a plane tilted
  // towards another top cut the true top into a strip), keep its piece holding most of the
  // previous points and every piece coplanar with the plane (the mean distance of its points
  // within kCoplanar_m: a table top that the objects on it cut into pieces, as on the mOSD tables,
  // is one surface; another table 1-4 cm higher or lower is not), and refit on what is kept.
  constexpr double kCoplanar_m = 0.003;
  Indices members, band;
  for (std::uint32_t i : coarse)
    if (piece[i] == best) members.push_back(i);
  std::vector<std::uint8_t> member(cloud.size(), 0);
  std::vector<bool> keep;
  Plane plane = f.plane;
  for (int round = 0; round < 2; ++round) {
    if (!fit_plane_least_squares(cloud, members, plane)) return;
    band_of(cloud, given, step, plane, static_cast<float>(distance_m), band);
    for (std::uint32_t i : members) member[i] = 1;
    if (large_pieces(cloud, band, 0.02, piece, step) == 0) return;
    const bool found = keep_pieces(cloud, band, piece, member, plane, kCoplanar_m, keep);
    for (std::uint32_t i : members) member[i] = 0;
    if (!found) return;
    members.clear();
    for (std::uint32_t i : band)
      if (keep[piece[i]]) members.push_back(i);
  }
  // The last round's band on the whole grid: the inliers, the extent and the final fit use every
  // point. A coarse point keeps its own piece; every other point takes the kept piece of the first
  // of its step x step cell's four corners (coarse points) that has one, so the pieces are
  // labelled once, on the coarse grid, and the extent still reaches the band's outermost points.
  // (The top-left corner alone lost 2.7 % of the top's points along the objects' feet, where that
  // corner is on the object.)
  if (step > 1) {
    band_of(cloud, given, 1, plane, static_cast<float>(distance_m), band);
    const std::uint32_t w = cloud.width, h = cloud.height;
    members.clear();
    std::uint32_t row = 0;  // the band is ascending: a division per row, not per point
    for (std::uint32_t i : band) {
      if (i >= (row + 1) * w) row = i / w;
      const std::uint32_t u = i - row * w, u0 = u - u % step, v0 = row - row % step;
      std::uint8_t label = 0;
      if (u == u0 && row == v0) {
        label = keep[piece[i]] ? piece[i] : 0;
      } else {
        for (const std::uint32_t v1 : {v0, v0 + step}) {
          for (const std::uint32_t u1 : {u0, u0 + step}) {
            if (label != 0 || v1 >= h || u1 >= w) continue;
            const std::uint8_t p = piece[v1 * w + u1];
            if (p != 0 && keep[p]) label = p;
          }
        }
      }
      piece[i] = label;
      if (label != 0) members.push_back(i);
    }
  }
  double sum2 = 0;
  for (std::uint32_t i : members) {
    const double e = plane.signed_distance(cloud.x[i], cloud.y[i], cloud.z[i]);
    sum2 += e * e;
  }
  // The band holds the top 1 cm of the top's front face and the lowest 1 cm of every object's
  // sides, all on one side of the plane each, which tilt a least-squares plane by 0.4-0.9 degrees
  // at the camera's 1.2-2 m. Refitted twice on the points within 2 rms of the plane (the noise's
  // core), the synthetic rooms' camera height error fell from 1.4 to 0.6 mm (median; 1.5 and 2.5
  // rms did worse, seed 1). On every point, not the coarse grid's: the camera's roll is
  // noise-limited here (on the coarse grid's quarter of the points its median error doubled).
  for (int round = 0; round < 2; ++round) {
    const double lim = 2.0 * std::sqrt(sum2 / static_cast<double>(members.size()));
    std::size_t core = 0;
    float core_rms = 0;
    if (!fit_plane_least_squares_near(cloud, members, plane, static_cast<float>(lim), plane, core, core_rms)) break;
    // The core's mean square about the new plane, as over all the members (their rms).
    sum2 = static_cast<double>(core_rms) * core_rms * static_cast<double>(members.size());
  }
  const std::size_t extent_points = members.size();
  f.plane = plane;
  f.rms_m = static_cast<float>(std::sqrt(sum2 / static_cast<double>(members.size())));
  f.extent_points = extent_points;
  extent_of(cloud, band, &piece, f, &keep);
  f.inliers = std::move(band);
}
}  // namespace

void refit_support_plane(const PointCloud& cloud, const WorkspaceParams& params, double band_m, double distance_m,
                         std::size_t index, PlaneSet& planes) {
  refit_support_plane_impl(cloud, nullptr, params, band_m, distance_m, index, planes);
}

void refit_support_plane(const PointCloud& cloud, const Indices& indices, const WorkspaceParams& params, double band_m,
                         double distance_m, std::size_t index, PlaneSet& planes) {
  refit_support_plane_impl(cloud, &indices, params, band_m, distance_m, index, planes);
}

void workspace_points(const PointCloud& cloud, const Indices& candidates, const FoundPlane& plane,
                      const WorkspaceParams& params, Indices& out) {
  params.validate();
  detail::check_indices(cloud, candidates, "workspace_points: candidates");
  out.clear();
  if (!params.restrict) {
    out = candidates;
    return;
  }
  const auto hi = static_cast<float>(params.max_height_m);
  const ExtentTest extent(plane.extent, static_cast<float>(params.margin_m));
  for (std::uint32_t i : candidates) {  // above the band already
    const Eigen::Vector3f p = point_of(cloud, i);
    if (plane.plane.signed_distance(p) <= hi && extent.inside(p)) out.push_back(i);
  }
}

}  // namespace pose6d::segment
