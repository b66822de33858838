// Wavefront OBJ reader: one statement per line, read in a single pass. Faces may only refer to
// vertices and normals defined on earlier lines, which is what every exporter writes and what lets
// relative (negative) indices and range checks be resolved on the spot, with the line number.
#include "pose6d/io/obj.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "pose6d/core/error.hpp"
#include "text_tokens.hpp"

namespace pose6d::io {
namespace {

using text::split;

// True when the whole token is the number (std::from_chars alone accepts a numeric prefix).
template <class T>
bool parse_whole(std::string_view token, T& value) {
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

// Statements that carry nothing a TriangleMesh holds: object and group names, smoothing groups,
// materials, texture coordinates, parameter-space vertices, lines and points.
bool is_ignored_statement(std::string_view keyword) {
  static const std::array<std::string_view, 10> ignored{"o", "g", "s", "mg", "usemtl", "mtllib", "vt", "vp", "l", "p"};
  return std::find(ignored.begin(), ignored.end(), keyword) != ignored.end();
}

class ObjParser {
 public:
  ObjParser(const std::string& path, double scale) : path_(path), scale_(scale) {}

  void parse_line(std::string_view line, std::size_t line_number) {
    line_number_ = line_number;
    const std::size_t comment = line.find('#');
    if (comment != std::string_view::npos) line = line.substr(0, comment);
    const std::vector<std::string_view> tokens = split(line);
    if (tokens.empty()) return;
    const std::string_view keyword = tokens[0];
    if (keyword == "v") {
      parse_vertex(tokens);
    } else if (keyword == "vn") {
      parse_normal(tokens);
    } else if (keyword == "f") {
      parse_face(tokens);
    } else if (!is_ignored_statement(keyword)) {
      fail("unknown statement " + quoted_excerpt(keyword));
    }
  }

  TriangleMesh finish() {
    if (!any_color_) mesh_.colors.clear();
    // Normals are per vertex only when faces referred to some; a vertex no face gave a normal keeps
    // the zero vector, which says "unknown" where any unit vector would be a guess.
    const bool any_normal = std::any_of(normal_of_vertex_.begin(), normal_of_vertex_.end(),
                                        [](std::int64_t n) { return n >= 0; });
    if (any_normal) {
      mesh_.normals.reserve(mesh_.vertices.size());
      for (const std::int64_t n : normal_of_vertex_) {
        mesh_.normals.push_back(n >= 0 ? normals_[static_cast<std::size_t>(n)] : Eigen::Vector3f::Zero());
      }
    }
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(path_, "line " + std::to_string(line_number_) + ": " + what);
  }

  double number(std::string_view token, std::string_view keyword) const {
    double value = 0.0;
    if (!parse_whole(token, value)) fail("bad number " + quoted_excerpt(token) + " in '" + std::string(keyword) + "' statement");
    return value;
  }

  // v x y z [w] or v x y z r g b: the weight w is for rational curves and ignored; colours are the
  // common extension of floats in [0, 1]. A vertex without colour in a file where others have one
  // is white, as tinyobjloader makes it.
  void parse_vertex(const std::vector<std::string_view>& tokens) {
    const std::size_t values = tokens.size() - 1;
    if (values != 3 && values != 4 && values != 6) {
      fail("'v' takes 3, 4 or 6 numbers (x y z [w] or x y z r g b), found " + std::to_string(values));
    }
    const auto coordinate = [&](std::size_t i) { return static_cast<float>(number(tokens[i], "v") * scale_); };
    mesh_.vertices.emplace_back(coordinate(1), coordinate(2), coordinate(3));
    std::array<std::uint8_t, 3> color{255, 255, 255};
    if (values == 6) {
      for (std::size_t c = 0; c < 3; ++c) {
        const double value = number(tokens[4 + c], "v");
        const double unit = std::isnan(value) ? 0.0 : std::clamp(value, 0.0, 1.0);
        color[c] = static_cast<std::uint8_t>(std::lround(unit * 255.0));
      }
      any_color_ = true;
    }
    mesh_.colors.push_back(color);
    normal_of_vertex_.push_back(-1);
  }

  void parse_normal(const std::vector<std::string_view>& tokens) {
    if (tokens.size() != 4) fail("'vn' takes 3 numbers, found " + std::to_string(tokens.size() - 1));
    const auto component = [&](std::size_t i) { return static_cast<float>(number(tokens[i], "vn")); };
    normals_.emplace_back(component(1), component(2), component(3));
  }

  // An OBJ index counts from 1; a negative one counts back from the last item defined so far.
  // Returns the 0-based index.
  std::size_t resolve(std::string_view token, std::size_t defined, const char* what) const {
    std::int64_t index = 0;
    if (!parse_whole(token, index)) fail(std::string("bad ") + what + " index " + quoted_excerpt(token));
    if (index == 0) fail(std::string(what) + " index 0 is invalid (OBJ indices start at 1)");
    const auto count = static_cast<std::int64_t>(defined);
    const std::int64_t resolved = index > 0 ? index - 1 : count + index;
    if (resolved < 0 || resolved >= count) {
      fail(std::string(what) + " index " + std::to_string(index) + " out of range: " + std::to_string(defined) +
           " defined so far");
    }
    return static_cast<std::size_t>(resolved);
  }

  // A corner is v, v/vt, v//vn or v/vt/vn. Returns the vertex index and records the normal.
  std::uint32_t parse_corner(std::string_view corner) {
    std::array<std::string_view, 3> parts{};
    std::size_t part = 0;
    for (std::size_t start = 0;; ++part) {
      if (part == parts.size()) fail("bad face corner " + quoted_excerpt(corner) + " (expected v, v/vt, v//vn or v/vt/vn)");
      const std::size_t slash = corner.find('/', start);
      parts[part] = corner.substr(start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
      if (slash == std::string_view::npos) break;
      start = slash + 1;
    }
    const std::size_t vertex = resolve(parts[0], mesh_.vertices.size(), "vertex");
    // The texture coordinate is ignored, but must still be a number.
    std::int64_t unused = 0;
    if (!parts[1].empty() && !parse_whole(parts[1], unused)) {
      fail("bad texture index " + quoted_excerpt(parts[1]));
    }
    if (!parts[2].empty()) {
      const std::size_t normal = resolve(parts[2], normals_.size(), "normal");
      if (normal_of_vertex_[vertex] < 0) normal_of_vertex_[vertex] = static_cast<std::int64_t>(normal);
    }
    return static_cast<std::uint32_t>(vertex);
  }

  // Polygons are fan-triangulated: (c0, c1, c2), (c0, c2, c3), ...
  void parse_face(const std::vector<std::string_view>& tokens) {
    if (tokens.size() < 4) fail("a face needs at least 3 vertices, found " + std::to_string(tokens.size() - 1));
    const std::uint32_t first = parse_corner(tokens[1]);
    std::uint32_t previous = parse_corner(tokens[2]);
    for (std::size_t i = 3; i < tokens.size(); ++i) {
      const std::uint32_t current = parse_corner(tokens[i]);
      mesh_.faces.push_back({first, previous, current});
      previous = current;
    }
  }

  const std::string& path_;
  double scale_;
  std::size_t line_number_ = 0;
  TriangleMesh mesh_;                        // colours kept for every vertex until finish()
  bool any_color_ = false;
  std::vector<Eigen::Vector3f> normals_;     // the vn statements
  std::vector<std::int64_t> normal_of_vertex_;  // index into normals_ of each vertex's first reference, or -1
};

}  // namespace

TriangleMesh read_obj(const std::string& path, double scale) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw IoError(path, "is a directory, not an OBJ file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw IoError(path, "read error");
  return read_obj_from_memory(text.str(), path, scale);
}

TriangleMesh read_obj_from_memory(std::string_view text, const std::string& source, double scale) {
  ObjParser parser(source, scale);
  std::size_t line_number = 1;
  for (std::size_t pos = 0; pos < text.size(); ++line_number) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    parser.parse_line(text.substr(pos, eol - pos), line_number);
    pos = eol + 1;
  }
  return parser.finish();
}

}  // namespace pose6d::io
