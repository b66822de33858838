#include "pose6d/estimate/object_flags.hpp"

#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::estimate {

void ObjectFlagParams::validate() const { validate("ObjectFlagParams"); }

void ObjectFlagParams::validate(const std::string& path) const {
  require_param(border_margin_px >= 0, (path + ".border_margin_px").c_str(), ">= 0", border_margin_px);
  require_param(probe_px >= 1, (path + ".probe_px").c_str(), ">= 1", probe_px);
  require_param(std::isfinite(occluder_margin_m) && occluder_margin_m > 0, (path + ".occluder_margin_m").c_str(),
                "finite and > 0", occluder_margin_m);
  require_param(min_hidden_fraction >= 0 && min_hidden_fraction <= 1, (path + ".min_hidden_fraction").c_str(),
                "in [0, 1]", min_hidden_fraction);
}

std::vector<ObjectFlags> object_flags(const std::vector<const std::vector<std::uint32_t>*>& objects,
                                      std::uint32_t width, std::uint32_t height, const PointAt& point,
                                      const segment::Plane& plane, double plane_distance_m, const Region& region,
                                      const ObjectFlagParams& params) {
  params.validate();
  const std::size_t n = static_cast<std::size_t>(width) * height;
  // Which object each pixel belongs to (0 = none): one frame-sized image for all objects, so that a
  // neighbour's owner is one lookup.
  std::vector<std::uint32_t> owner(n, 0);
  for (std::size_t k = 0; k < objects.size(); ++k) {
    for (std::uint32_t i : *objects[k]) {
      if (i >= n) {
        throw InvalidArgument("object_flags: pixel " + std::to_string(i) + " is outside the " + std::to_string(width) +
                              "x" + std::to_string(height) + " image");
      }
      owner[i] = static_cast<std::uint32_t>(k + 1);
    }
  }
  const bool restricted = region.roi || region.mask;
  const auto m = static_cast<std::uint32_t>(params.border_margin_px);
  const auto margin = static_cast<float>(params.occluder_margin_m);
  const auto plane_band = static_cast<float>(plane_distance_m);
  constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};

  std::vector<ObjectFlags> flags(objects.size());
  for (std::size_t k = 0; k < objects.size(); ++k) {
    ObjectFlags& f = flags[k];
    const auto id = static_cast<std::uint32_t>(k + 1);
    for (std::uint32_t i : *objects[k]) {
      const std::uint32_t u = i % width, v = i / width;
      if (u < m || v < m || u + m >= width || v + m >= height) f.truncated = true;
      // Inside the object (its four neighbours its own, none off the image): nothing to probe.
      // Most of an object's pixels are, and this is four lookups without the bounds arithmetic.
      if (u > 0 && v > 0 && u + 1 < width && v + 1 < height && owner[i - 1] == id && owner[i + 1] == id &&
          owner[i - width] == id && owner[i + width] == id) {
        continue;
      }
      bool silhouette = false, hidden = false, unknown = false;
      // The pixel's own point is read only at the silhouette: most of an object's pixels are
      // inside it, and the read is a call through PointAt.
      Eigen::Vector3f p;
      int own = -1;  // unknown yet
      for (int d = 0; d < 4; ++d) {
        const long nu = static_cast<long>(u) + kDu[d], nv = static_cast<long>(v) + kDv[d];
        if (nu < 0 || nv < 0 || nu >= static_cast<long>(width) || nv >= static_cast<long>(height)) continue;
        if (owner[static_cast<std::size_t>(nv) * width + static_cast<std::size_t>(nu)] == id) continue;
        silhouette = true;
        if (restricted && !region.contains(static_cast<int>(nu), static_cast<int>(nv))) f.truncated = true;
        if (hidden) continue;
        if (own < 0) own = point(u, v, p) ? 1 : 0;
        if (own == 0) continue;
        // The first valid pixel outwards (within probe_px) decides this side.
        bool found = false, nearer = false;
        for (int s = 1; s <= params.probe_px; ++s) {
          const long qu = static_cast<long>(u) + s * kDu[d], qv = static_cast<long>(v) + s * kDv[d];
          if (qu < 0 || qv < 0 || qu >= static_cast<long>(width) || qv >= static_cast<long>(height)) break;
          if (owner[static_cast<std::size_t>(qv) * width + static_cast<std::size_t>(qu)] == id) {
            found = true;  // the object again (a hole in it): nothing hides it here
            break;
          }
          Eigen::Vector3f q;
          if (!point(static_cast<std::uint32_t>(qu), static_cast<std::uint32_t>(qv), q)) continue;
          found = true;
          const bool on_plane = std::abs(plane.normal.dot(q) + plane.d) <= plane_band;
          nearer = !on_plane && q.z() < p.z() - margin;
          break;
        }
        // Off the image edge within the probe is truncation's business, not a hidden pixel.
        const long eu = static_cast<long>(u) + params.probe_px * kDu[d], ev = static_cast<long>(v) + params.probe_px * kDv[d];
        const bool probe_in_image = eu >= 0 && ev >= 0 && eu < static_cast<long>(width) && ev < static_cast<long>(height);
        const bool missing = !found && probe_in_image;
        hidden = nearer || (missing && params.missing_depth_hides);
        unknown = unknown || missing;
      }
      if (silhouette) ++f.silhouette_pixels;
      if (hidden) {
        ++f.hidden_pixels;
      } else if (unknown) {
        ++f.unknown_pixels;
      }
    }
    f.occluded = f.hidden_pixels >= params.min_hidden_pixels &&
                 static_cast<double>(f.hidden_pixels) >= params.min_hidden_fraction * static_cast<double>(f.silhouette_pixels);
  }
  return flags;
}

}  // namespace pose6d::estimate
