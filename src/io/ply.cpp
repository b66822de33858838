// PLY reader and writer.
//
// Reading: the whole file is loaded, the header is parsed into elements with typed properties, and
// the body is read element by element in header order, from ascii lines or binary bytes. Vertex and
// face records are kept; every other element is read and dropped, which is the only way to skip it,
// because a record's size is not known until its lists have been read.
//
// Header counts are untrusted: before an element is read (and memory reserved for it), its count is
// checked against the bytes left in the file, so that a header claiming 10^12 vertices is a
// FormatError and not an allocation of terabytes.
#include "pose6d/io/ply.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "pose6d/core/error.hpp"
#include "text_tokens.hpp"

namespace pose6d::io {
namespace {

// ---------------------------------------------------------------------------------------------
// Text helpers

// Reads the line starting at `pos` into `line` (without its "\n" or "\r\n") and moves `pos` past it.
// Returns false at the end of the text.
bool next_line(std::string_view text, std::size_t& pos, std::string_view& line) {
  if (pos >= text.size()) return false;
  std::size_t end = text.find('\n', pos);
  if (end == std::string_view::npos) end = text.size();
  line = text.substr(pos, end - pos);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  // A last line without its line end leaves pos at the end of the text, not past it: the body
  // offset of a file that ends in "end_header" was one past the end (std::out_of_range from
  // substr, found by fuzz_ply).
  pos = end == text.size() ? end : end + 1;
  return true;
}

using text::is_space;
using text::next_token;
using text::split;

bool is_blank(std::string_view line) { return std::all_of(line.begin(), line.end(), is_space); }

std::string read_ply_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw IoError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw IoError(path, "is a directory, not a PLY file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open for reading");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw IoError(path, "read error");
  return content.str();
}

// ---------------------------------------------------------------------------------------------
// Header

enum class ScalarType { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

// Both naming schemes of the PLY specification: the original (char, uchar, ...) and the sized one
// (int8, uint8, ...).
std::optional<ScalarType> parse_scalar_type(std::string_view name) {
  static const std::array<std::pair<std::string_view, ScalarType>, 16> names{{
      {"char", ScalarType::int8},     {"int8", ScalarType::int8},       {"uchar", ScalarType::uint8},
      {"uint8", ScalarType::uint8},   {"short", ScalarType::int16},     {"int16", ScalarType::int16},
      {"ushort", ScalarType::uint16}, {"uint16", ScalarType::uint16},   {"int", ScalarType::int32},
      {"int32", ScalarType::int32},   {"uint", ScalarType::uint32},     {"uint32", ScalarType::uint32},
      {"float", ScalarType::float32}, {"float32", ScalarType::float32}, {"double", ScalarType::float64},
      {"float64", ScalarType::float64},
  }};
  for (const auto& [spelling, type] : names) {
    if (spelling == name) return type;
  }
  return std::nullopt;
}

const char* type_name(ScalarType type) {
  switch (type) {
    case ScalarType::int8: return "char";
    case ScalarType::uint8: return "uchar";
    case ScalarType::int16: return "short";
    case ScalarType::uint16: return "ushort";
    case ScalarType::int32: return "int";
    case ScalarType::uint32: return "uint";
    case ScalarType::float32: return "float";
    case ScalarType::float64: return "double";
  }
  return "?";
}

std::size_t size_of(ScalarType type) {
  switch (type) {
    case ScalarType::int8:
    case ScalarType::uint8: return 1;
    case ScalarType::int16:
    case ScalarType::uint16: return 2;
    case ScalarType::int32:
    case ScalarType::uint32:
    case ScalarType::float32: return 4;
    case ScalarType::float64: return 8;
  }
  return 0;
}

bool is_floating(ScalarType type) { return type == ScalarType::float32 || type == ScalarType::float64; }

struct Property {
  std::string name;
  ScalarType type = ScalarType::float32;      // for a list: the type of its items
  std::optional<ScalarType> list_count_type;  // set only for a list
  bool is_list() const { return list_count_type.has_value(); }
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;

  const Property* find(std::string_view property_name) const {
    for (const Property& p : properties) {
      if (p.name == property_name) return &p;
    }
    return nullptr;
  }
};

enum class Format { ascii, binary_little_endian, binary_big_endian };

struct PlyHeader {
  Format format = Format::ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;  // the first byte after the end_header line
  std::size_t line_count = 0;   // lines up to end_header, so that ascii errors can name file lines

  const Element* find(std::string_view element_name) const {
    for (const Element& e : elements) {
      if (e.name == element_name) return &e;
    }
    return nullptr;
  }
};

Format parse_format(const std::vector<std::string_view>& tokens, const std::string& where) {
  if (tokens.size() != 3) throw std::invalid_argument(where + "expected 'format TYPE 1.0'");
  if (tokens[2] != "1.0") throw std::invalid_argument(where + "unsupported version " + quoted_excerpt(tokens[2]) + ", expected 1.0");
  if (tokens[1] == "ascii") return Format::ascii;
  if (tokens[1] == "binary_little_endian") return Format::binary_little_endian;
  if (tokens[1] == "binary_big_endian") return Format::binary_big_endian;
  throw std::invalid_argument(where + "unknown format " + quoted_excerpt(tokens[1]) +
                              ", expected ascii, binary_little_endian or binary_big_endian");
}

Element parse_element(const std::vector<std::string_view>& tokens, const std::string& where) {
  if (tokens.size() != 3) throw std::invalid_argument(where + "expected 'element NAME COUNT'");
  Element element;
  element.name = std::string(tokens[1]);
  const std::string_view count = tokens[2];
  const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), element.count);
  if (ec != std::errc() || end != count.data() + count.size()) {
    throw std::invalid_argument(where + "bad count " + quoted_excerpt(count) + " for element " + element.name);
  }
  return element;
}

ScalarType parse_type(std::string_view name, const std::string& where) {
  const std::optional<ScalarType> type = parse_scalar_type(name);
  if (!type) throw std::invalid_argument(where + "unknown property type " + quoted_excerpt(name));
  return *type;
}

Property parse_property(const std::vector<std::string_view>& tokens, const std::string& where) {
  Property property;
  if (tokens.size() >= 2 && tokens[1] == "list") {
    if (tokens.size() != 5) throw std::invalid_argument(where + "expected 'property list COUNTTYPE ITEMTYPE NAME'");
    const ScalarType count_type = parse_type(tokens[2], where);
    if (is_floating(count_type)) {
      throw std::invalid_argument(where + "a list count must have an integer type, found " + quoted_excerpt(tokens[2]));
    }
    property.list_count_type = count_type;
    property.type = parse_type(tokens[3], where);
    property.name = std::string(tokens[4]);
    return property;
  }
  if (tokens.size() != 3) throw std::invalid_argument(where + "expected 'property TYPE NAME'");
  property.type = parse_type(tokens[1], where);
  property.name = std::string(tokens[2]);
  return property;
}

PlyHeader parse_ply_header(const std::string& path, std::string_view text) {
  PlyHeader header;
  std::size_t pos = 0;
  std::string_view line;
  if (!next_line(text, pos, line) || split(line) != std::vector<std::string_view>{"ply"}) {
    throw FormatError(path, "not a PLY file: the first line is not 'ply'");
  }
  bool have_format = false;
  for (std::size_t line_number = 2;; ++line_number) {
    if (!next_line(text, pos, line)) throw FormatError(path, "the header has no end_header line");
    const std::vector<std::string_view> tokens = split(line);
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info") continue;
    if (tokens[0] == "end_header") {
      header.line_count = line_number;
      break;
    }
    const std::string where = "header line " + std::to_string(line_number) + ": ";
    // The parse_* helpers report with std::invalid_argument; it becomes a FormatError here, where
    // the path is known.
    try {
      if (tokens[0] == "format") {
        header.format = parse_format(tokens, where);
        have_format = true;
      } else if (tokens[0] == "element") {
        header.elements.push_back(parse_element(tokens, where));
      } else if (tokens[0] == "property") {
        if (header.elements.empty()) throw std::invalid_argument(where + "property before any element");
        header.elements.back().properties.push_back(parse_property(tokens, where));
      } else {
        throw std::invalid_argument(where + "unknown keyword " + quoted_excerpt(tokens[0]));
      }
    } catch (const std::invalid_argument& e) {
      throw FormatError(path, e.what());
    }
  }
  if (!have_format) throw FormatError(path, "the header has no format line");
  header.body_offset = pos;
  return header;
}

// ---------------------------------------------------------------------------------------------
// Body readers. Both offer the same interface, used by the templates below:
//   begin_record(element, index), read(type, property) -> double, end_record(),
//   remaining() (bytes left), min_record_bytes(element) (the fewest bytes a record can take) and
//   has_fixed_record_size(element).
// Every value is returned as a double, which holds all PLY scalar types exactly.

std::string record_name(const Element& element, std::uint64_t index) {
  return "element " + element.name + " record " + std::to_string(index) + " of " + std::to_string(element.count);
}

class BinaryBody {
 public:
  BinaryBody(const std::string& path, std::string_view bytes, bool big_endian)
      : path_(path), bytes_(bytes), big_endian_(big_endian) {}

  std::size_t remaining() const { return bytes_.size() - pos_; }

  // Each scalar takes its size; a list takes at least its count (it may be empty).
  static std::size_t min_record_bytes(const Element& element) {
    std::size_t bytes = 0;
    for (const Property& p : element.properties) bytes += size_of(p.is_list() ? *p.list_count_type : p.type);
    return bytes;
  }
  static bool has_fixed_record_size(const Element& element) {
    return std::none_of(element.properties.begin(), element.properties.end(), [](const Property& p) { return p.is_list(); });
  }

  void begin_record(const Element& element, std::uint64_t index) {
    element_ = &element;
    index_ = index;
  }
  void end_record() {}

  double read(ScalarType type, const Property& property) {
    const std::size_t n = size_of(type);
    if (remaining() < n) {
      throw FormatError(path_, "truncated binary data: the file ends in " + record_name(*element_, index_) +
                                   " (property " + property.name + ")");
    }
    // Assembling the bytes by shifts works whatever the byte order of this machine.
    std::uint64_t bits = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto byte = static_cast<unsigned char>(bytes_[pos_ + (big_endian_ ? i : n - 1 - i)]);
      bits = (bits << 8) | byte;
    }
    pos_ += n;
    return decode(bits, type);
  }

 private:
  static double decode(std::uint64_t bits, ScalarType type) {
    switch (type) {
      case ScalarType::int8: return static_cast<std::int8_t>(static_cast<std::uint8_t>(bits));
      case ScalarType::uint8: return static_cast<std::uint8_t>(bits);
      case ScalarType::int16: return static_cast<std::int16_t>(static_cast<std::uint16_t>(bits));
      case ScalarType::uint16: return static_cast<std::uint16_t>(bits);
      case ScalarType::int32: return static_cast<std::int32_t>(static_cast<std::uint32_t>(bits));
      case ScalarType::uint32: return static_cast<std::uint32_t>(bits);
      case ScalarType::float32: {
        const auto word = static_cast<std::uint32_t>(bits);
        float f = 0.0f;
        std::memcpy(&f, &word, sizeof f);
        return f;
      }
      case ScalarType::float64: {
        double d = 0.0;
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
    }
    return 0.0;
  }

  const std::string& path_;
  std::string_view bytes_;
  bool big_endian_;
  std::size_t pos_ = 0;
  const Element* element_ = nullptr;
  std::uint64_t index_ = 0;
};

// One record per line (blank lines are skipped), values separated by whitespace.
class AsciiBody {
 public:
  AsciiBody(const std::string& path, std::string_view text, std::size_t header_lines)
      : path_(path), text_(text), line_number_(header_lines) {}

  std::size_t remaining() const { return text_.size() - std::min(pos_, text_.size()); }

  // Each value is at least one character followed by a space or a line end; the last line of the
  // file may lack its line end, hence the caller's allowance of one byte.
  static std::size_t min_record_bytes(const Element& element) { return 2 * element.properties.size(); }
  static bool has_fixed_record_size(const Element&) { return false; }

  void begin_record(const Element& element, std::uint64_t index) {
    element_ = &element;
    index_ = index;
    do {
      if (!next_line(text_, pos_, line_)) {
        throw FormatError(path_, "truncated ASCII data: the file ends before " + record_name(element, index));
      }
      ++line_number_;
    } while (is_blank(line_));
    token_pos_ = 0;
  }

  void end_record() {
    if (!next_token(line_, token_pos_).empty()) {
      throw FormatError(path_, where() + ": more values than the element has properties");
    }
  }

  double read(ScalarType type, const Property& property) {
    const std::string_view token = next_token(line_, token_pos_);
    if (token.empty()) throw FormatError(path_, where() + ": too few values, none for property " + property.name);
    const std::optional<double> value = is_floating(type) ? parse_floating(token) : parse_integer(token, type);
    if (!value) {
      throw FormatError(path_, where() + ": bad value " + quoted_excerpt(token) + " for property " + property.name + " (" +
                                   type_name(type) + ")");
    }
    return *value;
  }

 private:
  std::string where() const { return "line " + std::to_string(line_number_) + " (" + record_name(*element_, index_) + ")"; }

  static std::optional<double> parse_floating(std::string_view token) {
    double value = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
    return value;
  }

  // An integer within the range of its type.
  static std::optional<double> parse_integer(std::string_view token, ScalarType type) {
    std::int64_t value = 0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
    const auto in = [value](auto lowest, auto highest) { return value >= lowest && value <= highest; };
    bool fits = false;
    switch (type) {
      case ScalarType::int8: fits = in(INT8_MIN, INT8_MAX); break;
      case ScalarType::uint8: fits = in(0, UINT8_MAX); break;
      case ScalarType::int16: fits = in(INT16_MIN, INT16_MAX); break;
      case ScalarType::uint16: fits = in(0, UINT16_MAX); break;
      case ScalarType::int32: fits = in(INT32_MIN, INT32_MAX); break;
      case ScalarType::uint32: fits = in(0, std::int64_t{UINT32_MAX}); break;
      case ScalarType::float32:
      case ScalarType::float64: break;
    }
    if (!fits) return std::nullopt;
    return static_cast<double>(value);
  }

  const std::string& path_;
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_number_;
  std::string_view line_;
  std::size_t token_pos_ = 0;
  const Element* element_ = nullptr;
  std::uint64_t index_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Reading elements

// What the vertex and face elements hold once read (coordinates already scaled).
struct PlyData {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::array<std::uint8_t, 3>> colors;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

// What each vertex property means to us; the values index a record's array of values.
enum Role : std::size_t { skipped, pos_x, pos_y, pos_z, normal_x, normal_y, normal_z, color_r, color_g, color_b, role_count };

struct VertexLayout {
  std::vector<Role> roles;  // one per property of the vertex element
  bool has_normals = false;
  bool has_colors = false;
  std::array<ScalarType, 3> color_types{};  // of red, green, blue
};

VertexLayout vertex_layout(const std::string& path, const Element& vertex) {
  static const std::array<const char*, role_count> names{"", "x", "y", "z", "nx", "ny", "nz", "red", "green", "blue"};
  VertexLayout layout;
  std::array<const Property*, role_count> found{};
  for (const Property& p : vertex.properties) {
    Role role = skipped;
    for (std::size_t r = pos_x; r < role_count; ++r) {
      if (p.name == names[r]) role = static_cast<Role>(r);
    }
    if (role != skipped) {
      if (p.is_list()) throw FormatError(path, "property " + p.name + " of element vertex is a list, expected a scalar");
      found[role] = &p;
    }
    layout.roles.push_back(role);
  }
  for (const Role r : {pos_x, pos_y, pos_z}) {
    if (found[r] == nullptr) throw FormatError(path, std::string("element vertex has no property ") + names[r]);
  }
  // Normals and colours are taken whole or not at all: a lone nx or red is a broken file.
  const auto count_found = [&found](Role first) {
    return (found[first] != nullptr) + (found[first + 1] != nullptr) + (found[first + 2] != nullptr);
  };
  const int normal_count = count_found(normal_x);
  const int color_count = count_found(color_r);
  if (normal_count == 1 || normal_count == 2) throw FormatError(path, "element vertex has some of nx ny nz but not all three");
  if (color_count == 1 || color_count == 2) throw FormatError(path, "element vertex has some of red green blue but not all three");
  layout.has_normals = normal_count == 3;
  layout.has_colors = color_count == 3;
  if (layout.has_colors) {
    for (const Role r : {color_r, color_g, color_b}) {
      const ScalarType type = found[r]->type;
      if (type != ScalarType::uint8 && !is_floating(type)) {
        throw FormatError(path, "property " + found[r]->name + " of element vertex has type " + type_name(type) +
                                    ", expected uchar, float or double");
      }
      layout.color_types[r - color_r] = type;
    }
  }
  return layout;
}

// uchar colours are 0..255 already; float colours are in [0, 1].
std::uint8_t to_channel(double value, ScalarType type) {
  if (!is_floating(type)) return static_cast<std::uint8_t>(value);
  const double unit = std::isnan(value) ? 0.0 : std::clamp(value, 0.0, 1.0);
  return static_cast<std::uint8_t>(std::lround(unit * 255.0));
}

// Reads a list's item count; the header made its type an integer type, but a signed one may be
// negative.
template <class Body>
std::uint64_t read_list_count(Body& body, const Property& list, const std::string& path) {
  const double count = body.read(*list.list_count_type, list);
  if (count < 0) throw FormatError(path, "negative item count for list " + list.name);
  return static_cast<std::uint64_t>(count);
}

template <class Body>
void skip_property(Body& body, const Property& property, const std::string& path) {
  if (!property.is_list()) {
    body.read(property.type, property);
    return;
  }
  const std::uint64_t count = read_list_count(body, property, path);
  for (std::uint64_t i = 0; i < count; ++i) body.read(property.type, property);
}

// A header's count is untrusted: the rest of the file must be able to hold that many records
// before any memory is reserved for them.
template <class Body>
void check_count_fits(const Body& body, const Element& element, const std::string& path) {
  if (element.count == 0) return;
  if (element.properties.empty()) throw FormatError(path, "element " + element.name + " has records but no properties");
  const std::size_t min_bytes = Body::min_record_bytes(element);
  const std::size_t room = body.remaining() + 1;  // + 1: the ascii body's last line end is optional
  if (element.count <= room / min_bytes) return;
  const std::string claim = "element " + element.name + " claims " + std::to_string(element.count) + " records of ";
  const std::string remains = " bytes, but only " + std::to_string(body.remaining()) + " bytes of data remain";
  // Where every record has the same size, the record the data ends in is known.
  if (Body::has_fixed_record_size(element)) {
    throw FormatError(path, "truncated data: " + claim + std::to_string(min_bytes) + remains +
                                ": the data ends in record " + std::to_string(body.remaining() / min_bytes));
  }
  throw FormatError(path, claim + "at least " + std::to_string(min_bytes) + remains);
}

template <class Body>
void read_vertices(Body& body, const Element& element, const VertexLayout& layout, double scale,
                   const std::string& path, PlyData& out) {
  out.positions.reserve(element.count);
  if (layout.has_normals) out.normals.reserve(element.count);
  if (layout.has_colors) out.colors.reserve(element.count);
  std::array<double, role_count> value{};
  for (std::uint64_t i = 0; i < element.count; ++i) {
    body.begin_record(element, i);
    for (std::size_t p = 0; p < element.properties.size(); ++p) {
      const Property& property = element.properties[p];
      if (layout.roles[p] == skipped) {
        skip_property(body, property, path);
      } else {
        value[layout.roles[p]] = body.read(property.type, property);
      }
    }
    body.end_record();
    // Scale converts units (mm -> m) and so applies to coordinates, not to unit normals.
    out.positions.emplace_back(static_cast<float>(value[pos_x] * scale), static_cast<float>(value[pos_y] * scale),
                               static_cast<float>(value[pos_z] * scale));
    if (layout.has_normals) {
      out.normals.emplace_back(static_cast<float>(value[normal_x]), static_cast<float>(value[normal_y]),
                               static_cast<float>(value[normal_z]));
    }
    if (layout.has_colors) {
      out.colors.push_back({to_channel(value[color_r], layout.color_types[0]),
                            to_channel(value[color_g], layout.color_types[1]),
                            to_channel(value[color_b], layout.color_types[2])});
    }
  }
}

// Faces hold 32-bit vertex indices (and clouds a 32-bit width).
constexpr std::uint64_t kMaxVertices = std::numeric_limits<std::uint32_t>::max();

// Reads each face's index list and fan-triangulates it: (v0, v1, v2), (v0, v2, v3), ...
template <class Body>
void read_faces(Body& body, const Element& element, const Property& indices, std::uint64_t vertex_count,
                const std::string& path, PlyData& out) {
  out.faces.reserve(element.count);
  // The face element may come before the vertex element, whose count has then not been checked
  // against the file yet: an index is compared with at most 2^32 - 1 so that its conversion to 32
  // bits is defined (a double index of 5e9 under a claim of 10^10 vertices was undefined behaviour,
  // found by review and reproduced with fuzz_ply).
  const std::uint64_t index_limit = std::min(vertex_count, kMaxVertices);
  for (std::uint64_t i = 0; i < element.count; ++i) {
    body.begin_record(element, i);
    for (const Property& property : element.properties) {
      if (&property != &indices) {
        skip_property(body, property, path);
        continue;
      }
      const std::uint64_t count = read_list_count(body, property, path);
      std::uint32_t first = 0;
      std::uint32_t previous = 0;
      for (std::uint64_t k = 0; k < count; ++k) {
        const double index = body.read(property.type, property);
        if (!(index >= 0 && index < static_cast<double>(index_limit)) || index != std::floor(index)) {
          std::ostringstream message;
          message << std::setprecision(17) << "face " << i << ": vertex index " << index << " out of range (element vertex has "
                  << vertex_count << " vertices)";
          throw FormatError(path, message.str());
        }
        // Each corner after the second closes the triangle (first, previous, this one).
        const auto v = static_cast<std::uint32_t>(index);
        if (k == 0) first = v;
        if (k >= 2) out.faces.push_back({first, previous, v});
        previous = v;
      }
    }
    body.end_record();
  }
}

// The list of vertex indices of the face element, under either of its usual names.
const Property& face_indices(const std::string& path, const Element& face) {
  const Property* indices = face.find("vertex_indices");
  if (indices == nullptr) indices = face.find("vertex_index");
  if (indices == nullptr) throw FormatError(path, "element face has no property vertex_indices or vertex_index");
  if (!indices->is_list()) throw FormatError(path, "property " + indices->name + " of element face is not a list");
  return *indices;
}

template <class Body>
PlyData read_body(Body& body, const PlyHeader& header, double scale, bool want_faces, const std::string& path) {
  const Element* vertex = header.find("vertex");
  if (vertex == nullptr) throw FormatError(path, "the header declares no element vertex");

  const VertexLayout layout = vertex_layout(path, *vertex);
  const Element* face = want_faces ? header.find("face") : nullptr;
  const Property* indices = face != nullptr ? &face_indices(path, *face) : nullptr;

  PlyData data;
  for (const Element& element : header.elements) {
    check_count_fits(body, element, path);
    if (&element == vertex && element.count > kMaxVertices) {
      // Only a file of more than 48 GB gets here: faces hold 32-bit indices, clouds a 32-bit width.
      throw FormatError(path, "element vertex has " + std::to_string(element.count) + " vertices, more than the " +
                                  std::to_string(kMaxVertices) + " a mesh can index");
    }
    if (&element == vertex) {
      read_vertices(body, element, layout, scale, path, data);
    } else if (&element == face) {
      read_faces(body, element, *indices, vertex->count, path, data);
    } else {
      for (std::uint64_t i = 0; i < element.count; ++i) {
        body.begin_record(element, i);
        for (const Property& property : element.properties) skip_property(body, property, path);
        body.end_record();
      }
    }
  }
  return data;
}

PlyData read_ply(std::string_view content, const std::string& path, double scale, bool want_faces) {
  const PlyHeader header = parse_ply_header(path, content);
  const std::string_view body_bytes = content.substr(header.body_offset);
  if (header.format == Format::ascii) {
    AsciiBody body(path, body_bytes, header.line_count);
    return read_body(body, header, scale, want_faces, path);
  }
  BinaryBody body(path, body_bytes, header.format == Format::binary_big_endian);
  return read_body(body, header, scale, want_faces, path);
}

// ---------------------------------------------------------------------------------------------
// Writing

// Appends values in either encoding: ascii separates them by spaces and ends records with a line
// end; binary appends little-endian bytes, assembled by shifts to be independent of this machine.
class RecordWriter {
 public:
  explicit RecordWriter(PlyEncoding encoding) : ascii_(encoding == PlyEncoding::ascii) {}

  void put(float value) {
    if (ascii_) {
      // to_chars writes the shortest text that reads back as the same float: ascii round-trips exactly.
      std::array<char, 32> text{};
      const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
      put_text(std::string_view(text.data(), static_cast<std::size_t>(result.ptr - text.data())));
      return;
    }
    std::uint32_t bits = 0;
    std::memcpy(&bits, &value, sizeof bits);
    put_bytes(bits, 4);
  }
  void put(std::uint8_t value) {
    if (ascii_) {
      put_text(std::to_string(value));
    } else {
      put_bytes(value, 1);
    }
  }
  void put(std::int32_t value) {
    if (ascii_) {
      put_text(std::to_string(value));
    } else {
      put_bytes(static_cast<std::uint32_t>(value), 4);
    }
  }
  void end_record() {
    if (ascii_) out_ += '\n';
    first_in_record_ = true;
  }
  const std::string& bytes() const { return out_; }
  void append_raw(const std::string& text) { out_ += text; }

 private:
  void put_text(std::string_view text) {
    if (!first_in_record_) out_ += ' ';
    out_ += text;
    first_in_record_ = false;
  }
  void put_bytes(std::uint32_t bits, int count) {
    for (int i = 0; i < count; ++i) out_ += static_cast<char>((bits >> (8 * i)) & 0xFFu);
  }

  bool ascii_;
  bool first_in_record_ = true;
  std::string out_;
};

std::string ply_header(PlyEncoding encoding, std::size_t vertex_count, bool normals, bool colors,
                       std::optional<std::size_t> face_count) {
  std::string header = "ply\nformat ";
  header += encoding == PlyEncoding::ascii ? "ascii" : "binary_little_endian";
  header += " 1.0\ncomment written by pose6d\nelement vertex " + std::to_string(vertex_count) + "\n";
  header += "property float x\nproperty float y\nproperty float z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (face_count) {
    header += "element face " + std::to_string(*face_count) + "\nproperty list uchar int vertex_indices\n";
  }
  return header + "end_header\n";
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw IoError(path, "write failed");
}

// The writers refuse what the reader would refuse, or what would be written wrongly.
void check_writable(const std::string& path, const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  const std::string prefix = path + ": cannot write PLY: ";
  if (mesh.has_normals() && mesh.normals.size() != n) {
    throw InvalidArgument(prefix + std::to_string(mesh.normals.size()) + " normals for " + std::to_string(n) + " vertices");
  }
  if (mesh.has_colors() && mesh.colors.size() != n) {
    throw InvalidArgument(prefix + std::to_string(mesh.colors.size()) + " colours for " + std::to_string(n) + " vertices");
  }
  // Faces are written as int indices.
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw InvalidArgument(prefix + std::to_string(n) + " vertices are too many for int indices");
  }
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (const std::uint32_t v : mesh.faces[f]) {
      if (v >= n) {
        throw InvalidArgument(prefix + "face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                              " but the mesh has " + std::to_string(n));
      }
    }
  }
}

void check_writable(const std::string& path, const PointCloud& cloud) {
  const std::size_t n = cloud.size();
  const std::string prefix = path + ": cannot write PLY: ";
  if (cloud.y.size() != n || cloud.z.size() != n) throw InvalidArgument(prefix + "x, y and z differ in size");
  if (cloud.has_color() && cloud.rgba.size() != n) {
    throw InvalidArgument(prefix + std::to_string(cloud.rgba.size()) + " colours for " + std::to_string(n) + " points");
  }
  if (cloud.has_normals() && (cloud.nx.size() != n || cloud.ny.size() != n || cloud.nz.size() != n)) {
    throw InvalidArgument(prefix + "nx, ny and nz must have one entry per point");
  }
}

}  // namespace

TriangleMesh read_ply_mesh(const std::string& path, double scale) {
  return read_ply_mesh_from_memory(read_ply_file(path), path, scale);
}

PointCloud read_ply_cloud(const std::string& path, double scale) {
  return read_ply_cloud_from_memory(read_ply_file(path), path, scale);
}

TriangleMesh read_ply_mesh_from_memory(std::string_view bytes, const std::string& source, double scale) {
  PlyData data = read_ply(bytes, source, scale, true);
  TriangleMesh mesh;
  mesh.vertices = std::move(data.positions);
  mesh.normals = std::move(data.normals);
  mesh.colors = std::move(data.colors);
  mesh.faces = std::move(data.faces);
  return mesh;
}

PointCloud read_ply_cloud_from_memory(std::string_view bytes, const std::string& source, double scale) {
  const PlyData data = read_ply(bytes, source, scale, false);
  PointCloud cloud;
  const std::size_t n = data.positions.size();
  cloud.x.reserve(n);
  cloud.y.reserve(n);
  cloud.z.reserve(n);
  for (const Eigen::Vector3f& p : data.positions) {
    cloud.x.push_back(p.x());
    cloud.y.push_back(p.y());
    cloud.z.push_back(p.z());
  }
  for (const Eigen::Vector3f& normal : data.normals) {
    cloud.nx.push_back(normal.x());
    cloud.ny.push_back(normal.y());
    cloud.nz.push_back(normal.z());
  }
  for (const auto& c : data.colors) cloud.rgba.push_back(pack_rgba(c[0], c[1], c[2]));
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.height = 1;
  return cloud;
}

void write_ply(const std::string& path, const TriangleMesh& mesh, PlyEncoding encoding) {
  check_writable(path, mesh);
  const std::size_t n = mesh.vertices.size();
  RecordWriter writer(encoding);
  writer.append_raw(ply_header(encoding, n, mesh.has_normals(), mesh.has_colors(), mesh.faces.size()));
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) writer.put(mesh.vertices[i][k]);
    if (mesh.has_normals()) {
      for (int k = 0; k < 3; ++k) writer.put(mesh.normals[i][k]);
    }
    if (mesh.has_colors()) {
      for (const std::uint8_t c : mesh.colors[i]) writer.put(c);
    }
    writer.end_record();
  }
  for (const auto& face : mesh.faces) {
    writer.put(std::uint8_t{3});
    for (const std::uint32_t v : face) writer.put(static_cast<std::int32_t>(v));
    writer.end_record();
  }
  write_file(path, writer.bytes());
}

void write_ply(const std::string& path, const PointCloud& cloud, PlyEncoding encoding, bool skip_invalid) {
  check_writable(path, cloud);
  const std::size_t n = cloud.size();
  std::vector<std::size_t> kept;
  kept.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!skip_invalid || cloud.valid(i)) kept.push_back(i);
  }

  RecordWriter writer(encoding);
  writer.append_raw(ply_header(encoding, kept.size(), cloud.has_normals(), cloud.has_color(), std::nullopt));
  for (const std::size_t i : kept) {
    writer.put(cloud.x[i]);
    writer.put(cloud.y[i]);
    writer.put(cloud.z[i]);
    if (cloud.has_normals()) {
      writer.put(cloud.nx[i]);
      writer.put(cloud.ny[i]);
      writer.put(cloud.nz[i]);
    }
    if (cloud.has_color()) {
      writer.put(red(cloud.rgba[i]));
      writer.put(green(cloud.rgba[i]));
      writer.put(blue(cloud.rgba[i]));
    }
    writer.end_record();
  }
  write_file(path, writer.bytes());
}

}  // namespace pose6d::io
