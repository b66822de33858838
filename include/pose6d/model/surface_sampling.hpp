#pragma once
// Points sampled on a mesh's surface, uniformly by area, with their faces' normals: the model side
// of registration (point-pair features and ICP match scene points with normals against it) and the
// point sets a learned estimator is trained on ([PointNet] samples its inputs from the mesh surface).
#include <cstddef>
#include <cstdint>

#include "pose6d/core/mesh.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::model {

// `count` points on the faces of `mesh`, unorganised, with unit normals (nx, ny, nz). A face is
// picked with probability proportional to its area and the point is uniform on it (barycentric
// coordinates from two uniforms u, v: 1 - sqrt(u), sqrt(u) (1 - v), sqrt(u) v). The normal is the
// face's (its counter-clockwise side: outward on a closed outward mesh), exact for the face the
// point lies on, where interpolated vertex normals would be an approximation of the surface.
// Deterministic: the same mesh, count and seed give the same points, bit for bit, on every platform
// (own generator, no std:: distributions, whose algorithms the standard leaves open).
// Throws InvalidArgument for a mesh without faces, with a face index out of range, a non-finite
// vertex, or zero total area (when count > 0).
PointCloud sample_surface(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

}  // namespace pose6d::model
