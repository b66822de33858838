#pragma once
// Analytic meshes for the model tests: an axis-aligned box and a UV sphere, both centred at the
// origin, every face wound counter-clockwise seen from outside.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "pose6d/core/mesh.hpp"

namespace pose6d::test {

// Turns each face so that its normal points away from the origin (right for convex meshes around it).
inline void wind_outward(TriangleMesh& mesh) {
  for (auto& f : mesh.faces) {
    const Eigen::Vector3f a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
    if ((b - a).cross(c - a).dot(a + b + c) < 0.0f) std::swap(f[1], f[2]);
  }
}

// A box of the given extents (metres): 8 corners, 12 triangles.
inline TriangleMesh box_mesh(const Eigen::Vector3f& size) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.emplace_back((i & 1 ? 0.5f : -0.5f) * size.x(), (i & 2 ? 0.5f : -0.5f) * size.y(),
                               (i & 4 ? 0.5f : -0.5f) * size.z());
  }
  // Each face as a quad of corner indices around it, split into two triangles.
  const int quads[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    mesh.faces.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[1]), static_cast<std::uint32_t>(q[2])});
    mesh.faces.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[2]), static_cast<std::uint32_t>(q[3])});
  }
  wind_outward(mesh);
  return mesh;
}

// A sphere of the given radius: `rings` latitude bands, `segments` longitudes, poles as single vertices.
inline TriangleMesh sphere_mesh(float radius, int rings = 24, int segments = 48) {
  TriangleMesh mesh;
  mesh.vertices.emplace_back(0.0f, 0.0f, radius);  // north pole: 0
  for (int r = 1; r < rings; ++r) {
    const double polar = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double azimuth = 2.0 * M_PI * s / segments;
      mesh.vertices.emplace_back(static_cast<float>(radius * std::sin(polar) * std::cos(azimuth)),
                                 static_cast<float>(radius * std::sin(polar) * std::sin(azimuth)),
                                 static_cast<float>(radius * std::cos(polar)));
    }
  }
  mesh.vertices.emplace_back(0.0f, 0.0f, -radius);  // south pole
  const auto south = static_cast<std::uint32_t>(mesh.vertices.size() - 1);
  const auto at = [segments](int r, int s) { return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments)); };
  for (int s = 0; s < segments; ++s) {
    mesh.faces.push_back({0u, at(1, s), at(1, s + 1)});
    mesh.faces.push_back({south, at(rings - 1, s), at(rings - 1, s + 1)});
    for (int r = 1; r + 1 < rings; ++r) {
      mesh.faces.push_back({at(r, s), at(r + 1, s), at(r + 1, s + 1)});
      mesh.faces.push_back({at(r, s), at(r + 1, s + 1), at(r, s + 1)});
    }
  }
  wind_outward(mesh);
  return mesh;
}

}  // namespace pose6d::test
