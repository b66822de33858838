#include "pose6d/estimate/plane_locator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/geometry/ray_table.hpp"
#include "pose6d/geometry/decimation.hpp"
#include "pose6d/estimate/ray_smoothing.hpp"
#include "pose6d/segment/pipeline.hpp"

namespace pose6d::estimate {

namespace {
// Where an object's points lie on the full-resolution pixel grid (pixels[i] holds points[i]), so
// that box_from_points can smooth them along their rays (ray_smoothing.hpp); no pixels (a coarse
// or unorganised cloud): nothing is smoothed.
struct PixelGrid {
  const std::vector<std::uint32_t>* pixels = nullptr;
  std::uint32_t width = 0;
};
LocatedObject box_from_points(const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid,
                              const segment::Plane& plane, const LocateParams& params);
}  // namespace

namespace {

// An orthonormal basis of the plane: e1 along the camera's x axis projected onto the plane (so a
// yaw of 0 is "along the image rows"), falling back to the camera's z when x is nearly normal.
void plane_basis(const Eigen::Vector3f& n, Eigen::Vector3f& e1, Eigen::Vector3f& e2) {
  Eigen::Vector3f x = Eigen::Vector3f::UnitX() - n.dot(Eigen::Vector3f::UnitX()) * n;
  if (x.norm() < 1e-3f) x = Eigen::Vector3f::UnitZ() - n.dot(Eigen::Vector3f::UnitZ()) * n;
  e1 = x.normalized();
  e2 = n.cross(e1);
}

// The pixel (u, v) of a full-resolution frame as a camera-frame point, if it is valid: from the
// depth image itself (no full cloud is ever built when the locator decimates) or from an organised
// cloud.
class DepthFrame {
 public:
  DepthFrame(const DepthImage& depth, const CameraIntrinsics& camera, const geometry::DeprojectParams& range)
      : depth_(depth), scale_(static_cast<float>(camera.metres_per_unit())) {
    geometry::fill_ray_table(camera, depth.width, depth.height, rays_);
    min_z_ = static_cast<float>(range.min_depth_m);
    max_z_ = static_cast<float>(std::min(range.max_depth_m, 1e30));
  }
  std::uint32_t width() const { return static_cast<std::uint32_t>(depth_.width); }
  std::uint32_t height() const { return static_cast<std::uint32_t>(depth_.height); }
  bool point(std::uint32_t u, std::uint32_t v, Eigen::Vector3f& p) const {
    const std::uint16_t raw = depth_.data[static_cast<std::size_t>(v) * width() + u];
    if (raw == 0) return false;
    const float z = static_cast<float>(raw) * scale_;
    if (z < min_z_ || z > max_z_) return false;
    p = {rays_.x_per_z[u] * z, rays_.y_per_z[v] * z, z};
    return true;
  }
  // Every pixel within distance_m of the plane, in pixel order: the plane's distance along a pixel's
  // ray is z (n . (x/z, y/z, 1)) + d, with the bracket fixed per pixel, and the pass is branch-free
  // (the index is always written, the count only advanced for a hit) so that it vectorises.
  void plane_points(const segment::Plane& plane, double distance_m, segment::Indices& out) const {
    const std::size_t n = static_cast<std::size_t>(width()) * height();
    out.resize(n);
    const float t = static_cast<float>(distance_m), d = plane.d;
    std::vector<float> a(width());
    std::vector<std::uint8_t> hit(width());
    std::size_t k = 0;
    for (std::uint32_t v = 0; v < height(); ++v) {
      const float row_term = plane.normal.y() * rays_.y_per_z[v] + plane.normal.z();
      for (std::uint32_t u = 0; u < width(); ++u) a[u] = plane.normal.x() * rays_.x_per_z[u] + row_term;
      const std::uint16_t* raw = depth_.data.data() + static_cast<std::size_t>(v) * width();
      // Two passes per row: the test (vectorised: no dependency between pixels), then the packing
      // (one store and one add per pixel). Fused, the running count k keeps the test scalar.
      // Locals, not members: the byte stores could alias them and force a reload per pixel.
      const float scale = scale_, lo = min_z_, hi = max_z_;
      const float* ar = a.data();
      std::uint8_t* h = hit.data();
      const int w = static_cast<int>(width());
      for (int u = 0; u < w; ++u) {
        const float z = static_cast<float>(raw[u]) * scale;
        h[u] = static_cast<std::uint8_t>((raw[u] != 0) & (z >= lo) & (z <= hi) & (std::fabs(z * ar[u] + d) <= t));
      }
      const std::uint32_t base = v * width();
      std::uint32_t* o = out.data();
      for (int u = 0; u < w; ++u) {
        o[k] = base + static_cast<std::uint32_t>(u);
        k += h[u];
      }
    }
    out.resize(k);
  }

 private:
  const DepthImage& depth_;
  float scale_;
  float min_z_ = 0, max_z_ = 0;
  geometry::RayTable rays_;
};

class CloudFrame {
 public:
  explicit CloudFrame(const PointCloud& cloud) : cloud_(cloud) {}
  std::uint32_t width() const { return cloud_.width; }
  std::uint32_t height() const { return cloud_.height; }
  bool point(std::uint32_t u, std::uint32_t v, Eigen::Vector3f& p) const {
    const std::size_t i = static_cast<std::size_t>(v) * cloud_.width + u;
    p = {cloud_.x[i], cloud_.y[i], cloud_.z[i]};
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
  }
  // Every point within distance_m of the plane, in pixel order, as DepthFrame's: per row a
  // vectorised test, then the packing. A point with a NaN or infinite coordinate has a non-finite
  // distance, which fails the test, so validity needs no test of its own.
  void plane_points(const segment::Plane& plane, double distance_m, segment::Indices& out) const {
    out.resize(cloud_.size());
    const float t = static_cast<float>(distance_m), d = plane.d;
    const float nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z();
    const std::size_t w = cloud_.width;
    std::vector<std::uint8_t> hit(w);
    std::size_t k = 0;
    for (std::size_t row = 0; row < cloud_.height; ++row) {
      const float* X = cloud_.x.data() + row * w;
      const float* Y = cloud_.y.data() + row * w;
      const float* Z = cloud_.z.data() + row * w;
      std::uint8_t* h = hit.data();
      for (std::size_t u = 0; u < w; ++u) h[u] = std::fabs(nx * X[u] + ny * Y[u] + nz * Z[u] + d) <= t ? 1 : 0;
      std::uint32_t* o = out.data();
      for (std::size_t u = 0; u < w; ++u) {
        o[k] = static_cast<std::uint32_t>(row * w + u);
        k += h[u];
      }
    }
    out.resize(k);
  }

 private:
  const PointCloud& cloud_;
};

// Whether a point at signed height h above the plane stands on it (remove_plane's rule).
bool above_plane(float h, const segment::PlaneRemovalParams& removal) {
  const auto dist = static_cast<float>(removal.distance_m);
  if (h > static_cast<float>(removal.max_height_m)) return false;
  return h > dist || (removal.keep_below && h < -dist);
}

// A cluster found on the decimated grid, back at full resolution: every pixel of each of its
// points' step x step blocks that stands on the plane, lies in the search region and is within eps
// of the block's own (decimated) point -- the last keeps the background seen past the object's
// silhouette out of the cluster.
template <class Pixels>
void gather_full_resolution(const PointCloud& coarse, const segment::Indices& cluster, std::uint32_t step,
                            const Pixels& full, const segment::Plane& plane, const LocateParams& params,
                            const Region& region, segment::Indices& indices, std::vector<Eigen::Vector3f>& points) {
  indices.clear();
  points.clear();
  const auto eps2 = static_cast<float>(params.segment.dbscan.eps_m * params.segment.dbscan.eps_m);
  const bool restricted = region.roi || region.mask;
  for (std::uint32_t j : cluster) {
    const std::uint32_t u0 = (j % coarse.width) * step, v0 = (j / coarse.width) * step;
    const Eigen::Vector3f centre(coarse.x[j], coarse.y[j], coarse.z[j]);
    for (std::uint32_t v = v0; v < std::min(v0 + step, full.height()); ++v) {
      for (std::uint32_t u = u0; u < std::min(u0 + step, full.width()); ++u) {
        Eigen::Vector3f p;
        if (!full.point(u, v, p)) continue;
        if ((p - centre).squaredNorm() > eps2) continue;
        if (!above_plane(plane.normal.dot(p) + plane.d, params.segment.removal)) continue;
        if (restricted && !region.contains(static_cast<int>(u), static_cast<int>(v))) continue;
        indices.push_back(v * full.width() + u);
        points.push_back(p);
      }
    }
  }
}

// The caller's segmentation (Region::labels): per label, its pixels that stand on the plane and lie
// in the search region, in label order. With `workspace` (the support of the plane set, when its
// workspace is on) only the pixels in it count, as for the locator's own clusters
// (segment::workspace_points): at most max_height_m above the plane, the foot inside its extent
// grown by margin_m. A label on another table or the floor then has no pixels left.
template <class Pixels>
void gather_labels(const Pixels& full, const segment::Plane& plane, const LocateParams& params, const Region& region,
                   const segment::FoundPlane* workspace, std::vector<segment::Indices>& indices,
                   std::vector<std::vector<Eigen::Vector3f>>& points) {
  const auto max_height = static_cast<float>(params.segment.workspace.max_height_m);
  const auto margin = static_cast<float>(params.segment.workspace.margin_m);
  const LabelImage& labels = *region.labels;
  std::vector<std::uint16_t> order;  // the labels present, ascending
  std::vector<int> slot(65536, -1);
  for (std::uint32_t v = 0; v < full.height(); ++v) {
    for (std::uint32_t u = 0; u < full.width(); ++u) {
      const std::uint16_t l = labels.data[static_cast<std::size_t>(v) * full.width() + u];
      if (l == 0) continue;
      Eigen::Vector3f p;
      if (!full.point(u, v, p)) continue;
      const float h = plane.normal.dot(p) + plane.d;
      if (!above_plane(h, params.segment.removal)) continue;
      if (!region.contains(static_cast<int>(u), static_cast<int>(v))) continue;
      if (workspace != nullptr && (h > max_height || workspace->extent.inside_m(p) < -margin)) continue;
      if (slot[l] < 0) {
        slot[l] = static_cast<int>(order.size());
        order.push_back(l);
        indices.emplace_back();
        points.emplace_back();
      }
      indices[static_cast<std::size_t>(slot[l])].push_back(v * full.width() + u);
      points[static_cast<std::size_t>(slot[l])].push_back(p);
    }
  }
}

// The workspace's object sizes (segment::WorkspaceParams): slivers and furniture are not objects.
bool workspace_sized(const LocatedObject& object, const segment::WorkspaceParams& w) {
  return object.height >= static_cast<float>(w.min_height_m) &&
         std::min(object.length, object.width) >= static_cast<float>(w.min_footprint_m) &&
         std::max(object.length, object.width) <= static_cast<float>(w.max_footprint_m);
}

void full_resolution_plane_points(const DepthFrame& full, const segment::Plane& plane, double distance_m, segment::Indices& out) {
  full.plane_points(plane, distance_m, out);
}

void full_resolution_plane_points(const CloudFrame& full, const segment::Plane& plane, double distance_m, segment::Indices& out) {
  full.plane_points(plane, distance_m, out);
}

// Applies relate_containers to the located objects (largest first): pieces' pixels go to their
// container, whose box is then measured on all of them, and the rule runs again on the joined
// boxes until no piece is left (a joined container's footprint may now hold a content it did not);
// then contents / held_by name the objects, kept largest first, by index. point(i, p): the
// camera-frame point of pixel (or point) i; world: T_world_cam when there is one (a grown
// container's T_world_obj is world * its new T_cam_obj).
template <class PointOf>
void group_containers(std::vector<LocatedObject>& objects, const PointOf& point, std::uint32_t grid_width,
                      const segment::Plane& plane, const LocateParams& locate,
                      const std::optional<Eigen::Isometry3d>& world) {
  const auto points_of = [&](std::size_t k) {
    std::vector<Eigen::Vector3d> points;
    points.reserve(objects[k].indices.size());
    Eigen::Vector3f p;
    for (std::uint32_t i : objects[k].indices) {
      if (point(i, p)) points.push_back(p.cast<double>());
    }
    return points;
  };
  std::vector<ContainerRelation> relations;
  for (;;) {
    std::vector<PlacedBox> boxes;
    for (const LocatedObject& o : objects) boxes.push_back({o.T_cam_obj, o.length, o.width, o.height});
    relations = relate_containers(boxes, points_of, locate.containers);
    std::vector<bool> grew(objects.size(), false);
    for (std::size_t k = 0; k < objects.size(); ++k) {  // a piece's container is never a piece
      if (relations[k].role != ContainerRole::piece) continue;
      LocatedObject& container = objects[relations[k].container];
      container.indices.insert(container.indices.end(), objects[k].indices.begin(), objects[k].indices.end());
      container.point_count += objects[k].point_count;
      grew[relations[k].container] = true;
    }
    if (std::find(grew.begin(), grew.end(), true) == grew.end()) break;
    std::vector<LocatedObject> kept;
    for (std::size_t k = 0; k < objects.size(); ++k) {
      if (relations[k].role == ContainerRole::piece) continue;
      if (!grew[k]) {
        kept.push_back(std::move(objects[k]));
        continue;
      }
      std::vector<Eigen::Vector3f> points;
      std::vector<std::uint32_t> pixels;
      Eigen::Vector3f p;
      for (std::uint32_t i : objects[k].indices) {
        if (point(i, p)) points.push_back(p), pixels.push_back(i);
      }
      // Measured as its parts were: their depth smoothed along the rays on the pixel grid.
      const PixelGrid grid = grid_width > 0 ? PixelGrid{&pixels, grid_width} : PixelGrid{};
      LocatedObject joined = box_from_points(points, grid, plane, locate);
      joined.indices = std::move(objects[k].indices);
      joined.point_count = objects[k].point_count;
      if (world) joined.T_world_obj = *world * joined.T_cam_obj;
      kept.push_back(std::move(joined));
    }
    objects = std::move(kept);
  }
  // Largest first again (a container grew), then contents and held_by by the new indices.
  std::vector<std::size_t> order(objects.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return objects[a].point_count > objects[b].point_count; });
  std::vector<std::size_t> new_index(objects.size(), 0);
  for (std::size_t n = 0; n < order.size(); ++n) new_index[order[n]] = n;
  std::vector<LocatedObject> kept;
  kept.reserve(order.size());
  for (std::size_t k : order) kept.push_back(std::move(objects[k]));
  for (std::size_t k : order) {
    if (relations[k].role != ContainerRole::content) continue;
    const std::size_t container = new_index[relations[k].container];
    kept[new_index[k]].held_by = container;
    kept[container].contents.push_back(new_index[k]);
  }
  for (LocatedObject& o : kept) std::sort(o.contents.begin(), o.contents.end());
  objects = std::move(kept);
}

}  // namespace

segment::PreprocessParams LocateParams::default_segment() {
  segment::PreprocessParams p;
  p.use_clip = false;  // the deprojection clips (LocateParams::depth)
  p.plane.refit_sample_size = 20000;
  p.use_radius_filter = false;
  p.use_plane_set = true;
  // The support choice counts on 160 columns (segment::WorkspaceParams::choice_grid_width): every
  // 2nd point of the standard preset's 320 x 240 grid, every 4th of the accurate preset's 640 x 480,
  // all of the fast preset's 160 x 120, as the refit's search does. (The plane set itself on that
  // grid started the refit from less exact planes and lost the table top in 8 more of 200
  // synthetic rooms: docs/benchmarks.md.)
  p.workspace.choice_grid_width = 160;
  // The colour cut stays off: on the uoc rooms it split more than it joined (docs/benchmarks.md,
  // "Clutter"); `colour_breaks on` turns it on. The colour join is on: a composite of one colour
  // cut at its crease is one object again, two stacked objects of different colours stay two
  // (docs/benchmarks.md, "In rooms: colour across the crease"). Both need a colour image.
  p.breaks.join_same_colour = true;
  return p;
}

LocateParams LocateParams::fast() {
  LocateParams p;
  p.decimation = 4;
  p.segment.plane.sample_size = 500;
  p.segment.plane.max_iterations = 200;
  p.segment.plane.refit_sample_size = 5000;
  p.segment.dbscan.neighbourhood.max_window_px = 1;
  p.segment.dbscan.min_points = 5;
  p.segment.use_surface_breaks = false;
  p.segment.use_radius_filter = false;
  p.segment.use_occlusion_merge = false;
  p.segment.planes.max_planes = 1;
  p.sweep.coarse_step_rad = 2.0f * 0.0174533f;
  p.sweep.max_sweep_points = 2000;
  p.refine_yaw_range_rad = 0;
  return p;
}

LocateParams LocateParams::accurate() {
  LocateParams p;
  p.decimation = 1;
  p.segment.plane.sample_size = 5000;
  p.segment.plane.confidence = 0.99999;
  p.segment.plane.min_iterations = 200;
  p.segment.plane.refit_sample_size = 0;
  p.segment.plane.refit_rounds = 3;
  p.sweep.fine_step_rad = 0.00043633f;  // 0.025 degree
  p.sweep.max_sweep_points = 8000;
  // Every point in the pose: at full resolution the cap costs the D435 boxes 0.18 degree of yaw
  // and 1.1 mm of extent (medians), more than this preset's guards allow.
  p.max_pose_points = 0;
  return p;
}

LocateParams LocateParams::preset(const std::string& name) {
  if (name == "fast") return fast();
  if (name == "standard") return standard();
  if (name == "accurate") return accurate();
  throw InvalidArgument("LocateParams: unknown preset '" + name + "'; the presets are fast, standard and accurate");
}

void LocateParams::validate() const {
  const auto fail = [](const std::string& what) { throw InvalidArgument("LocateParams." + what); };
  if (decimation < 1 || decimation > 16) fail("decimation must be in [1, 16], got " + std::to_string(decimation));
  if (!(depth.min_depth_m >= 0) || !(depth.max_depth_m > depth.min_depth_m)) {
    fail("depth must have 0 <= min_depth_m < max_depth_m, got [" + std::to_string(depth.min_depth_m) + ", " +
         std::to_string(depth.max_depth_m) + "]");
  }
  if (min_object_points < 1) fail("min_object_points must be >= 1, got 0");
  if (!(height_quantile > 0.0f && height_quantile <= 1.0f)) {
    fail("height_quantile must be in (0, 1], got " + std::to_string(height_quantile));
  }
  if (!(top_window_m > 0.0f)) fail("top_window_m must be > 0 metres, got " + std::to_string(top_window_m));
  if (!(top_depth_m > top_window_m)) {
    fail("top_depth_m must be > top_window_m (" + std::to_string(top_window_m) + ") metres, got " + std::to_string(top_depth_m));
  }
  if (!(size_match_tolerance_m >= 0)) fail("size_match_tolerance_m must be >= 0 metres, got " + std::to_string(size_match_tolerance_m));
  if (!(extent_trim_fraction >= 0 && extent_trim_fraction < 0.5f)) {
    fail("extent_trim_fraction must be in [0, 0.5), got " + std::to_string(extent_trim_fraction));
  }
  if (!(refine_yaw_range_rad >= 0)) fail("refine_yaw_range_rad must be >= 0, got " + std::to_string(refine_yaw_range_rad));
  if (ray_smoothing_px < 0 || ray_smoothing_px > 16) {
    fail("ray_smoothing_px must be in [0, 16] pixels, got " + std::to_string(ray_smoothing_px));
  }
  if (threads < 1) fail("threads must be >= 1, got " + std::to_string(threads));
  if (size_m && !(size_m->x() > 0 && size_m->y() > 0)) fail("size_m (length, width) must be > 0 metres");
  flags.validate("LocateParams.flags");
  containers.validate("LocateParams.containers");
  segment.validate("LocateParams.segment");
}

PlaneLocator::PlaneLocator(const LocateParams& params) : params_(params) {
  params_.validate();
  params_.segment.threads = params_.threads;
}

LocatedObject box_on_plane(const PointCloud& cloud, const segment::Indices& indices, const segment::Plane& plane,
                           const LocateParams& params) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(indices.size());
  for (std::uint32_t i : indices) {
    if (i >= cloud.size()) {
      throw InvalidArgument("box_on_plane: index " + std::to_string(i) + " is outside the cloud of " +
                            std::to_string(cloud.size()) + " points");
    }
    points.emplace_back(cloud.x[i], cloud.y[i], cloud.z[i]);
  }
  const PixelGrid grid = cloud.is_organised() ? PixelGrid{&indices, cloud.width} : PixelGrid{};
  LocatedObject object = box_from_points(points, grid, plane, params);
  object.indices = indices;
  return object;
}

namespace {
void trim_extents(const std::vector<Eigen::Vector2f>& points, float fraction, Footprint& f) {
  if (points.size() < 8 || fraction <= 0.0f) return;
  const float c = std::cos(f.yaw), s = std::sin(f.yaw);
  std::vector<float> u(points.size()), v(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    u[i] = c * points[i].x() + s * points[i].y();
    v[i] = -s * points[i].x() + c * points[i].y();
  }
  const auto range = [fraction](std::vector<float>& x) {
    const auto lo = static_cast<std::ptrdiff_t>(fraction * static_cast<float>(x.size()));
    const auto hi = static_cast<std::ptrdiff_t>(x.size()) - 1 - lo;
    std::nth_element(x.begin(), x.begin() + lo, x.end());
    const float a = x[static_cast<std::size_t>(lo)];
    std::nth_element(x.begin(), x.begin() + hi, x.end());
    return std::make_pair(a, x[static_cast<std::size_t>(hi)]);
  };
  const auto [u0, u1] = range(u);
  const auto [v0, v1] = range(v);
  const float mu = (u0 + u1) / 2, mv = (v0 + v1) / 2;
  f.centre = {c * mu - s * mv, s * mu + c * mv};
  f.length = u1 - u0;
  f.width = v1 - v0;
}

// See LocateParams::top_window_m. Reorders `heights`.
float top_height(std::vector<float>& heights, const LocateParams& params) {
  const std::size_t q = std::min(heights.size() - 1, static_cast<std::size_t>(params.height_quantile * static_cast<float>(heights.size())));
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(q), heights.end());
  const float high = heights[q];
  if (!(high > 0.0f)) return 0.0f;
  // The top is the highest surface: only points within top_depth_m below the quantile compete, so
  // that the wider shoulder of a composite (a small cylinder on a larger one, whose annulus holds
  // more points than the small top) is not taken for the top.
  const float floor_h = std::max(0.5f * high, high - params.top_depth_m);
  std::vector<float> upper;
  for (float h : heights)
    if (h >= floor_h) upper.push_back(h);
  const Segment slab = find_segment(upper, params.top_window_m);  // sorts `upper`
  const auto first = std::lower_bound(upper.begin(), upper.end(), slab.begin);
  const auto mid = first + static_cast<std::ptrdiff_t>(slab.count / 2);
  return std::max(0.0f, *mid);
}
}  // namespace

namespace {
// The box of box_on_plane, its yaw from `points` as measured and its extents, centre and height
// from the same points smoothed along their rays on `grid` (ray_smoothing.hpp; as measured without
// a grid). The yaw stays on the measured points: the smoothing rounds an object's convex vertical
// edges (the fit spans both faces there), which turned the yaw of the CLI demo's boxes by up to
// 0.5 degree, while the extents it sharpens are what the noise along the rays had spread. Only
// the points the box uses (at most max_pose_points) are smoothed, each over all of the object's.
LocatedObject box_from_points(const std::vector<Eigen::Vector3f>& points, const PixelGrid& grid,
                              const segment::Plane& plane, const LocateParams& params) {
  const Eigen::Vector3f n = plane.normal;
  Eigen::Vector3f e1, e2;
  plane_basis(n, e1, e2);
  const Eigen::Vector3f origin = -plane.d * n;  // the plane's point nearest the camera centre

  std::vector<Eigen::Vector2f> footprint_points, smoothed_footprint;
  std::vector<float> heights;
  footprint_points.reserve(std::min(points.size(), params.max_pose_points == 0 ? points.size() : params.max_pose_points));
  smoothed_footprint.reserve(footprint_points.capacity());
  heights.reserve(footprint_points.capacity());
  if (!plane.normal.allFinite() || !std::isfinite(plane.d) || std::abs(plane.normal.norm() - 1.0f) > 1e-3f) {
    throw InvalidArgument("box_on_plane: the plane's normal must be a finite unit vector and d finite");
  }
  std::size_t valid = 0;
  for (const Eigen::Vector3f& q : points) valid += q.allFinite() ? 1u : 0u;  // NaN: in no footprint
  // LocateParams::max_pose_points: every stride-th valid point, in their order.
  const std::size_t cap = params.max_pose_points;
  const std::size_t stride = cap == 0 || valid <= cap ? 1 : (valid + cap - 1) / cap;
  std::vector<std::size_t> used;
  used.reserve(footprint_points.capacity());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) continue;
    if (k++ % stride == 0) used.push_back(i);
  }
  std::vector<Eigen::Vector3f> smoothed;
  if (grid.pixels != nullptr) {
    smoothed = smoothed_along_rays(*grid.pixels, grid.width, params.ray_smoothing_px, points, used);
  } else {
    for (std::size_t i : used) smoothed.push_back(points[i]);
  }
  for (std::size_t j = 0; j < used.size(); ++j) {
    const Eigen::Vector3f p = points[used[j]] - origin;
    footprint_points.emplace_back(p.dot(e1), p.dot(e2));
    const Eigen::Vector3f q = (smoothed[j].allFinite() ? smoothed[j] : points[used[j]]) - origin;
    smoothed_footprint.emplace_back(q.dot(e1), q.dot(e2));
    heights.push_back(q.dot(n));
  }

  LocatedObject object;
  object.point_count = valid;
  if (heights.empty()) return object;
  Footprint f;
  if (params.size_m) {
    const float length = std::max(params.size_m->x(), params.size_m->y());
    const float width = std::min(params.size_m->x(), params.size_m->y());
    f = fit_footprint_with_size(footprint_points, length, width, params.sweep);
    // The segments of the given length sit where the points are densest, which pulls them towards
    // a visible side face (D435 boxes: 2.8 mm median, 8.2 mm p90). When the points' own extent at
    // that yaw matches the given size the whole footprint is in view, and its middle is the better
    // centre (2.0 / 4.6 mm); a partly hidden object keeps the segments' centre.
    Footprint measured = f;
    trim_extents(smoothed_footprint, params.extent_trim_fraction, measured);
    const float tol = params.size_match_tolerance_m;
    if (std::abs(measured.length - length) <= tol && std::abs(measured.width - width) <= tol) f.centre = measured.centre;
  } else {
    // The minimum-area rectangle gives the yaw; its extents are those of the hull, which the few
    // flying pixels and noisy edge points a depth sensor leaves around an object inflate (by
    // 10-15 mm on D435 boxes). Measure the extents as the 0.5-99.5 % range along the rectangle's
    // axes instead, centred on it.
    f = fit_footprint_min_area(footprint_points);
    trim_extents(footprint_points, params.extent_trim_fraction, f);
    // The hull's edges set that rectangle's yaw, and a few noisy edge points tilt them (median
    // 0.74, p90 4.1 degrees on D435 boxes). [PlaneIso]'s sweep with the measured extents, within
    // refine_yaw_range_rad of it, counts every point instead (0.48 / 2.2 degrees).
    if (params.refine_yaw_range_rad > 0 && f.length > 0.005f && f.width > 0.005f) {
      YawSweepParams sweep = params.sweep;
      sweep.search_centre_rad = f.yaw;
      sweep.search_half_range_rad = params.refine_yaw_range_rad;
      // A refinement: 0.1-degree steps on 2000 points are as good here as 0.05 on 4000 (median
      // 0.47 against 0.44 degrees on D435 boxes) at a quarter of the cost.
      sweep.fine_step_rad = std::max(sweep.fine_step_rad, 0.0017453f);
      sweep.max_sweep_points = std::min<std::size_t>(sweep.max_sweep_points, 2000);
      f.yaw = fit_yaw_with_size(footprint_points, f.length, f.width, sweep);
    }
    trim_extents(smoothed_footprint, params.extent_trim_fraction, f);  // at that yaw
  }
  object.height = top_height(heights, params);
  object.length = f.length;
  object.width = f.width;

  const Eigen::Vector3f x_obj = std::cos(f.yaw) * e1 + std::sin(f.yaw) * e2;
  Eigen::Matrix3d R;
  R.col(0) = x_obj.cast<double>();
  R.col(1) = n.cross(x_obj).cast<double>();
  R.col(2) = n.cast<double>();
  const Eigen::Vector3f centre = origin + f.centre.x() * e1 + f.centre.y() * e2 + 0.5f * object.height * n;
  object.T_cam_obj.linear() = R;
  object.T_cam_obj.translation() = centre.cast<double>();
  return object;
}
}  // namespace

LocatedObject box_on_plane(const std::vector<Eigen::Vector3f>& points, const segment::Plane& plane,
                           const LocateParams& params) {
  return box_from_points(points, PixelGrid{}, plane, params);
}

namespace {
// T_world_obj = T_world_cam T_cam_obj is only a pose when T_world_cam is one.
void check_world_from_camera(const std::optional<Eigen::Isometry3d>& T_world_cam) {
  if (!T_world_cam) return;
  if (!T_world_cam->matrix().allFinite() || !is_rotation(T_world_cam->linear(), 1e-4)) {
    throw InvalidArgument("locate: T_world_cam is not a rigid transform (its rotation part is not orthonormal with "
                          "determinant +1 within 1e-4, or it holds NaN/Inf)");
  }
}

void reset(LocateResult& r) {
  r.reason = segment::Reason::ok;
  r.message.clear();
  r.plane = segment::Plane{};
  r.planes.clear();
  r.support_index = 0;
  r.plane_indices.clear();
  r.objects.clear();
  r.world_frame.reset();
  r.timings = LocateTimings{};
}
}  // namespace

LocateResult PlaneLocator::locate(const DepthImage& depth, const CameraIntrinsics& camera,
                                  const std::optional<Eigen::Isometry3d>& T_world_cam, const Region& region) {
  LocateResult result;
  locate(depth, camera, T_world_cam, region, result);
  return result;
}

LocateResult PlaneLocator::locate(const PointCloud& cloud, const std::optional<Eigen::Isometry3d>& T_world_cam,
                                  const Region& region) {
  LocateResult result;
  locate(cloud, T_world_cam, region, result);
  return result;
}

void PlaneLocator::locate(const DepthImage& depth, const CameraIntrinsics& camera,
                          const std::optional<Eigen::Isometry3d>& T_world_cam, const Region& region,
                          LocateResult& result) {
  locate(depth, camera, T_world_cam, region, nullptr, result);
}

namespace {
// The colour of every step-th pixel into the (decimated) cloud's rgba, for the surface-break split.
void attach_colour(const ColorImage& color, int step, PointCloud& cloud) {
  cloud.rgba.resize(cloud.size());
  for (std::uint32_t v = 0; v < cloud.height; ++v) {
    for (std::uint32_t u = 0; u < cloud.width; ++u) {
      const std::uint8_t* p = &color.at(static_cast<int>(u) * step, static_cast<int>(v) * step);
      cloud.rgba[static_cast<std::size_t>(v) * cloud.width + u] = pack_rgba(p[0], p[1], p[2]);
    }
  }
}
}  // namespace

void PlaneLocator::locate(const DepthImage& depth, const CameraIntrinsics& camera,
                          const std::optional<Eigen::Isometry3d>& T_world_cam, const Region& region,
                          const ColorImage* color, LocateResult& result) {
  const Stopwatch start;
  if (color != nullptr && (color->channels != 3 || color->width != depth.width || color->height != depth.height)) {
    throw InvalidArgument("locate: the colour image is " + std::to_string(color->width) + "x" +
                          std::to_string(color->height) + "x" + std::to_string(color->channels) +
                          " but must be 3-channel and the depth image's " + std::to_string(depth.width) + "x" +
                          std::to_string(depth.height));
  }
  check_world_from_camera(T_world_cam);
  reset(result);
  if (params_.decimation == 1) {
    geometry::depth_to_cloud(depth, camera, params_.depth, cloud_);
    if (color != nullptr) attach_colour(*color, 1, cloud_);
    result.timings.deproject_ms = start.ms();
    region.validate(static_cast<int>(cloud_.width), static_cast<int>(cloud_.height));
    const CloudFrame full(cloud_);
    run(cloud_, 1, &full, T_world_cam, region, result);
  } else {
    // The decimated frame is what a camera with the focal lengths and principal point divided by
    // the step sees of every step-th pixel: deproject exactly that (geometry/decimation.hpp).
    const int s = params_.decimation;
    CameraIntrinsics coarse_camera;
    geometry::decimate_depth(depth, camera, s, coarse_depth_, coarse_camera);
    geometry::depth_to_cloud(coarse_depth_, coarse_camera, params_.depth, cloud_);
    if (color != nullptr) attach_colour(*color, s, cloud_);
    result.timings.deproject_ms = start.ms();
    region.validate(depth.width, depth.height);
    const DepthFrame full(depth, camera, params_.depth);
    run(cloud_, static_cast<std::uint32_t>(s), &full, T_world_cam, region, result);
  }
  result.timings.total_ms = start.ms();
}

void PlaneLocator::locate(const PointCloud& cloud, const std::optional<Eigen::Isometry3d>& T_world_cam,
                          const Region& region, LocateResult& result) {
  const Stopwatch start;
  check_world_from_camera(T_world_cam);
  reset(result);
  if (!cloud.is_organised()) {
    if (!region.empty()) {
      throw InvalidArgument("locate: a region of interest, mask or labels need an organised cloud (a depth frame)");
    }
    run(cloud, 1, static_cast<const CloudFrame*>(nullptr), T_world_cam, region, result);
  } else {
    region.validate(static_cast<int>(cloud.width), static_cast<int>(cloud.height));
    const CloudFrame full(cloud);
    if (params_.decimation == 1) {
      run(cloud, 1, &full, T_world_cam, region, result);
    } else {
      geometry::decimate_organised(cloud, params_.decimation, cloud_);
      result.timings.deproject_ms = start.ms();
      run(cloud_, static_cast<std::uint32_t>(params_.decimation), &full, T_world_cam, region, result);
    }
  }
  result.timings.total_ms = start.ms();
}

template <class Pixels>
void PlaneLocator::run(const PointCloud& coarse, std::uint32_t step, const Pixels* full,
                       const std::optional<Eigen::Isometry3d>& T_world_cam, const Region& region,
                       LocateResult& result) {
  // 1-3. The segmentation chain on the (decimated) frame: the support plane, what stands on it
  // (only inside the search region), clusters split where the surface breaks. Sizes are counted on
  // the decimated grid, where an object has step^2 fewer points.
  const std::size_t step2 = static_cast<std::size_t>(step) * step;
  const std::size_t min_coarse_points = std::max<std::size_t>(1, params_.min_object_points / step2);
  segment::PreprocessParams chain = params_.segment;
  chain.min_object_points = min_coarse_points;
  chain.breaks.min_piece_points = std::max<std::size_t>(1, chain.breaks.min_piece_points / step2);
  // The world's up in the camera frame: the support plane faces it.
  if (T_world_cam) chain.workspace.up = (T_world_cam->linear().transpose() * Eigen::Vector3d::UnitZ()).cast<float>();
  segment::SearchFilter search;
  if (region.roi || region.mask) {
    search = [&](std::uint32_t i) {
      return region.contains(static_cast<int>((i % coarse.width) * step), static_cast<int>((i / coarse.width) * step));
    };
  }
  segment::preprocess(coarse, chain, chain_, search);
  const segment::StageTimes& times = chain_.times;
  result.timings.plane_ms = times.plane_ms;
  result.timings.choice_ms = times.choice_ms;
  result.timings.removal_ms = times.removal_ms;
  result.timings.workspace_ms = times.workspace_ms;
  result.timings.cluster_ms = times.filter_ms + times.dbscan_ms + times.breaks_ms + times.occlusion_ms;
  if (!chain_.plane.ok()) {  // no plane: the fit's own reason and message
    result.reason = chain_.plane.reason;
    result.message = chain_.plane.message;
    return;
  }
  if (chain_.reason == segment::Reason::too_few_points) {  // the chain's clip left too few points
    result.reason = chain_.reason;
    result.message = chain_.message;
    return;
  }
  result.plane = chain_.plane.plane;
  // Without a given T_world_cam the support plane fixes the camera's height, pitch and roll, and a
  // world frame by convention (world_frame.hpp); a plane through the camera centre fixes none.
  std::optional<Eigen::Isometry3d> world = T_world_cam;
  if (!T_world_cam && std::abs(result.plane.d) >= 1e-9f) {
    result.world_frame = camera_on_plane(result.plane.normal.cast<double>(), result.plane.d);
    world = result.world_frame->T_world_cam;
  }
  for (std::size_t k = 0; k < chain_.planes.planes.size(); ++k) {
    const segment::FoundPlane& f = chain_.planes.planes[k];
    result.planes.push_back({f.plane, f.inliers.size(), f.extent_points, f.extent.area_m2(), chain_.support.standing[k]});
  }
  result.support_index = chain_.support.index;
  Stopwatch t;
  if (params_.report_plane_points) {
    if (full != nullptr && step > 1) {
      full_resolution_plane_points(*full, result.plane, params_.segment.removal.distance_m, result.plane_indices);
    } else {
      result.plane_indices = chain_.removal.plane;
    }
  }
  result.timings.removal_ms += t.ms();

  // 4. A box per cluster (or per given label), largest first, from its full-resolution points.
  t.restart();
  const bool workspace = chain.use_plane_set && chain.workspace.restrict;
  if (region.labels && full != nullptr) {
    // The caller's segments obey the same workspace as the clusters: inside it, of an object's size.
    std::vector<segment::Indices> indices;
    std::vector<std::vector<Eigen::Vector3f>> points;
    const segment::FoundPlane* support = workspace ? &chain_.planes.planes[chain_.support.index] : nullptr;
    gather_labels(*full, result.plane, params_, region, support, indices, points);
    for (std::size_t k = 0; k < indices.size(); ++k) {
      if (points[k].size() < params_.min_object_points) continue;
      LocatedObject object = box_from_points(points[k], PixelGrid{&indices[k], full->width()}, result.plane, params_);
      if (workspace && !workspace_sized(object, chain.workspace)) continue;
      object.indices = std::move(indices[k]);
      if (world) object.T_world_obj = *world * object.T_cam_obj;
      result.objects.push_back(std::move(object));
    }
  } else {
    const std::size_t standing = (search ? chain_.searched : workspace ? chain_.workspace : chain_.removal.rest).size();
    if (standing < min_coarse_points) {
      result.reason = segment::Reason::nothing_found;
      result.message = "nothing on the plane: " + std::to_string(standing * step2) + " points above it" +
                       (region.roi || region.mask ? " in the search region" : "");
      result.timings.pose_ms = t.ms();
      return;
    }
    segment::Indices indices;
    std::vector<Eigen::Vector3f> points;
    for (const segment::Indices& c : chain_.objects.clusters) {
      if (full != nullptr) {
        gather_full_resolution(coarse, c, step, *full, result.plane, params_, region, indices, points);
      } else {
        indices = c;
        points.clear();
        for (std::uint32_t i : indices) points.emplace_back(coarse.x[i], coarse.y[i], coarse.z[i]);
      }
      if (points.size() < params_.min_object_points) continue;
      const PixelGrid grid = full != nullptr ? PixelGrid{&indices, full->width()} : PixelGrid{};
      LocatedObject object = box_from_points(points, grid, result.plane, params_);
      if (workspace && !workspace_sized(object, chain.workspace)) continue;
      object.indices = indices;
      if (world) object.T_world_obj = *world * object.T_cam_obj;
      result.objects.push_back(std::move(object));
    }
  }
  // Gathering can reorder two clusters of nearly the same size: keep "largest first" exact.
  std::stable_sort(result.objects.begin(), result.objects.end(),
                   [](const LocatedObject& a, const LocatedObject& b) { return a.point_count > b.point_count; });
  // Containers: a piece joined to its container, a content marked as held (containers.hpp).
  if (!region.labels && params_.containers.enabled && result.objects.size() > 1) {
    const auto point = [&](std::uint32_t i, Eigen::Vector3f& p) {
      if (full == nullptr) {
        p = {coarse.x[i], coarse.y[i], coarse.z[i]};
        return true;
      }
      return full->point(i % full->width(), i / full->width(), p);
    };
    group_containers(result.objects, point, full == nullptr ? 0u : full->width(), result.plane, params_, world);
  }
  // 5. Whether each object is seen whole: on the full-resolution grid, all objects at once (a
  // neighbour's owner is one lookup).
  if (full != nullptr && !result.objects.empty()) {
    std::vector<const std::vector<std::uint32_t>*> pixels;
    for (const LocatedObject& o : result.objects) pixels.push_back(&o.indices);
    const PointAt point = [full](std::uint32_t u, std::uint32_t v, Eigen::Vector3f& p) { return full->point(u, v, p); };
    const std::vector<ObjectFlags> flags = object_flags(pixels, full->width(), full->height(), point, result.plane,
                                                        params_.segment.removal.distance_m, region, params_.flags);
    for (std::size_t k = 0; k < flags.size(); ++k) {
      result.objects[k].truncated = flags[k].truncated;
      result.objects[k].occluded = flags[k].occluded;
    }
  }
  result.timings.pose_ms = t.ms();
  if (result.objects.empty()) {
    result.reason = segment::Reason::nothing_found;
    result.message = "nothing on the plane: no " + std::string(region.labels ? "label" : "cluster") + " of at least " +
                     std::to_string(params_.min_object_points) + " points";
  }
}

}  // namespace pose6d::estimate
