#pragma once
// PLY (Stanford polygon format): ascii, binary_little_endian and binary_big_endian. Vertex
// properties x y z, nx ny nz, red green blue (uchar, or float in [0,1]) [alpha]; faces as a list of
// vertex indices (vertex_indices or vertex_index; polygons fan-triangulated). Other elements and
// properties are skipped.
#include <string>
#include <string_view>

#include "pose6d/core/mesh.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::io {

enum class PlyEncoding { ascii, binary_little_endian };

// Coordinates are multiplied by `scale` (0.001 for BOP models in mm -> metres); normals are not.
// Throws IoError / FormatError (file name and the problem: bad header, truncated data, a face index
// out of range, an element count larger than the file can hold, ...).
TriangleMesh read_ply_mesh(const std::string& path, double scale = 1.0);
// The vertices as a cloud (unorganised), with normals and colours (alpha 255) where present.
PointCloud read_ply_cloud(const std::string& path, double scale = 1.0);
// The same for a PLY file's bytes held in memory; `source` names them in error messages.
TriangleMesh read_ply_mesh_from_memory(std::string_view bytes, const std::string& source, double scale = 1.0);
PointCloud read_ply_cloud_from_memory(std::string_view bytes, const std::string& source, double scale = 1.0);

// Writes float x y z, float nx ny nz and uchar red green blue where present, and faces as
// "list uchar int vertex_indices". Floats round-trip exactly in both encodings. Throws IoError when
// the file cannot be written, InvalidArgument when the mesh is inconsistent (a field of the wrong
// size, a face index out of range).
void write_ply(const std::string& path, const TriangleMesh& mesh, PlyEncoding encoding = PlyEncoding::binary_little_endian);
// Writes the cloud's points (invalid ones included unless skip_invalid) with normals and colours.
// Alpha and labels are not written (PLY has no standard property for them).
void write_ply(const std::string& path, const PointCloud& cloud, PlyEncoding encoding = PlyEncoding::binary_little_endian,
               bool skip_invalid = true);

}  // namespace pose6d::io
