#include "pose6d/geometry/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"

namespace pose6d::geometry {

namespace {

// A voxel's integer coordinates packed into one 64-bit key (21 bits each, offset to be unsigned),
// so that sorting the keys groups each voxel's points together. 2^21 voxels per axis covers
// +-10 km at 1 cm; points beyond that range are rejected rather than wrapped.
constexpr std::int64_t kAxisBits = 21;
constexpr std::int64_t kAxisOffset = std::int64_t{1} << (kAxisBits - 1);

bool voxel_key(float x, float y, float z, double inv_size, std::uint64_t& key) {
  const double c[3] = {std::floor(x * inv_size), std::floor(y * inv_size), std::floor(z * inv_size)};
  key = 0;
  for (double ci : c) {
    if (ci < -kAxisOffset || ci >= kAxisOffset) return false;
    key = (key << kAxisBits) | static_cast<std::uint64_t>(static_cast<std::int64_t>(ci) + kAxisOffset);
  }
  return true;
}

}  // namespace

PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size_m) {
  if (!std::isfinite(voxel_size_m) || voxel_size_m <= 0.0) {
    throw InvalidArgument("voxel_downsample: voxel size must be finite and > 0, got " + std::to_string(voxel_size_m));
  }
  const double inv = 1.0 / voxel_size_m;

  // (key, point index) for every valid point, sorted: each run of equal keys is one voxel.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint64_t key = 0;
    if (cloud.valid(i) && voxel_key(cloud.x[i], cloud.y[i], cloud.z[i], inv, key)) {
      keyed.emplace_back(key, static_cast<std::uint32_t>(i));
    }
  }
  std::sort(keyed.begin(), keyed.end());

  PointCloud out;
  const bool color = cloud.has_color();
  const bool normals = cloud.has_normals();
  const bool labels = cloud.has_labels();
  for (std::size_t begin = 0; begin < keyed.size();) {
    std::size_t end = begin;
    double sx = 0, sy = 0, sz = 0, sr = 0, sg = 0, sb = 0, sa = 0, snx = 0, sny = 0, snz = 0;
    for (; end < keyed.size() && keyed[end].first == keyed[begin].first; ++end) {
      const std::uint32_t i = keyed[end].second;
      sx += cloud.x[i];
      sy += cloud.y[i];
      sz += cloud.z[i];
      if (color) {
        sr += red(cloud.rgba[i]);
        sg += green(cloud.rgba[i]);
        sb += blue(cloud.rgba[i]);
        sa += alpha(cloud.rgba[i]);
      }
      if (normals) {
        snx += cloud.nx[i];
        sny += cloud.ny[i];
        snz += cloud.nz[i];
      }
    }
    const double n = static_cast<double>(end - begin);
    out.x.push_back(static_cast<float>(sx / n));
    out.y.push_back(static_cast<float>(sy / n));
    out.z.push_back(static_cast<float>(sz / n));
    if (color) {
      auto avg = [n](double s) { return static_cast<std::uint8_t>(std::lround(s / n)); };
      out.rgba.push_back(pack_rgba(avg(sr), avg(sg), avg(sb), avg(sa)));
    }
    if (normals) {
      const double len = std::sqrt(snx * snx + sny * sny + snz * snz);
      const double k = len > 0 ? 1.0 / len : 0.0;
      out.nx.push_back(static_cast<float>(snx * k));
      out.ny.push_back(static_cast<float>(sny * k));
      out.nz.push_back(static_cast<float>(snz * k));
    }
    if (labels) out.label.push_back(cloud.label[keyed[begin].second]);
    begin = end;
  }
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  return out;
}

}  // namespace pose6d::geometry
