#pragma once
// Whitespace tokens of one line of a text format (the OBJ reader and the PLY header and ASCII body):
// ' ', '\t', '\r', '\v' and '\f' separate tokens; '\n' never reaches here, the readers split lines first.
// One copy for both readers (a unity build would otherwise see two definitions).
#include <cstddef>
#include <string_view>
#include <vector>

namespace pose6d::io::text {

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// The next token of `line` from `pos` (advanced past it), or an empty view at the line's end.
inline std::string_view next_token(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && is_space(line[pos])) ++pos;
  const std::size_t begin = pos;
  while (pos < line.size() && !is_space(line[pos])) ++pos;
  return line.substr(begin, pos - begin);
}

inline std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t pos = 0;
  for (std::string_view t = next_token(line, pos); !t.empty(); t = next_token(line, pos)) tokens.push_back(t);
  return tokens;
}

}  // namespace pose6d::io::text
