#include "pose6d/io/json_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "pose6d/core/error.hpp"

namespace pose6d::io {

namespace {

std::string count_text(std::size_t n) { return std::to_string(n); }

// A first pass over the text that builds nothing and enforces the bounds of json_file.hpp, so that
// the document is only built once it is known to fit. (nlohmann's parser callback could count while
// building, but its DOM callback parser rescans the enclosing array after every object, which makes
// an array of 10^6 objects take minutes.) Malformed text is reported from here too.
class BoundsCheck : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit BoundsCheck(const std::string& source) : source_(source) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return container(); }
  bool key(string_t&) override { return true; }
  bool end_object() override { return end(); }
  bool start_array(std::size_t) override { return container(); }
  bool end_array() override { return end(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    // 406: a number literal beyond the double range ("1e999"), which nlohmann refuses rather than
    // reading an infinity. It escaped every reader as a nlohmann exception until fuzz_models_info
    // and the other JSON targets found it.
    if (e.id == 406) throw FormatError(source_, std::string("JSON number beyond the double range: ") + e.what());
    throw FormatError(source_, std::string("malformed JSON: ") + e.what());
  }

 private:
  bool value() {
    if (++values_ > kMaxJsonValues) {
      throw FormatError(source_, "JSON holds more than " + count_text(kMaxJsonValues) + " values (the most pose6d reads)");
    }
    return true;
  }
  bool container() {
    if (++depth_ > kMaxJsonDepth) {
      throw FormatError(source_, "JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    if (++containers_ > kMaxJsonContainers) {
      throw FormatError(source_, "JSON holds more than " + count_text(kMaxJsonContainers) +
                                     " objects and arrays (the most pose6d reads)");
    }
    return value();
  }
  bool end() {
    --depth_;
    return true;
  }

  const std::string& source_;
  std::size_t values_ = 0;
  std::size_t containers_ = 0;
  int depth_ = 0;
};

}  // namespace

nlohmann::json parse_json(std::string_view text, const std::string& source) {
  if (text.size() > kMaxJsonBytes) {
    throw FormatError(source, "JSON text of " + count_text(text.size()) + " bytes is larger than the " +
                                  count_text(kMaxJsonBytes) + " bytes pose6d reads");
  }
  BoundsCheck bounds(source);
  nlohmann::json::sax_parse(text.begin(), text.end(), &bounds);
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {  // not expected: the first pass has seen the same text
    throw FormatError(source, std::string("malformed JSON: ") + e.what());
  }
}

nlohmann::json read_json_file(const std::string& path) {
  if (std::filesystem::is_directory(path)) throw IoError(path, "is a folder, expected a JSON file");
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!in || ec) throw IoError(path, "cannot open file");
  // Checked before reading, so that a huge file is not loaded only to be refused.
  if (size > kMaxJsonBytes) {
    throw FormatError(path, "JSON file of " + std::to_string(size) + " bytes is larger than the " +
                                count_text(kMaxJsonBytes) + " bytes pose6d reads");
  }
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (static_cast<std::size_t>(in.gcount()) != text.size()) throw IoError(path, "read failed");
  return parse_json(text, path);
}

std::string json_excerpt(const nlohmann::json& j, std::size_t max_chars) {
  // replace: a string holding invalid UTF-8 (possible in a value built in code) must not throw here.
  std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > max_chars) {
    text.resize(max_chars > 3 ? max_chars - 3 : 0);
    text += "...";
  }
  return text;
}

void write_json_file(const std::string& path, const nlohmann::json& j, int indent) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError(path, "cannot open file for writing");
  out << j.dump(indent) << '\n';
  if (!out) throw IoError(path, "write failed");
}

double json_number(const nlohmann::json& j, const std::string& key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw FormatError(path, "missing key '" + key + "'");
  const nlohmann::json& v = j.at(key);
  if (!v.is_number()) throw FormatError(path, "key '" + key + "' must be a number, found " + json_excerpt(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw FormatError(path, "key '" + key + "' is not finite");
  return d;
}

std::vector<double> json_numbers(const nlohmann::json& j, const std::string& key, std::size_t n,
                                 const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw FormatError(path, "missing key '" + key + "'");
  const nlohmann::json& v = j.at(key);
  if (!v.is_array() || v.size() != n) {
    throw FormatError(path, "key '" + key + "' must be an array of " + std::to_string(n) + " numbers, found " +
                                (v.is_array() ? std::to_string(v.size()) + " elements" : json_excerpt(v)));
  }
  std::vector<double> out;
  out.reserve(n);
  for (const auto& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      throw FormatError(path, "key '" + key + "' must hold finite numbers, found " + json_excerpt(e));
    }
    out.push_back(e.get<double>());
  }
  return out;
}

}  // namespace pose6d::io
