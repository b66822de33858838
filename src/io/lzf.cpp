#include "pose6d/io/lzf.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "pose6d/core/error.hpp"

namespace pose6d::io {
namespace {

// Limits of the format (liblzf's LZF_MAX_LIT, LZF_MAX_OFF, LZF_MAX_REF).
constexpr std::size_t kMaxLiteralRun = 32;  // control byte 0..31 encodes runs of 1..32
constexpr std::size_t kMaxDistance = 8192;  // 13 offset bits, plus one
constexpr std::size_t kMinMatch = 3;        // shorter matches would not save a byte
constexpr std::size_t kMaxMatch = 264;      // 7 + 255 length steps, plus two
// The best any token can do is a 3-byte back-reference of kMaxMatch bytes: a bound on the
// expansion, which lets the decoder reject an absurd expected size before allocating it.
constexpr std::size_t kMaxExpansion = kMaxMatch / 3;

// The hash table has the fewest slots, from 2^8 up to 2^14 (128 KB), that give one per input byte:
// 2^14 for inputs over 8 KB. A table larger than the input only costs its filling, which for short
// inputs was most of the time.
constexpr int kMaxHashBits = 14;
constexpr int kMinHashBits = 8;
constexpr std::size_t kNotSeen = std::numeric_limits<std::size_t>::max();

std::uint32_t prefix3(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 16) | (std::uint32_t{p[1]} << 8) | std::uint32_t{p[2]};
}

int hash_bits(std::size_t n) {
  int bits = kMinHashBits;
  while (bits < kMaxHashBits && (std::size_t{1} << bits) < n) ++bits;
  return bits;
}

// Fibonacci hashing of the 3-byte prefix into `bits` bits.
std::size_t hash3(std::uint32_t prefix, int bits) { return (prefix * 2654435761u) >> (32 - bits); }

void emit_literals(std::string_view input, std::size_t begin, std::size_t end, std::string& out) {
  while (begin < end) {
    const std::size_t run = std::min(kMaxLiteralRun, end - begin);
    out.push_back(static_cast<char>(run - 1));
    out.append(input.substr(begin, run));
    begin += run;
  }
}

void emit_back_reference(std::size_t length, std::size_t distance, std::string& out) {
  const std::size_t length_code = length - 2;    // 1 .. 262
  const std::size_t offset_code = distance - 1;  // 0 .. 8191
  const std::size_t high_offset = offset_code >> 8;
  if (length_code < 7) {
    out.push_back(static_cast<char>((length_code << 5) | high_offset));
  } else {
    out.push_back(static_cast<char>((7u << 5) | high_offset));
    out.push_back(static_cast<char>(length_code - 7));
  }
  out.push_back(static_cast<char>(offset_code & 0xFFu));
}

}  // namespace

std::string lzf_compress(std::string_view input) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(input.data());
  const std::size_t n = input.size();
  std::string out;
  out.reserve(n + n / kMaxLiteralRun + 1);

  // last_seen[hash] = the latest position whose 3-byte prefix had that hash.
  const int bits = hash_bits(n);
  std::vector<std::size_t> last_seen(std::size_t{1} << bits, kNotSeen);
  std::size_t literal_begin = 0;
  std::size_t i = 0;
  while (i + kMinMatch <= n) {
    const std::size_t slot = hash3(prefix3(bytes + i), bits);
    const std::size_t candidate = last_seen[slot];
    last_seen[slot] = i;
    const bool usable = candidate != kNotSeen && i - candidate <= kMaxDistance &&
                        std::memcmp(bytes + candidate, bytes + i, kMinMatch) == 0;
    if (!usable) {
      ++i;
      continue;
    }
    // The match may run into the bytes it is copying (candidate + length > i): decoders copy
    // forwards byte by byte, so that is how LZF encodes runs.
    const std::size_t limit = std::min(kMaxMatch, n - i);
    std::size_t length = kMinMatch;
    while (length < limit && bytes[candidate + length] == bytes[i + length]) ++length;

    emit_literals(input, literal_begin, i, out);
    emit_back_reference(length, i - candidate, out);
    // Index the positions inside the match as well, so that later repeats of them are found.
    for (std::size_t k = i + 1; k < i + length && k + kMinMatch <= n; ++k) last_seen[hash3(prefix3(bytes + k), bits)] = k;
    i += length;
    literal_begin = i;
  }
  emit_literals(input, literal_begin, n, out);
  return out;
}

std::string lzf_decompress(std::string_view stream, std::size_t expected_size, const std::string& source) {
  const auto* in = reinterpret_cast<const unsigned char*>(stream.data());
  const std::size_t in_size = stream.size();
  if (expected_size / kMaxExpansion > in_size) {
    throw FormatError(source, "LZF stream of " + std::to_string(in_size) + " bytes cannot expand to " +
                                  std::to_string(expected_size) + " bytes (at most " + std::to_string(kMaxExpansion) +
                                  " times its size)");
  }
  std::string out(expected_size, '\0');
  std::size_t ip = 0;
  std::size_t op = 0;
  std::size_t token = 0;  // where the token being decoded starts, for the error message
  const auto fail = [&](const std::string& why) {
    throw FormatError(source, "corrupt LZF stream: token at byte " + std::to_string(token) + " of " +
                                  std::to_string(in_size) + ": " + why);
  };

  while (ip < in_size) {
    token = ip;
    const unsigned control = in[ip++];
    if (control < kMaxLiteralRun) {
      const std::size_t run = control + 1u;
      if (run > in_size - ip) {
        fail("literal run of " + std::to_string(run) + " bytes, only " + std::to_string(in_size - ip) + " left");
      }
      if (run > expected_size - op) {
        fail("literal run of " + std::to_string(run) + " bytes overruns the expected " + std::to_string(expected_size) +
             " bytes of output");
      }
      std::memcpy(&out[op], in + ip, run);
      ip += run;
      op += run;
      continue;
    }

    std::size_t length = control >> 5;
    if (length == 7) {
      if (ip >= in_size) fail("back-reference is missing its length byte");
      length += in[ip++];
    }
    length += 2;
    if (ip >= in_size) fail("back-reference is missing its offset byte");
    const std::size_t distance = ((control & 0x1Fu) << 8) + in[ip++] + 1u;
    if (distance > op) {
      fail("back-reference " + std::to_string(distance) + " bytes back, only " + std::to_string(op) + " bytes decoded");
    }
    if (length > expected_size - op) {
      fail("back-reference of " + std::to_string(length) + " bytes overruns the expected " +
           std::to_string(expected_size) + " bytes of output");
    }
    char* dst = &out[op];
    const char* src = dst - distance;
    if (distance >= length) {
      std::memcpy(dst, src, length);
    } else {
      for (std::size_t k = 0; k < length; ++k) dst[k] = src[k];  // overlapping: a repeating pattern
    }
    op += length;
  }
  if (op != expected_size) {
    throw FormatError(source, "LZF stream ends after " + std::to_string(op) + " bytes of output, expected " +
                                  std::to_string(expected_size));
  }
  return out;
}

}  // namespace pose6d::io
