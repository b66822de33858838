#include "pose6d/io/pcd.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/io/lzf.hpp"

namespace pose6d::io {
namespace {

// ---------------------------------------------------------------------------------------------
// Small parsing helpers

// Splits a line at spaces, tabs and carriage returns into `tokens` (reused, so that the ascii body
// costs no allocation per point).
void split_tokens(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t pos = 0;
  while (true) {
    pos = line.find_first_not_of(" \t\r", pos);
    if (pos == std::string_view::npos) return;
    const std::size_t end = std::min(line.find_first_of(" \t\r", pos), line.size());
    tokens.push_back(line.substr(pos, end - pos));
    pos = end;
  }
}

// Parses the whole token as a number (from_chars: locale-independent; for floats it accepts
// "nan", "-nan" and "inf", which is how PCD writes invalid points).
template <typename T>
bool parse_number(std::string_view token, T& value) {
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}


std::string line_prefix(std::size_t line_number) { return "line " + std::to_string(line_number) + ": "; }

// a * b, or nothing when the product does not fit in 64 bits (sizes come from untrusted headers).
std::optional<std::uint64_t> checked_product(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::nullopt;
  return a * b;
}

template <typename T>
T load(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return value;
}

// ---------------------------------------------------------------------------------------------
// The header

struct Field {
  std::string name;
  std::size_t size = 4;    // bytes per element: 1, 2, 4 or 8
  char type = 'F';         // F float, U unsigned, I signed
  std::size_t count = 1;   // elements per point (e.g. 33 for fpfh)
  std::size_t offset = 0;  // byte offset inside a binary (point-major) record
  std::size_t token = 0;   // index of its first value on an ascii line
  std::size_t bytes() const { return size * count; }
  // PCL's padding fields: present in binary records and ascii lines, absent from compressed data.
  bool is_padding() const { return name == "_"; }
};

struct Header {
  std::vector<Field> fields;
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::size_t points = 0;
  PcdEncoding encoding = PcdEncoding::ascii;
  std::size_t point_size = 0;       // bytes of one binary record
  std::size_t values_per_line = 0;  // values on one ascii line
  std::size_t body = 0;             // file offset of the first byte after the DATA line
  std::size_t body_line = 0;        // line number of the first body line (ascii error messages)
};

// The header lines as they were written, before their values are checked against each other.
struct HeaderLine {
  std::size_t number = 0;  // 0: the line is absent
  std::vector<std::string_view> values;
};

struct RawHeader {
  HeaderLine version, fields, size, type, count, width, height, viewpoint, points, data;
  std::size_t body = 0;       // file offset of the first byte after the DATA line
  std::size_t body_line = 0;  // its line number
};

HeaderLine* header_slot(RawHeader& raw, std::string_view keyword) {
  if (keyword == "VERSION") return &raw.version;
  if (keyword == "FIELDS" || keyword == "COLUMNS") return &raw.fields;  // COLUMNS: PCD v0.5
  if (keyword == "SIZE") return &raw.size;
  if (keyword == "TYPE") return &raw.type;
  if (keyword == "COUNT") return &raw.count;
  if (keyword == "WIDTH") return &raw.width;
  if (keyword == "HEIGHT") return &raw.height;
  if (keyword == "VIEWPOINT") return &raw.viewpoint;
  if (keyword == "POINTS") return &raw.points;
  if (keyword == "DATA") return &raw.data;
  return nullptr;
}

// Reads the header lines up to and including DATA.
RawHeader read_raw_header(const std::string& path, std::string_view file) {
  if (file.empty()) throw FormatError(path, "empty file (no PCD header)");
  RawHeader raw;
  std::vector<std::string_view> tokens;
  std::size_t pos = 0;
  std::size_t number = 0;
  while (pos < file.size()) {
    const std::size_t eol = file.find('\n', pos);
    const std::size_t end = eol == std::string_view::npos ? file.size() : eol;
    const std::string_view line = file.substr(pos, end - pos);
    pos = eol == std::string_view::npos ? file.size() : eol + 1;
    ++number;

    split_tokens(line, tokens);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    HeaderLine* slot = header_slot(raw, tokens[0]);
    if (slot == nullptr) {
      throw FormatError(path, line_prefix(number) + "unknown header keyword " + quoted_excerpt(tokens[0], 40) +
                                  " (before any DATA line)");
    }
    if (slot->number != 0) {
      throw FormatError(path, line_prefix(number) + "second " + std::string(tokens[0]) + " line (first on line " +
                                  std::to_string(slot->number) + ")");
    }
    slot->number = number;
    slot->values.assign(tokens.begin() + 1, tokens.end());
    if (slot == &raw.data) {
      raw.body = pos;
      raw.body_line = number + 1;
      return raw;
    }
  }
  throw FormatError(path, "header has no DATA line");
}

void require_line(const std::string& path, const HeaderLine& line, const char* keyword) {
  if (line.number == 0) throw FormatError(path, std::string("header has no ") + keyword + " line");
}

std::uint64_t single_integer(const std::string& path, const HeaderLine& line, const char* keyword) {
  std::uint64_t value = 0;
  if (line.values.size() != 1 || !parse_number(line.values[0], value)) {
    throw FormatError(path, line_prefix(line.number) + keyword + " must be one non-negative integer");
  }
  return value;
}

void check_version(const std::string& path, const HeaderLine& line) {
  if (line.number == 0) return;  // optional
  // PCL wrote ".7" for a long time before "0.7".
  for (const char* known : {"0.7", ".7", "0.6", ".6", "0.5", ".5"}) {
    if (line.values.size() == 1 && line.values[0] == known) return;
  }
  throw FormatError(path, line_prefix(line.number) + "unsupported VERSION (expected 0.5, 0.6 or 0.7)");
}

// VIEWPOINT (tx ty tz qw qx qy qz) is checked for form only: a PointCloud has no sensor pose.
void check_viewpoint(const std::string& path, const HeaderLine& line) {
  if (line.number == 0) return;  // optional
  float value = 0.0f;
  bool numeric = line.values.size() == 7;
  for (std::size_t i = 0; numeric && i < 7; ++i) numeric = parse_number(line.values[i], value);
  if (!numeric)
    throw FormatError(path, line_prefix(line.number) + "VIEWPOINT must be 7 numbers (tx ty tz qw qx qy qz)");
}

PcdEncoding parse_encoding(const std::string& path, const HeaderLine& line) {
  const std::string_view value = line.values.empty() ? std::string_view() : line.values[0];
  if (line.values.size() == 1) {
    if (value == "ascii") return PcdEncoding::ascii;
    if (value == "binary") return PcdEncoding::binary;
    if (value == "binary_compressed") return PcdEncoding::binary_compressed;
  }
  throw FormatError(path, line_prefix(line.number) + "unknown DATA encoding " + quoted_excerpt(value, 40) +
                              " (expected ascii, binary or binary_compressed)");
}

std::vector<Field> parse_fields(const std::string& path, const RawHeader& raw) {
  require_line(path, raw.fields, "FIELDS");
  require_line(path, raw.size, "SIZE");
  require_line(path, raw.type, "TYPE");
  const std::size_t n = raw.fields.values.size();
  if (n == 0) throw FormatError(path, line_prefix(raw.fields.number) + "FIELDS names no field");
  const auto check_length = [&](const HeaderLine& line, const char* keyword) {
    if (line.values.size() != n) {
      throw FormatError(path, line_prefix(line.number) + keyword + " has " + std::to_string(line.values.size()) +
                                  " values but FIELDS names " + std::to_string(n) + " fields");
    }
  };
  check_length(raw.size, "SIZE");
  check_length(raw.type, "TYPE");
  if (raw.count.number != 0) check_length(raw.count, "COUNT");

  std::vector<Field> fields(n);
  std::size_t offset = 0;
  std::size_t token = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Field& f = fields[i];
    f.name = std::string(raw.fields.values[i]);
    const std::string which = " of field " + quoted_excerpt(f.name);
    if (!f.is_padding()) {
      for (std::size_t j = 0; j < i; ++j) {
        if (fields[j].name == f.name)
          throw FormatError(path, line_prefix(raw.fields.number) + "field " + quoted_excerpt(f.name) + " appears twice");
      }
    }
    if (!parse_number(raw.size.values[i], f.size) || (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8)) {
      throw FormatError(path, line_prefix(raw.size.number) + "SIZE " + quoted_excerpt(raw.size.values[i]) + which +
                                  " is not 1, 2, 4 or 8");
    }
    const std::string_view type = raw.type.values[i];
    if (type != "F" && type != "U" && type != "I") {
      throw FormatError(path, line_prefix(raw.type.number) + "TYPE " + quoted_excerpt(type) + which + " is not F, U or I");
    }
    f.type = type[0];
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      throw FormatError(path, line_prefix(raw.size.number) + "SIZE " + std::to_string(f.size) + which +
                                  " is not 4 or 8 as TYPE F needs");
    }
    if (raw.count.number != 0) {
      std::uint32_t count = 0;  // 32 bits keep size * count and their sum far from overflow
      if (!parse_number(raw.count.values[i], count) || count == 0) {
        throw FormatError(path, line_prefix(raw.count.number) + "COUNT " + quoted_excerpt(raw.count.values[i]) + which +
                                    " is not a positive integer");
      }
      f.count = count;
    }
    f.offset = offset;
    f.token = token;
    offset += f.bytes();
    token += f.count;
  }
  return fields;
}

Header parse_header(const std::string& path, std::string_view file) {
  const RawHeader raw = read_raw_header(path, file);
  Header header;
  header.body = raw.body;
  header.body_line = raw.body_line;
  check_version(path, raw.version);
  check_viewpoint(path, raw.viewpoint);
  header.encoding = parse_encoding(path, raw.data);
  header.fields = parse_fields(path, raw);
  for (const Field& f : header.fields) {
    header.point_size += f.bytes();
    header.values_per_line += f.count;
  }

  require_line(path, raw.width, "WIDTH");
  require_line(path, raw.points, "POINTS");
  const std::uint64_t width = single_integer(path, raw.width, "WIDTH");
  const std::uint64_t height = raw.height.number == 0 ? 1 : single_integer(path, raw.height, "HEIGHT");
  const std::uint64_t points = single_integer(path, raw.points, "POINTS");
  const std::optional<std::uint64_t> product = checked_product(width, height);
  if (!product || *product != points) {
    throw FormatError(path, "WIDTH * HEIGHT = " + std::to_string(width) + " * " + std::to_string(height) +
                                (product ? " = " + std::to_string(*product) : std::string(" (overflows)")) +
                                " differs from POINTS = " + std::to_string(points));
  }
  constexpr std::uint64_t kMax32 = std::numeric_limits<std::uint32_t>::max();
  if (width > kMax32 || height > kMax32) throw FormatError(path, "WIDTH or HEIGHT does not fit in 32 bits");
  header.width = static_cast<std::uint32_t>(width);
  header.height = static_cast<std::uint32_t>(height);
  header.points = static_cast<std::size_t>(points);
  return header;
}

// ---------------------------------------------------------------------------------------------
// Which fields the cloud keeps

struct Selection {
  const Field* x = nullptr;
  const Field* y = nullptr;
  const Field* z = nullptr;
  const Field* normal[3] = {nullptr, nullptr, nullptr};
  const Field* color = nullptr;
  bool color_is_rgb = false;  // PCL's "rgb" carries no alpha: the cloud gets alpha 255
  const Field* label = nullptr;
};

const Field* find_field(const std::vector<Field>& fields, const char* name) {
  for (const Field& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string field_description(const Field& f) {
  return "TYPE " + std::string(1, f.type) + " SIZE " + std::to_string(f.size) + " COUNT " + std::to_string(f.count);
}

// The field `name`, which must exist and hold one float per point.
const Field* float_field(const std::string& path, const std::vector<Field>& fields, const char* name) {
  const Field* f = find_field(fields, name);
  if (f == nullptr) {
    std::string names;
    for (const Field& g : fields) names += (names.empty() ? "" : " ") + g.name;
    throw FormatError(path, std::string("FIELDS has no '") + name + "' field (found: " + names + ")");
  }
  if (f->type != 'F' || f->count != 1) {
    throw FormatError(path, "field " + quoted_excerpt(f->name) + " must be TYPE F COUNT 1, found " + field_description(*f));
  }
  return f;
}

Selection select_fields(const std::string& path, const std::vector<Field>& fields) {
  Selection s;
  s.x = float_field(path, fields, "x");
  s.y = float_field(path, fields, "y");
  s.z = float_field(path, fields, "z");
  // Normals are kept only when all three components are there.
  if (find_field(fields, "normal_x") && find_field(fields, "normal_y") && find_field(fields, "normal_z")) {
    s.normal[0] = float_field(path, fields, "normal_x");
    s.normal[1] = float_field(path, fields, "normal_y");
    s.normal[2] = float_field(path, fields, "normal_z");
  }
  // "rgba" wins over "rgb" when a file has both: it carries the alpha.
  s.color = find_field(fields, "rgba");
  if (s.color == nullptr) {
    s.color = find_field(fields, "rgb");
    s.color_is_rgb = s.color != nullptr;
  }
  if (s.color != nullptr && (s.color->size != 4 || s.color->count != 1)) {
    throw FormatError(path, "field " + quoted_excerpt(s.color->name) + " must be SIZE 4 COUNT 1 (packed colour), found " +
                                field_description(*s.color));
  }
  s.label = find_field(fields, "label");
  if (s.label != nullptr && (s.label->type == 'F' || s.label->size > 4 || s.label->count != 1)) {
    throw FormatError(
        path, "field 'label' must be TYPE U or I, SIZE 1, 2 or 4, COUNT 1, found " + field_description(*s.label));
  }
  return s;
}

PointCloud empty_cloud(const Header& header, const Selection& s) {
  PointCloud cloud;
  cloud.x.resize(header.points);
  cloud.y.resize(header.points);
  cloud.z.resize(header.points);
  if (s.normal[0] != nullptr) {
    cloud.nx.resize(header.points);
    cloud.ny.resize(header.points);
    cloud.nz.resize(header.points);
  }
  if (s.color != nullptr) cloud.rgba.resize(header.points);
  if (s.label != nullptr) cloud.label.resize(header.points);
  cloud.width = header.width;
  cloud.height = header.height;
  return cloud;
}

constexpr std::uint32_t kOpaque = 0xFF000000u;

// ---------------------------------------------------------------------------------------------
// binary and binary_compressed bodies: each field's values lie at base + i * stride

struct Column {
  const char* base = nullptr;
  std::size_t stride = 0;
};

void copy_floats(const Field& f, Column c, std::vector<float>& out) {
  if (f.size == 4) {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = load<float>(c.base + i * c.stride);
  } else {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(load<double>(c.base + i * c.stride));
  }
}

std::uint32_t load_integer(const char* p, const Field& f) {
  // Signed labels (-1 = unlabelled in some datasets) keep their two's-complement bits.
  if (f.type == 'I') {
    if (f.size == 1) return static_cast<std::uint32_t>(load<std::int8_t>(p));
    if (f.size == 2) return static_cast<std::uint32_t>(load<std::int16_t>(p));
    return static_cast<std::uint32_t>(load<std::int32_t>(p));
  }
  if (f.size == 1) return load<std::uint8_t>(p);
  if (f.size == 2) return load<std::uint16_t>(p);
  return load<std::uint32_t>(p);
}

PointCloud cloud_from_columns(const Header& header, const Selection& s, const std::vector<Column>& columns) {
  PointCloud cloud = empty_cloud(header, s);
  const auto column = [&](const Field* f) { return columns[static_cast<std::size_t>(f - header.fields.data())]; };
  copy_floats(*s.x, column(s.x), cloud.x);
  copy_floats(*s.y, column(s.y), cloud.y);
  copy_floats(*s.z, column(s.z), cloud.z);
  if (s.normal[0] != nullptr) {
    copy_floats(*s.normal[0], column(s.normal[0]), cloud.nx);
    copy_floats(*s.normal[1], column(s.normal[1]), cloud.ny);
    copy_floats(*s.normal[2], column(s.normal[2]), cloud.nz);
  }
  if (s.color != nullptr) {
    const Column c = column(s.color);
    const std::uint32_t alpha = s.color_is_rgb ? kOpaque : 0u;
    for (std::size_t i = 0; i < header.points; ++i) cloud.rgba[i] = load<std::uint32_t>(c.base + i * c.stride) | alpha;
  }
  if (s.label != nullptr) {
    const Column c = column(s.label);
    for (std::size_t i = 0; i < header.points; ++i) cloud.label[i] = load_integer(c.base + i * c.stride, *s.label);
  }
  return cloud;
}

PointCloud read_binary_body(const std::string& path, std::string_view body, const Header& header, const Selection& s) {
  const std::optional<std::uint64_t> needed = checked_product(header.points, header.point_size);
  // Bytes after the records are ignored, as PCL does (old PCL versions pad their files).
  if (!needed || *needed > body.size()) {
    throw FormatError(path, "truncated binary body: " + std::to_string(body.size()) +
                                " bytes for POINTS = " + std::to_string(header.points) + " records of " +
                                std::to_string(header.point_size) + " bytes");
  }
  std::vector<Column> columns;
  for (const Field& f : header.fields) columns.push_back({body.data() + f.offset, header.point_size});
  return cloud_from_columns(header, s, columns);
}

// binary_compressed: uint32 compressed size, uint32 uncompressed size, then an LZF stream that
// expands to the fields one after another (all x, then all y, ...), padding fields left out.
PointCloud read_compressed_body(const std::string& path, std::string_view body, const Header& header,
                                const Selection& s) {
  if (body.size() < 8) {
    throw FormatError(
        path, "binary_compressed body has " + std::to_string(body.size()) + " bytes, less than its 8-byte size prefix");
  }
  const std::uint32_t compressed_size = load<std::uint32_t>(body.data());
  const std::uint32_t uncompressed_size = load<std::uint32_t>(body.data() + 4);
  if (compressed_size > body.size() - 8) {
    throw FormatError(path, "compressed size " + std::to_string(compressed_size) + " is larger than the " +
                                std::to_string(body.size() - 8) + " bytes that follow the size prefix");
  }
  std::size_t packed_point_size = 0;
  for (const Field& f : header.fields) packed_point_size += f.is_padding() ? 0 : f.bytes();
  const std::optional<std::uint64_t> expected = checked_product(header.points, packed_point_size);
  if (!expected || *expected != uncompressed_size) {
    throw FormatError(path, "uncompressed size " + std::to_string(uncompressed_size) +
                                " differs from POINTS * point size = " + std::to_string(header.points) + " * " +
                                std::to_string(packed_point_size));
  }
  const std::string unpacked = lzf_decompress(body.substr(8, compressed_size), uncompressed_size, path);

  std::vector<Column> columns;
  std::size_t offset = 0;
  for (const Field& f : header.fields) {
    columns.push_back({unpacked.data() + offset, f.bytes()});  // a padding field's column is never read
    if (!f.is_padding()) offset += header.points * f.bytes();
  }
  return cloud_from_columns(header, s, columns);
}

// ---------------------------------------------------------------------------------------------
// ascii body: one point per non-empty line, values separated by spaces or tabs

float parse_float_token(const std::string& path, std::size_t line, std::string_view token, const Field& f) {
  float value = 0.0f;
  if (!parse_number(token, value)) {
    throw FormatError(path, line_prefix(line) + quoted_excerpt(token, 40) + " is not a number (field " +
                                quoted_excerpt(f.name) + ")");
  }
  return value;
}

std::uint32_t parse_integer_token(const std::string& path, std::size_t line, std::string_view token, const Field& f) {
  std::int64_t value = 0;
  if (!parse_number(token, value) || value < std::numeric_limits<std::int32_t>::min() ||
      value > std::numeric_limits<std::uint32_t>::max()) {
    throw FormatError(path, line_prefix(line) + quoted_excerpt(token, 40) + " is not a 32-bit integer (field " +
                                quoted_excerpt(f.name) + ")");
  }
  return static_cast<std::uint32_t>(value);
}

// A packed colour is an integer (current PCL writes the bits of "rgb" as an unsigned integer, since
// opaque colours are NaN as floats) or, from older writers and Open3D, a float whose bits are the
// colour. No such float prints as a plain integer except 0, whose bits are 0 either way.
std::uint32_t parse_color_token(const std::string& path, std::size_t line, std::string_view token, const Field& f) {
  std::uint32_t bits = 0;
  if (parse_number(token, bits)) return bits;
  if (f.type != 'F') return parse_integer_token(path, line, token, f);
  const float value = parse_float_token(path, line, token, f);
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

PointCloud read_ascii_body(const std::string& path, std::string_view body, const Header& header, const Selection& s) {
  // Before allocating: every value takes at least one character and one separator.
  const std::size_t min_line = 2 * header.values_per_line;
  if (header.points > (body.size() + 1) / min_line) {
    throw FormatError(path, "POINTS = " + std::to_string(header.points) + " needs at least " +
                                std::to_string(min_line) + " bytes per point but the ascii body has " +
                                std::to_string(body.size()) + " bytes");
  }
  PointCloud cloud = empty_cloud(header, s);
  const bool normals = s.normal[0] != nullptr;
  std::vector<std::string_view> tokens;
  // COUNT is untrusted too (up to 2^32 - 1 a field): with POINTS = 0 the check above passes for any
  // line length, so reserve no more tokens than the body has characters for.
  tokens.reserve(std::min(header.values_per_line, body.size() / 2 + 1));
  std::size_t point = 0;
  std::size_t line = header.body_line;
  for (std::size_t pos = 0; pos < body.size(); ++line) {
    const std::size_t eol = body.find('\n', pos);
    const std::size_t end = eol == std::string_view::npos ? body.size() : eol;
    split_tokens(body.substr(pos, end - pos), tokens);
    pos = eol == std::string_view::npos ? body.size() : eol + 1;
    if (tokens.empty()) continue;
    if (point == header.points) {
      throw FormatError(
          path, line_prefix(line) + "more points in the ascii body than POINTS = " + std::to_string(header.points));
    }
    if (tokens.size() != header.values_per_line) {
      throw FormatError(path, line_prefix(line) + std::to_string(tokens.size()) + " values, expected " +
                                  std::to_string(header.values_per_line) + " (one per FIELDS element)");
    }
    const auto float_at = [&](const Field* f) { return parse_float_token(path, line, tokens[f->token], *f); };
    cloud.x[point] = float_at(s.x);
    cloud.y[point] = float_at(s.y);
    cloud.z[point] = float_at(s.z);
    if (normals) {
      cloud.nx[point] = float_at(s.normal[0]);
      cloud.ny[point] = float_at(s.normal[1]);
      cloud.nz[point] = float_at(s.normal[2]);
    }
    if (s.color != nullptr) {
      const std::uint32_t bits = parse_color_token(path, line, tokens[s.color->token], *s.color);
      cloud.rgba[point] = s.color_is_rgb ? (bits | kOpaque) : bits;
    }
    if (s.label != nullptr) cloud.label[point] = parse_integer_token(path, line, tokens[s.label->token], *s.label);
    ++point;
  }
  if (point != header.points) {
    throw FormatError(
        path, "truncated ascii body: " + std::to_string(point) + " points, POINTS = " + std::to_string(header.points));
  }
  return cloud;
}

std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!in || ec) throw IoError(path, "cannot open for reading" + (ec ? ": " + ec.message() : std::string()));
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != bytes.size()) throw IoError(path, "read failed");
  return bytes;
}

// ---------------------------------------------------------------------------------------------
// Writing: every field written is 4 bytes per point

struct OutColumn {
  const char* name;
  char type;
  const void* values;  // cloud.size() floats or uint32s
};

void check_writable(const PointCloud& cloud) {
  const std::size_t n = cloud.size();
  const auto same = [n](std::size_t m) { return m == 0 || m == n; };
  if (cloud.y.size() != n || cloud.z.size() != n || !same(cloud.rgba.size()) || !same(cloud.label.size()) ||
      !same(cloud.nx.size()) || cloud.ny.size() != cloud.nx.size() || cloud.nz.size() != cloud.nx.size()) {
    throw InvalidArgument("write_pcd: the cloud's fields differ in length from its " + std::to_string(n) + " points");
  }
  if (std::uint64_t{cloud.width} * cloud.height != n) {
    throw InvalidArgument("write_pcd: width * height = " + std::to_string(cloud.width) + " * " +
                          std::to_string(cloud.height) + " differs from the cloud's " + std::to_string(n) + " points");
  }
}

std::vector<OutColumn> output_columns(const PointCloud& cloud, PcdEncoding encoding) {
  std::vector<OutColumn> columns = {{"x", 'F', cloud.x.data()}, {"y", 'F', cloud.y.data()}, {"z", 'F', cloud.z.data()}};
  // PCL's "rgb" is a float in binary; in ascii PCL declares it U and writes the bits as an integer,
  // because opaque colours are NaN as floats and would not survive as text. The alpha byte is
  // written but not read back: "rgb" means opaque.
  if (cloud.has_color()) columns.push_back({"rgb", encoding == PcdEncoding::ascii ? 'U' : 'F', cloud.rgba.data()});
  if (cloud.has_normals()) {
    columns.push_back({"normal_x", 'F', cloud.nx.data()});
    columns.push_back({"normal_y", 'F', cloud.ny.data()});
    columns.push_back({"normal_z", 'F', cloud.nz.data()});
  }
  if (cloud.has_labels()) columns.push_back({"label", 'U', cloud.label.data()});
  return columns;
}

std::string header_text(const PointCloud& cloud, const std::vector<OutColumn>& columns, PcdEncoding encoding) {
  std::string names, sizes, types, counts;
  for (const OutColumn& c : columns) {
    names += std::string(" ") + c.name;
    sizes += " 4";
    types += std::string(" ") + c.type;
    counts += " 1";
  }
  const char* data = encoding == PcdEncoding::ascii    ? "ascii"
                     : encoding == PcdEncoding::binary ? "binary"
                                                       : "binary_compressed";
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS" + names + "\nSIZE" + sizes + "\nTYPE" +
         types + "\nCOUNT" + counts + "\nWIDTH " + std::to_string(cloud.width) + "\nHEIGHT " +
         std::to_string(cloud.height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(cloud.size()) +
         "\nDATA " + data + "\n";
}

// Shortest text that reads back to the same float ("nan" for NaN).
void append_value(std::string& out, const OutColumn& c, std::size_t i) {
  char buffer[32];
  const char* src = static_cast<const char*>(c.values) + 4 * i;
  const std::to_chars_result r = c.type == 'F'
                                     ? std::to_chars(buffer, buffer + sizeof buffer, load<float>(src))
                                     : std::to_chars(buffer, buffer + sizeof buffer, load<std::uint32_t>(src));
  out.append(buffer, r.ptr);
}

std::string ascii_body(std::size_t n, const std::vector<OutColumn>& columns) {
  std::string out;
  out.reserve(n * columns.size() * 12);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < columns.size(); ++j) {
      if (j > 0) out.push_back(' ');
      append_value(out, columns[j], i);
    }
    out.push_back('\n');
  }
  return out;
}

// Point-major records, as "binary" stores them.
std::string interleaved(std::size_t n, const std::vector<OutColumn>& columns) {
  const std::size_t record = 4 * columns.size();
  std::string out(n * record, '\0');
  for (std::size_t j = 0; j < columns.size(); ++j) {
    const char* src = static_cast<const char*>(columns[j].values);
    for (std::size_t i = 0; i < n; ++i) std::memcpy(&out[i * record + 4 * j], src + 4 * i, 4);
  }
  return out;
}

// Field-major, LZF-compressed, behind its two sizes, as "binary_compressed" stores it. Grouping a
// field's values together is what makes it compress (neighbouring x values share their high bytes).
std::string compressed_body(std::size_t n, const std::vector<OutColumn>& columns) {
  std::string unpacked;
  unpacked.reserve(4 * n * columns.size());
  for (const OutColumn& c : columns) unpacked.append(static_cast<const char*>(c.values), 4 * n);
  if (unpacked.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("write_pcd: " + std::to_string(unpacked.size()) +
                          " bytes of points exceed binary_compressed's 32-bit size field");
  }
  const std::string stream = lzf_compress(unpacked);
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(stream.size()),
                                  static_cast<std::uint32_t>(unpacked.size())};
  std::string out(reinterpret_cast<const char*>(sizes), sizeof sizes);
  return out + stream;
}

}  // namespace

PointCloud read_pcd(const std::string& path) { return read_pcd_from_memory(read_whole_file(path), path); }

PointCloud read_pcd_from_memory(std::string_view file, const std::string& path) {
  const Header header = parse_header(path, file);
  const Selection selection = select_fields(path, header.fields);
  const std::string_view body = file.substr(header.body);
  if (header.encoding == PcdEncoding::ascii) return read_ascii_body(path, body, header, selection);
  if (header.encoding == PcdEncoding::binary) return read_binary_body(path, body, header, selection);
  return read_compressed_body(path, body, header, selection);
}

void write_pcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  check_writable(cloud);
  const std::vector<OutColumn> columns = output_columns(cloud, encoding);
  const std::string body = encoding == PcdEncoding::ascii    ? ascii_body(cloud.size(), columns)
                           : encoding == PcdEncoding::binary ? interleaved(cloud.size(), columns)
                                                             : compressed_body(cloud.size(), columns);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path, "cannot open for writing");
  const std::string header = header_text(cloud, columns, encoding);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  out.close();
  if (!out) throw IoError(path, "write failed");
}

}  // namespace pose6d::io
