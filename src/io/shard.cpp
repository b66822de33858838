#include "pose6d/io/shard.hpp"

#include <cctype>
#include <cstdlib>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::io {

namespace {

std::string trim(const std::string& s) {
  std::size_t begin = 0, end = s.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(s[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(s[end - 1]))) --end;
  return s.substr(begin, end - begin);
}

// A positive decimal integer that fits an int, or -1 (digits only: no sign, no blanks, no "1e3").
long long parse_count(const std::string& s) {
  if (s.empty() || s.size() > 9) return -1;
  for (char c : s) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
  }
  return std::strtoll(s.c_str(), nullptr, 10);
}

}  // namespace

void Shard::validate() const {
  require_param(count >= 1, "Shard.count", ">= 1", count);
  require_param(index >= 1 && index <= count, "Shard.index", "in [1, count]", index);
}

std::string Shard::text() const { return std::to_string(index) + "/" + std::to_string(count); }

Shard parse_shard(const std::string& text, const std::string& what) {
  const std::string s = trim(text);
  const std::string where = what + " '" + text + "'";
  const std::size_t slash = s.find('/');
  if (slash == std::string::npos) throw InvalidArgument(where + ": expected K/N (shard K of N, 1 <= K <= N), e.g. 2/8");
  const long long k = parse_count(trim(s.substr(0, slash)));
  const long long n = parse_count(trim(s.substr(slash + 1)));
  if (k < 0 || n < 0) throw InvalidArgument(where + ": K and N must be whole numbers (shard K of N, 1 <= K <= N), e.g. 2/8");
  if (n < 1) throw InvalidArgument(where + ": N must be at least 1, got " + std::to_string(n));
  if (k < 1 || k > n) {
    throw InvalidArgument(where + ": K must be in 1.." + std::to_string(n) + " (shards are numbered from 1), got " +
                          std::to_string(k));
  }
  Shard shard;
  shard.index = static_cast<int>(k);
  shard.count = static_cast<int>(n);
  return shard;
}

}  // namespace pose6d::io
