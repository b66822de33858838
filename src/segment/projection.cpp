#include <unordered_map>

#include "detail.hpp"
#include "pose6d/core/statistics.hpp"
#include "pose6d/segment/neighbourhood.hpp"

namespace pose6d::segment {

void ProjectionParams::validate() const { validate("ProjectionParams"); }

void ProjectionParams::validate(const std::string& path) const {
  detail::check_field(std::isfinite(focal_px) && focal_px >= 0.0, path, "focal_px", "finite and >= 0 (0 = estimate)",
                      detail::num(focal_px));
  detail::check_finite_positive(pixel_density, path, "pixel_density");
  detail::check_field(max_pixels >= 16, path, "max_pixels", ">= 16", std::to_string(max_pixels));
}

void organise_by_projection(const PointCloud& cloud, const Indices& indices, const ProjectionParams& params,
                            OrganisedProjection& out) {
  params.validate();
  detail::check_cloud(cloud, "organise_by_projection: cloud");
  detail::check_indices(cloud, indices, "organise_by_projection: indices");
  constexpr std::uint32_t none = OrganisedProjection::kNone;
  const std::size_t n = indices.size();
  out.pixel_of.assign(n, none);
  out.source.clear();
  out.cloud = PointCloud{};

  // Angular coordinates a = x / z, b = y / z of the points in front of the camera.
  std::vector<float> a(n), b(n);
  std::vector<std::uint32_t> front;
  front.reserve(n);
  float amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint32_t i = indices[p];
    if (!detail::valid_point(cloud, i) || !(cloud.z[i] > 0.0f)) continue;
    a[p] = cloud.x[i] / cloud.z[i];
    b[p] = cloud.y[i] / cloud.z[i];
    if (!std::isfinite(a[p]) || !std::isfinite(b[p])) continue;
    front.push_back(static_cast<std::uint32_t>(p));
    amin = std::min(amin, a[p]);
    amax = std::max(amax, a[p]);
    bmin = std::min(bmin, b[p]);
    bmax = std::max(bmax, b[p]);
  }
  if (front.size() < 3) {
    out.reason = Reason::too_few_points;
    out.message = "organise_by_projection: " + std::to_string(front.size()) + " points in front of the viewpoint";
    return;
  }

  double focal = params.focal_px;
  if (focal == 0.0) {
    // The median nearest-neighbour spacing in (a, b) over a sample of points, found in a 2D hash
    // grid whose cells (a first guess of the spacing from the area) hold a few points each.
    const double area = std::max(1e-12, double(amax - amin) * double(bmax - bmin));
    const double guess = std::max(1e-7, std::sqrt(area / static_cast<double>(front.size())));
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
    const auto cell_key = [&](std::int64_t ca, std::int64_t cb) {
      return (static_cast<std::uint64_t>(ca + (1ll << 31)) << 32) ^ static_cast<std::uint64_t>(cb + (1ll << 31));
    };
    // Clamped before the conversion: with all points on one line (area 0, guess 1e-7) a far point
    // would be a cell beyond the 64-bit range (undefined behaviour); clamped cells merely hold more.
    const auto cell_of = [&](float v, float vmin) {
      const double c = std::floor((double(v) - double(vmin)) / guess);
      return static_cast<std::int64_t>(std::min(c, double(1 << 30)));
    };
    const auto ca_of = [&](float v) { return cell_of(v, amin); };
    const auto cb_of = [&](float v) { return cell_of(v, bmin); };
    for (std::uint32_t p : front) cells[cell_key(ca_of(a[p]), cb_of(b[p]))].push_back(p);
    std::vector<double> nn;
    const std::size_t stride = std::max<std::size_t>(1, front.size() / 2048);
    for (std::size_t k = 0; k < front.size(); k += stride) {
      const std::uint32_t p = front[k];
      const std::int64_t ca = ca_of(a[p]), cb = cb_of(b[p]);
      double best = INFINITY;
      for (std::int64_t db = -1; db <= 1; ++db)
        for (std::int64_t da = -1; da <= 1; ++da) {
          const auto it = cells.find(cell_key(ca + da, cb + db));
          if (it == cells.end()) continue;
          for (std::uint32_t q : it->second) {
            const double d = std::hypot(double(a[q]) - a[p], double(b[q]) - b[p]);
            if (q != p && d > 0.0 && d < best) best = d;
          }
        }
      if (std::isfinite(best)) nn.push_back(best);
    }
    double pitch = guess;
    if (!nn.empty()) pitch = median(std::move(nn));
    focal = params.pixel_density / pitch;
  }
  // Fit the image under max_pixels and 65535 pixels a side, in double precision: with the points on
  // one line (one of the ranges 0) or closely spaced around a far point, the first guess can be
  // beyond any size_t (and the single-row case once skipped the limits: gigabytes for collinear
  // points). At least 2 rows: a single row would not be "organised".
  const auto dims = [&](double f, double& w, double& h) {
    w = std::ceil((double(amax) - double(amin)) * f) + 1.0;
    h = std::max(2.0, std::ceil((double(bmax) - double(bmin)) * f) + 1.0);
  };
  const double max_pixels = static_cast<double>(params.max_pixels);
  double Wd = 0, Hd = 0;
  dims(focal, Wd, Hd);
  while (Wd * Hd > max_pixels || Wd > 65535.0 || Hd > 65535.0) {
    focal *= std::min({std::sqrt(max_pixels / (Wd * Hd)), 65535.0 / Wd, 65535.0 / Hd}) * 0.999;
    dims(focal, Wd, Hd);
  }
  const auto W = static_cast<std::size_t>(Wd), H = static_cast<std::size_t>(Hd);
  out.focal_px = focal;
  out.cx = -double(amin) * focal;
  out.cy = -double(bmin) * focal;
  out.source.assign(W * H, none);
  for (std::uint32_t p : front) {
    const auto u = static_cast<std::size_t>(std::min<double>(double(W - 1), std::max(0.0, std::round(a[p] * focal + out.cx))));
    const auto v = static_cast<std::size_t>(std::min<double>(double(H - 1), std::max(0.0, std::round(b[p] * focal + out.cy))));
    const std::size_t pix = v * W + u;
    out.pixel_of[p] = static_cast<std::uint32_t>(pix);
    const std::uint32_t s = out.source[pix];
    // Per pixel the point nearest to the sensor (ties: the earlier position).
    if (s == none || cloud.z[indices[p]] < cloud.z[indices[s]]) out.source[pix] = p;
  }
  PointCloud& c = out.cloud;
  c.x.assign(W * H, NAN);
  c.y.assign(W * H, NAN);
  c.z.assign(W * H, NAN);
  c.width = static_cast<std::uint32_t>(W);
  c.height = static_cast<std::uint32_t>(H);
  for (std::size_t pix = 0; pix < W * H; ++pix) {
    const std::uint32_t s = out.source[pix];
    if (s == none) continue;
    const std::uint32_t i = indices[s];
    c.x[pix] = cloud.x[i];
    c.y[pix] = cloud.y[i];
    c.z[pix] = cloud.z[i];
  }
  out.reason = Reason::ok;
  out.message.clear();
}

}  // namespace pose6d::segment
