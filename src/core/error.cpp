#include "pose6d/core/error.hpp"

#include <cstdint>
#include <cstdio>
#include <string>

namespace pose6d {

namespace {

// The length of the valid UTF-8 sequence starting at text[i], or 0 if there is none there
// (overlong forms, surrogates and code points beyond U+10FFFF are not valid); its code point in
// `code`.
std::size_t utf8_length(std::string_view text, std::size_t i, std::uint32_t& code) {
  const auto byte = [&text](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
  const std::uint8_t b = byte(i);
  std::size_t n = 0;
  if (b >= 0xC2 && b <= 0xDF) {
    n = 2, code = b & 0x1Fu;
  } else if (b >= 0xE0 && b <= 0xEF) {
    n = 3, code = b & 0x0Fu;
  } else if (b >= 0xF0 && b <= 0xF4) {
    n = 4, code = b & 0x07u;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0u) != 0x80u) return 0;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  const bool overlong = (n == 3 && code < 0x800) || (n == 4 && code < 0x10000);
  const bool surrogate = code >= 0xD800 && code <= 0xDFFF;
  return overlong || surrogate || code > 0x10FFFF ? 0 : n;
}

// Code points a terminal may act on rather than show: the C1 controls (U+0080-U+009F, CSI among
// them), the line and paragraph separators and the bidirectional overrides and isolates (which
// reorder the text around them).
bool acts_on_terminal(std::uint32_t code) {
  return code < 0xA0 || code == 0x2028 || code == 0x2029 || (code >= 0x202A && code <= 0x202E) ||
         (code >= 0x2066 && code <= 0x2069);
}

}  // namespace

std::string printable_text(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<std::uint8_t>(text[i]);
    if ((b >= 0x20 && b < 0x7F) || b == '\n' || b == '\t') {
      out.push_back(static_cast<char>(b));
      ++i;
      continue;
    }
    std::uint32_t code = 0;
    if (const std::size_t n = b >= 0x80 ? utf8_length(text, i, code) : 0; n > 0 && !acts_on_terminal(code)) {
      out.append(text.substr(i, n));
      i += n;
      continue;
    }
    // One byte at a time, also for a whole sequence refused above: its continuation bytes are
    // not valid on their own and are escaped in turn.
    char escaped[5];
    std::snprintf(escaped, sizeof escaped, "\\x%02X", static_cast<unsigned>(b));
    out += escaped;
    ++i;
  }
  return out;
}

std::string quoted_excerpt(std::string_view value, std::size_t max_bytes) {
  if (value.size() <= max_bytes) return "'" + std::string(value) + "'";
  // Not in the middle of a UTF-8 sequence: back to the start of the character at the cut.
  std::size_t cut = max_bytes;
  while (cut > 0 && (static_cast<std::uint8_t>(value[cut]) & 0xC0u) == 0x80u) --cut;
  return "'" + std::string(value.substr(0, cut)) + "...' (" + std::to_string(value.size()) + " bytes)";
}

}  // namespace pose6d
