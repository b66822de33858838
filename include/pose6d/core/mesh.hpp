#pragma once
// A triangle mesh: vertices, optional per-vertex normals and colours, triangular faces.
// Polygons with more than three corners are fan-triangulated by the readers.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace pose6d {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;               // metres (after the reader's unit scale)
  std::vector<Eigen::Vector3f> normals;                // per vertex; empty when the file has none
  std::vector<std::array<std::uint8_t, 3>> colors;     // per vertex RGB; empty when none
  std::vector<std::array<std::uint32_t, 3>> faces;     // vertex indices, counter-clockwise

  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }
};

// True when the mesh is the boundary of solids with its faces' fronts (counter-clockwise side)
// outwards: every edge is walked by exactly two faces, once in each direction (so the surface is
// closed and consistently wound), and every part (faces connected across edges) encloses a
// positive signed volume; either with the vertex indices as they are, or with vertices at exactly
// the same position taken as one corner (meshes that copy corners for per-face normals, like the
// primitives). Seen from outside such a mesh, the nearest surface along a ray is a front face, so a
// renderer may skip the back faces (RenderObject::closed). Not detected: a surface that passes
// through itself, whose inside-out pockets would show through (scanned models do not do that).
// False for a mesh without faces, with an index out of range or a non-finite vertex.
// O((V + F) log(V + F)).
bool is_closed_outward(const TriangleMesh& mesh);

}  // namespace pose6d
