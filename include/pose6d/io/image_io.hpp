#pragma once
// Image files through OpenCV's codecs: 16-bit depth (PNG, TIFF), 8-bit colour (PNG, JPEG, TIFF),
// 8-bit single-channel masks (PNG).
#include <cstdint>
#include <string>
#include <string_view>

#include "pose6d/core/image.hpp"

namespace pose6d::io {

// Only PNG, JPEG and TIFF files are decoded (by their first bytes, whatever the extension). Before
// OpenCV decodes a file, the image size in its header is checked: at most kMaxImagePixels pixels
// (2^26, e.g. 8192 x 8192: 128 MiB as 16-bit depth, 192 MiB as colour), and for PNG no more pixel
// bytes than deflate can expand the file to (1032 times its size). A larger or inconsistent header
// is a FormatError naming the file and the size it claims, before anything is allocated for it.
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 26;

// A single-channel 16-bit image. Throws IoError if missing/unreadable, FormatError if the file is
// 8-bit, multi-channel or floating point (a colour image passed as depth is the usual mistake).
DepthImage read_depth(const std::string& path);
// An 8-bit colour image as RGB (greyscale is expanded to 3 channels; 16-bit colour is scaled down).
ColorImage read_color(const std::string& path);
// The same for a file's bytes held in memory; `source` names them in error messages.
DepthImage read_depth_from_memory(std::string_view bytes, const std::string& source);
ColorImage read_color_from_memory(std::string_view bytes, const std::string& source);
// 16-bit single-channel PNG (depth or labels).
void write_png16(const std::string& path, const Image<std::uint16_t>& image);
// 8-bit RGB (PNG or JPEG by extension).
void write_color(const std::string& path, const ColorImage& image);
// 8-bit single-channel PNG, values written as they are: BOP's mask/ and mask_visib/ images (0 or
// 255, as the BOP toolkit's calc_gt_masks.py writes them). A 16-bit mask would read back wrong in
// common loaders (OpenCV's IMREAD_GRAYSCALE scales 16-bit 255 down to 0) and an RGB one has the
// wrong shape, hence this third writer. Encoded with zlib's run-length strategy at its fastest
// level with PNG's Sub filter (IMWRITE_PNG_STRATEGY_RLE): a mask is long runs of one value, a few
// kB per 640x480 mask. The same mask gives the same bytes.
// Throws InvalidArgument (naming the file) for an empty or multi-channel image, IoError when the
// file cannot be written.
void write_mask_png(const std::string& path, const Image<std::uint8_t>& mask);

}  // namespace pose6d::io
