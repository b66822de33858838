// The BOP results CSV (BOP Challenge 2019 format, read like the BOP toolkit's load_bop_results):
//   scene_id,im_id,obj_id,score,R,t,time
//   2,3,1,0.98,r11 r12 r13 r21 r22 r23 r31 r32 r33,tx ty tz,0.25
#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/units.hpp"

namespace pose6d::io {

namespace {

constexpr std::array<std::string_view, 7> kColumns = {"scene_id", "im_id", "obj_id", "score", "R", "t", "time"};
constexpr std::string_view kHeader = "scene_id,im_id,obj_id,score,R,t,time";
constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

std::string read_text(const std::string& path) {
  // An ifstream "opens" a folder on Linux and then reads nothing: that would be an empty file.
  if (std::filesystem::is_directory(path)) throw IoError(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool is_space(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// Splits at every separator; each part trimmed (so "\r" of Windows line ends goes too).
std::vector<std::string_view> split(std::string_view s, char separator) {
  std::vector<std::string_view> parts;
  for (std::size_t start = 0;;) {
    const std::size_t end = s.find(separator, start);
    parts.push_back(trim(s.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start)));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

// The whitespace-separated values of the R and t fields (Python's str.split(), as the toolkit).
std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  for (;;) {
    while (i < s.size() && is_space(s[i])) ++i;
    if (i == s.size()) return out;
    const std::size_t start = i;
    while (i < s.size() && !is_space(s[i])) ++i;
    out.push_back(s.substr(start, i - start));
  }
}

// One line of the file, for error messages: "results.csv: line 17: R has 8 values, expected 9".
struct Line {
  const std::string& path;
  std::size_t number;  // 1-based

  [[noreturn]] void fail(const std::string& problem) const {
    throw FormatError(path, "line " + std::to_string(number) + ": " + problem);
  }
};

int parse_int(std::string_view text, std::string_view name, const Line& line) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc() || stop != end) {
    line.fail(std::string(name) + " " + quoted_excerpt(text) + " is not an integer");
  }
  return value;
}

double parse_double(std::string_view text, std::string_view name, const Line& line) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [stop, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || stop != end || (error != std::errc() && error != std::errc::result_out_of_range)) {
    line.fail(std::string(name) + " " + quoted_excerpt(text) + " is not a number");
  }
  // from_chars reads "nan" and "inf", and reports overflow as out of range.
  if (error == std::errc::result_out_of_range || !std::isfinite(value)) {
    line.fail(std::string(name) + " " + quoted_excerpt(text) + " is not a finite number");
  }
  return value;
}

// The n whitespace-separated numbers of the R (n = 9) or t (n = 3) field.
std::vector<double> parse_values(std::string_view field, std::string_view name, std::size_t n, const Line& line) {
  const std::vector<std::string_view> texts = words(field);
  if (texts.size() != n) {
    line.fail(std::string(name) + " has " + std::to_string(texts.size()) + " values, expected " + std::to_string(n));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < n; ++i) {
    values.push_back(parse_double(texts[i], std::string(name) + " value " + std::to_string(i + 1), line));
  }
  return values;
}

BopResult parse_row(std::string_view text, const Line& line) {
  const std::vector<std::string_view> fields = split(text, ',');
  if (fields.size() != kColumns.size()) {
    line.fail("has " + std::to_string(fields.size()) + " comma-separated fields, expected 7 (" + std::string(kHeader) +
              ")");
  }
  BopResult result;
  result.scene_id = parse_int(fields[0], kColumns[0], line);
  result.im_id = parse_int(fields[1], kColumns[1], line);
  result.obj_id = parse_int(fields[2], kColumns[2], line);
  result.score = parse_double(fields[3], kColumns[3], line);
  const std::vector<double> R = parse_values(fields[4], kColumns[4], 9, line);
  result.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(R.data());
  const std::vector<double> t = parse_values(fields[5], kColumns[5], 3, line);
  result.t_mm = Eigen::Vector3d(t[0], t[1], t[2]);
  result.time_s = parse_double(fields[6], kColumns[6], line);
  return result;
}

// Rows start with a digit or a sign; a first line that starts with a letter is meant as a header.
bool is_header(std::string_view text, const Line& line) {
  if (std::isalpha(static_cast<unsigned char>(text.front())) == 0) return false;
  const std::vector<std::string_view> names = split(text, ',');
  if (!std::equal(names.begin(), names.end(), kColumns.begin(), kColumns.end())) {
    line.fail("header " + quoted_excerpt(text) + " is not '" + std::string(kHeader) + "'");
  }
  return true;
}

void append_number(std::string& out, double value) {
  std::array<char, 32> buffer{};  // the longest shortest-form double has 24 characters
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  (void)error;  // cannot fail: the buffer is large enough for any double
  out.append(buffer.data(), end);
}

void append_values(std::string& out, const double* values, int n) {
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += ' ';
    append_number(out, values[i]);
  }
}

void require_finite(const BopResult& r, std::size_t index, const std::string& path) {
  const bool finite = std::isfinite(r.score) && r.R.allFinite() && r.t_mm.allFinite() && std::isfinite(r.time_s);
  if (!finite) {
    throw InvalidArgument(path + ": result " + std::to_string(index) +
                          " holds a non-finite score, R, t or time; BOP results cannot contain one");
  }
}

}  // namespace

Eigen::Isometry3d BopResult::T_cam_obj() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t_mm.unaryExpr(&metres_from_millimetres);  // as the BOP JSON readers convert
  return T;
}

std::vector<BopResult> read_results_csv(const std::string& path) {
  return read_results_csv_from_memory(read_text(path), path);
}

std::vector<BopResult> read_results_csv_from_memory(std::string_view text, const std::string& path) {
  if (text.substr(0, kUtf8Bom.size()) == kUtf8Bom) text.remove_prefix(kUtf8Bom.size());  // spreadsheets add one
  std::vector<BopResult> results;
  bool first = true;
  std::size_t number = 0;
  for (std::string_view row : split(text, '\n')) {
    const Line line{path, ++number};
    if (row.empty()) continue;  // blank lines, e.g. at the end
    const bool header = first && is_header(row, line);
    first = false;
    if (!header) results.push_back(parse_row(row, line));
  }
  return results;
}

void write_results_csv(const std::string& path, const std::vector<BopResult>& results) {
  std::string text(kHeader);
  text += '\n';
  for (std::size_t i = 0; i < results.size(); ++i) {
    const BopResult& r = results[i];
    require_finite(r, i, path);
    text += std::to_string(r.scene_id) + ',' + std::to_string(r.im_id) + ',' + std::to_string(r.obj_id) + ',';
    append_number(text, r.score);
    text += ',';
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = r.R;
    append_values(text, R.data(), 9);
    text += ',';
    append_values(text, r.t_mm.data(), 3);
    text += ',';
    append_number(text, r.time_s);
    text += '\n';
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open file for writing");
  out << text;
  out.flush();
  if (!out) throw IoError(path, "write failed");
}

}  // namespace pose6d::io
