#pragma once
// PCD point clouds (PCL's format, versions 0.5 to 0.7): DATA ascii, binary and binary_compressed
// (LZF, see lzf.hpp), organised or not. Fields understood: x y z, rgb / rgba (packed float or
// uint32), normal_x normal_y normal_z, label; other fields (curvature, "_" padding, COUNT > 1 ones
// such as fpfh) are skipped. Coordinates are taken as metres; invalid points stay NaN.
// Colour: "rgba" is kept as written (0xAARRGGBB); "rgb" has no alpha in PCL's meaning, so the cloud
// gets alpha 255. A signed label keeps its two's-complement bits (-1 -> 0xFFFFFFFF).
#include <string>
#include <string_view>

#include "pose6d/core/point_cloud.hpp"

namespace pose6d::io {

enum class PcdEncoding { ascii, binary, binary_compressed };

// Throws IoError when the file cannot be opened, FormatError (naming the file and the problem) when
// the header is malformed, a field is missing x/y/z, the data is truncated or the LZF stream corrupt.
PointCloud read_pcd(const std::string& path);
// The same for a PCD file's bytes held in memory; `source` names them in error messages. Header
// counts are checked against the bytes there before anything is allocated for them: POINTS * record
// size against a binary body, POINTS * 2 bytes a value against an ascii one, the uncompressed size
// against LZF's largest expansion (88 times) for binary_compressed.
PointCloud read_pcd_from_memory(std::string_view bytes, const std::string& source);

// Writes x y z and every optional field the cloud has (rgba as PCL's packed "rgb" float, normals,
// label), keeping width/height. Like PCL, ascii declares "rgb" TYPE U and writes its bits as an
// integer. The alpha byte is not kept ("rgb" reads back opaque); every value is otherwise bit-exact
// (ascii: the shortest text that reads back to the same float; NaN as "nan"). Throws IoError when the
// file cannot be written, InvalidArgument when the cloud's fields or width * height disagree in size.
void write_pcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding = PcdEncoding::binary);

}  // namespace pose6d::io
