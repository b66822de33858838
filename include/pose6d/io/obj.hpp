#pragma once
// Wavefront OBJ meshes: v, vn, f (with v, v/vt, v//vn, v/vt/vn forms, negative indices, polygons
// fan-triangulated). Texture coordinates and materials are ignored. When faces reference normals,
// each vertex takes the normal of its first reference (a vertex no face gives a normal gets the zero
// vector). Vertex colours written as "v x y z r g b" (floats in [0, 1], a common extension) are
// read; in a file where only some vertices have one, the others are white. The statements o, g, s,
// mg, usemtl, mtllib, vt, vp, l, p and comments are skipped; any other statement (free-form
// geometry, or a file that is not OBJ) is a FormatError. Faces refer to vertices and normals defined
// on earlier lines.
#include <string>
#include <string_view>

#include "pose6d/core/mesh.hpp"

namespace pose6d::io {

// Coordinates (not normals) are multiplied by `scale`. Throws IoError when the file cannot be read,
// FormatError naming the line for a bad number, a face index that is 0 or out of range, ...
TriangleMesh read_obj(const std::string& path, double scale = 1.0);
// The same for an OBJ file's text held in memory; `source` names it in error messages.
TriangleMesh read_obj_from_memory(std::string_view text, const std::string& source, double scale = 1.0);

}  // namespace pose6d::io
