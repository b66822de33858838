#pragma once
// Reading and writing JSON files with errors that name the file (shared by the io readers).
// Internal to the library: nlohmann::json does not appear in the public API elsewhere.
#include <nlohmann/json.hpp>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pose6d::io {

// Bounds on what a JSON input may hold, so that a hostile or broken file is a FormatError and not an
// out-of-memory kill (nlohmann::json takes 16 bytes a value and a heap node per object member or
// array element; a 3-byte "{}," costs ~80 bytes). The largest BOP files (scene_gt_info.json of a
// 1000-image PBR scene with 50 instances an image) hold ~2 * 10^5 containers and ~10^6 values.
inline constexpr std::size_t kMaxJsonBytes = std::size_t{128} << 20;  // 128 MiB of text
inline constexpr std::size_t kMaxJsonContainers = 1000000;            // objects + arrays
inline constexpr std::size_t kMaxJsonValues = 10000000;               // every value, containers included
inline constexpr int kMaxJsonDepth = 64;                              // BOP files nest 4 deep

// Throws IoError if the file cannot be opened, FormatError if it is larger than kMaxJsonBytes or does
// not parse (with the byte position), or exceeds one of the bounds above.
nlohmann::json read_json_file(const std::string& path);
// The same for JSON text in memory; `source` names it in error messages.
nlohmann::json parse_json(std::string_view text, const std::string& source);

// A JSON value for an error message: its dump, cut to at most `max_chars` characters with "...".
std::string json_excerpt(const nlohmann::json& j, std::size_t max_chars = 80);
// Throws IoError if the file cannot be written. indent < 0 writes one line.
void write_json_file(const std::string& path, const nlohmann::json& j, int indent = 2);

// Typed access with errors naming the file and the key: "camera.json: key 'fx' must be a number".
double json_number(const nlohmann::json& j, const std::string& key, const std::string& path);
// A fixed-length array of numbers (e.g. cam_K with n = 9).
std::vector<double> json_numbers(const nlohmann::json& j, const std::string& key, std::size_t n, const std::string& path);

}  // namespace pose6d::io
