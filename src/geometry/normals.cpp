#include "pose6d/geometry/normals.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"

namespace pose6d::geometry {

namespace {

[[noreturn]] void bad_field(const char* params, const char* field, const std::string& range, double value) {
  throw InvalidArgument(std::string(params) + "::" + field + " must be " + range + ", got " + std::to_string(value));
}

// Sums of the neighbours' offsets from the point itself, in double: offsets keep the numbers
// small (a 1 cm neighbourhood 1 m away would otherwise lose four digits to cancellation).
struct Moments {
  int n = 0;
  double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  void add(double dx, double dy, double dz) {
    ++n;
    sx += dx, sy += dy, sz += dz;
    sxx += dx * dx, sxy += dx * dy, sxz += dx * dz;
    syy += dy * dy, syz += dy * dz, szz += dz * dz;
  }
};

// The eigenvector of the covariance's smallest eigenvalue [PCANormals], turned to face the viewpoint
// (`to_viewpoint` = viewpoint - p). False when the neighbours lie on a line or a point: the middle
// eigenvalue vanishes next to the largest, and no plane is defined. "Vanishes" is below 1e-6 of
// the largest (an in-plane aspect ratio of 1000), well above the closed-form solver's error, which
// gives exactly collinear points a middle eigenvalue of about 4e-9 of the largest.
bool pca_normal(const Moments& m, const Eigen::Vector3d& to_viewpoint, Eigen::Vector3f& normal) {
  const double inv = 1.0 / m.n;
  const double mx = m.sx * inv, my = m.sy * inv, mz = m.sz * inv;
  Eigen::Matrix3d c;
  c(0, 0) = m.sxx * inv - mx * mx;
  c(0, 1) = m.sxy * inv - mx * my;
  c(0, 2) = m.sxz * inv - mx * mz;
  c(1, 1) = m.syy * inv - my * my;
  c(1, 2) = m.syz * inv - my * mz;
  c(2, 2) = m.szz * inv - mz * mz;
  c(1, 0) = c(0, 1);
  c(2, 0) = c(0, 2);
  c(2, 1) = c(1, 2);
  // The closed-form 3x3 solver: an iterative one costs several times more per point, and the
  // smallest eigenvector is well conditioned whenever it is well separated, i.e. on a surface.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(c);
  const Eigen::Vector3d& lambda = solver.eigenvalues();  // increasing
  if (!(lambda(1) > 1e-6 * lambda(2))) return false;
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  if (n.dot(to_viewpoint) < 0.0) n = -n;
  normal = n.normalized().cast<float>();
  return true;
}

void prepare_normals(PointCloud& cloud) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cloud.nx.assign(cloud.size(), nan);
  cloud.ny.assign(cloud.size(), nan);
  cloud.nz.assign(cloud.size(), nan);
}

void check_cloud(const PointCloud& cloud, const char* what) {
  if (cloud.y.size() != cloud.size() || cloud.z.size() != cloud.size()) {
    throw InvalidArgument(std::string(what) + ": cloud: x, y and z must have the same size");
  }
}

void store(PointCloud& cloud, std::size_t i, const Eigen::Vector3f& n) {
  cloud.nx[i] = n.x();
  cloud.ny[i] = n.y();
  cloud.nz[i] = n.z();
}

}  // namespace

void NormalParams::validate() const {
  if (k < 1 || k > 1024) bad_field("NormalParams", "k", "in 1..1024", k);
  if (!std::isfinite(radius_m) || radius_m < 0.0) bad_field("NormalParams", "radius_m", "finite and >= 0 metres", radius_m);
  if (min_neighbours < 3 || min_neighbours > k) {
    bad_field("NormalParams", "min_neighbours", "in 3..k (k = " + std::to_string(k) + ")", min_neighbours);
  }
  if (!viewpoint.allFinite()) throw InvalidArgument("NormalParams::viewpoint must be finite");
}

void OrganisedNormalParams::validate() const {
  if (window_radius_px < 1 || window_radius_px > 15) {
    bad_field("OrganisedNormalParams", "window_radius_px", "in 1..15 pixels", window_radius_px);
  }
  if (!(max_depth_jump_rel > 0.0 && max_depth_jump_rel <= 1.0)) {
    bad_field("OrganisedNormalParams", "max_depth_jump_rel", "in (0, 1]", max_depth_jump_rel);
  }
  const int window = (2 * window_radius_px + 1) * (2 * window_radius_px + 1);
  if (min_neighbours < 3 || min_neighbours > window) {
    bad_field("OrganisedNormalParams", "min_neighbours", "in 3..(2 window_radius_px + 1)^2 (= " + std::to_string(window) + ")",
              min_neighbours);
  }
  if (!viewpoint.allFinite()) throw InvalidArgument("OrganisedNormalParams::viewpoint must be finite");
}

void estimate_normals(PointCloud& cloud, const NormalParams& params) {
  params.validate();
  check_cloud(cloud, "estimate_normals");
  const KdTree tree(cloud);
  estimate_normals(cloud, tree, params);
}

void estimate_normals(PointCloud& cloud, const KdTree& tree, const NormalParams& params) {
  params.validate();
  check_cloud(cloud, "estimate_normals");
  prepare_normals(cloud);
  if (tree.size() == 0) return;
  const float radius = params.radius_m > 0.0 ? static_cast<float>(params.radius_m) : std::numeric_limits<float>::max();
  const auto k = static_cast<std::size_t>(params.k);
  const Eigen::Vector3d viewpoint = params.viewpoint.cast<double>();
  std::vector<KdTree::Neighbour> neighbours;
  neighbours.reserve(k);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    const Eigen::Vector3f p(cloud.x[i], cloud.y[i], cloud.z[i]);
    tree.within(p, radius, k, neighbours);
    if (neighbours.size() < static_cast<std::size_t>(params.min_neighbours)) continue;
    Moments m;
    for (const KdTree::Neighbour& nb : neighbours) {
      if (nb.index >= cloud.size()) {
        throw InvalidArgument("estimate_normals: the tree was not built on this cloud (index " + std::to_string(nb.index) +
                              " of a " + std::to_string(cloud.size()) + "-point cloud)");
      }
      m.add(static_cast<double>(cloud.x[nb.index]) - p.x(), static_cast<double>(cloud.y[nb.index]) - p.y(),
            static_cast<double>(cloud.z[nb.index]) - p.z());
    }
    Eigen::Vector3f n;
    if (pca_normal(m, viewpoint - p.cast<double>(), n)) store(cloud, i, n);
  }
}

void estimate_normals_organised(PointCloud& cloud, const OrganisedNormalParams& params) {
  params.validate();
  check_cloud(cloud, "estimate_normals_organised");
  if (cloud.height <= 1 || static_cast<std::size_t>(cloud.width) * cloud.height != cloud.size()) {
    throw InvalidArgument("estimate_normals_organised: the cloud must be organised (width x height = size, height > 1), got " +
                          std::to_string(cloud.width) + "x" + std::to_string(cloud.height) + " for " +
                          std::to_string(cloud.size()) + " points");
  }
  prepare_normals(cloud);
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  const int r = params.window_radius_px;
  const auto jump = static_cast<float>(params.max_depth_jump_rel);
  const Eigen::Vector3d viewpoint = params.viewpoint.cast<double>();
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      if (!cloud.valid(i)) continue;
      const float x0 = cloud.x[i], y0 = cloud.y[i], z0 = cloud.z[i];
      const float allowed_per_px = jump * std::abs(z0);
      Moments m;
      for (int dv = -r; dv <= r; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= H) continue;
        for (int du = -r; du <= r; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= W) continue;
          const std::size_t j = static_cast<std::size_t>(vv) * W + uu;
          const float z = cloud.z[j];
          // NaN z fails the comparison, so invalid pixels drop out here too.
          const int d = std::max(std::abs(du), std::abs(dv));
          if (!(std::abs(z - z0) <= allowed_per_px * static_cast<float>(d)) || !cloud.valid(j)) continue;
          m.add(static_cast<double>(cloud.x[j]) - x0, static_cast<double>(cloud.y[j]) - y0, static_cast<double>(z) - z0);
        }
      }
      if (m.n < params.min_neighbours) continue;
      Eigen::Vector3f n;
      if (pca_normal(m, viewpoint - Eigen::Vector3d(x0, y0, z0), n)) store(cloud, i, n);
    }
  }
}

}  // namespace pose6d::geometry
