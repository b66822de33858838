// Point models: the points of a model without faces with normals (point_model.hpp).
#include "pose6d/model/point_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "pose6d/core/error.hpp"

namespace pose6d::model {

PointCloud points_with_normals(const ObjectModel& model, const geometry::NormalParams& params) {
  params.validate();
  const TriangleMesh& mesh = model.mesh;
  PointCloud all;
  all.resize(mesh.vertices.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    all.x[i] = mesh.vertices[i].x(), all.y[i] = mesh.vertices[i].y(), all.z[i] = mesh.vertices[i].z();
    centroid += mesh.vertices[i].cast<double>();
  }
  if (!mesh.vertices.empty()) centroid /= static_cast<double>(mesh.vertices.size());
  all.nx.resize(all.size()), all.ny.resize(all.size()), all.nz.resize(all.size());
  if (mesh.has_normals() && mesh.normals.size() == mesh.vertices.size()) {
    for (std::size_t i = 0; i < all.size(); ++i) {
      const Eigen::Vector3f n = mesh.normals[i].normalized();
      all.nx[i] = n.x(), all.ny[i] = n.y(), all.nz[i] = n.z();
    }
  } else if (all.size() >= 3) {
    // estimate_normals turns each normal towards its viewpoint; from the centroid that is inwards.
    geometry::NormalParams p = params;
    p.viewpoint = centroid.cast<float>();
    geometry::estimate_normals(all, p);
    for (std::size_t i = 0; i < all.size(); ++i) all.nx[i] = -all.nx[i], all.ny[i] = -all.ny[i], all.nz[i] = -all.nz[i];
  } else {
    std::fill(all.nx.begin(), all.nx.end(), NAN);
  }
  PointCloud out;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool ok = std::isfinite(all.x[i]) && std::isfinite(all.y[i]) && std::isfinite(all.z[i]) &&
                    std::isfinite(all.nx[i]) && std::isfinite(all.ny[i]) && std::isfinite(all.nz[i]) &&
                    all.nx[i] * all.nx[i] + all.ny[i] * all.ny[i] + all.nz[i] * all.nz[i] > 0.5f;
    if (!ok) continue;
    out.x.push_back(all.x[i]), out.y.push_back(all.y[i]), out.z.push_back(all.z[i]);
    out.nx.push_back(all.nx[i]), out.ny.push_back(all.ny[i]), out.nz.push_back(all.nz[i]);
  }
  if (out.size() < 3) {
    throw InvalidArgument("model " + std::to_string(model.obj_id) + " (" + model.name + "): only " +
                          std::to_string(out.size()) + " of its " + std::to_string(mesh.vertices.size()) +
                          " points have a normal (at least 3 needed: the file has no normals and too few points to "
                          "estimate them)");
  }
  out.width = static_cast<std::uint32_t>(out.size());
  out.height = 1;
  return out;
}

TriangleMesh mesh_from_points(const PointCloud& cloud) {
  TriangleMesh mesh;
  const bool normals = cloud.has_normals() && cloud.nx.size() == cloud.size();
  const bool colours = cloud.has_color() && cloud.rgba.size() == cloud.size();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.valid(i)) continue;
    mesh.vertices.emplace_back(cloud.x[i], cloud.y[i], cloud.z[i]);
    if (normals) mesh.normals.emplace_back(cloud.nx[i], cloud.ny[i], cloud.nz[i]);
    if (colours) {
      const std::uint32_t c = cloud.rgba[i];
      mesh.colors.push_back({static_cast<std::uint8_t>(c >> 16), static_cast<std::uint8_t>(c >> 8), static_cast<std::uint8_t>(c)});
    }
  }
  return mesh;
}

}  // namespace pose6d::model
