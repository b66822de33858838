#pragma once
// The registration stage's on-disk cache format, shared by its two cache files (ppf_cache.cpp: the
// point-pair table; sift_cache.cpp: the SIFT keypoints of textured models): a 64-bit checksum, a
// payload writer and a bounds-checked reader, and the write-to-a-temporary-then-rename step.
// Internal to the stage (not installed).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include <unistd.h>

#include "pose6d/core/error.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::registration::cache_io {

inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;
inline constexpr std::uint64_t kFnvPrime = 1099511628211ull;

// FNV-1a (Fowler, Noll, Vo) with 64-bit words for bytes: h = rotl(h ^ word, 29) * prime, the
// rotation carrying a word's high bits into the low ones of later steps; the last bytes one at a
// time. A fast non-cryptographic hash (tens of MB of tables load in tens of ms): the cache guards
// against stale and damaged files, not against an adversary.
struct Fnv {
  std::uint64_t h = kFnvOffset;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      std::uint64_t w = 0;
      std::memcpy(&w, p + i, 8);
      w ^= h;
      h = ((w << 29) | (w >> 35)) * kFnvPrime;
    }
    for (; i < n; ++i) h = (h ^ p[i]) * kFnvPrime;
  }
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  void cloud(const PointCloud& c) { vec(c.x), vec(c.y), vec(c.z), vec(c.nx), vec(c.ny), vec(c.nz); }
};

// The payload is assembled in memory (its checksum is over these bytes), then written at once.
struct Writer {
  std::string out;
  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    value(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void cloud(const PointCloud& c) { vec(c.x), vec(c.y), vec(c.z), vec(c.nx), vec(c.ny), vec(c.nz); }
};

// Reads what Writer wrote; every count is checked against the bytes left, and any shortfall is a
// FormatError "corrupt model cache (...)" naming the file.
struct Reader {
  const std::string& path;
  const std::string& in;
  std::size_t at = 0;
  [[noreturn]] void corrupt(const std::string& what) const {
    throw FormatError(path, "corrupt model cache (" + what + ")");
  }
  void bytes(void* dst, std::size_t n) {
    if (n > in.size() - at) corrupt("it ends early, at byte " + std::to_string(in.size()));
    std::memcpy(dst, in.data() + at, n);
    at += n;
  }
  template <class T>
  T value() {
    T v{};
    bytes(&v, sizeof v);
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = value<std::uint64_t>();
    // A count is checked against the bytes left before anything is allocated.
    if (n > (in.size() - at) / sizeof(T)) corrupt("an array of " + std::to_string(n) + " items runs past the end");
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) bytes(v.data(), v.size() * sizeof(T));
    return v;
  }
  PointCloud cloud() {
    PointCloud c;
    c.x = vec<float>(), c.y = vec<float>(), c.z = vec<float>();
    c.nx = vec<float>(), c.ny = vec<float>(), c.nz = vec<float>();
    const std::size_t n = c.x.size();
    if (c.y.size() != n || c.z.size() != n || c.nx.size() != n || c.ny.size() != n || c.nz.size() != n) {
      corrupt("a point array of another length");
    }
    c.width = static_cast<std::uint32_t>(n);
    c.height = 1;
    return c;
  }
};

inline std::string read_file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw IoError(path, "cannot open the model cache");
  const std::streamoff size = f.tellg();
  if (size < 0) throw IoError(path, "cannot read the model cache");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  f.seekg(0);
  f.read(bytes.data(), size);
  if (f.gcount() != size) throw IoError(path, "cannot read the model cache");
  return bytes;
}

// Writes header then payload to a temporary name of this process and thread, then renames it to
// `path`: a reader never sees half a file, and writers of the same file never share a temporary
// (concurrent shards may share a cache). Throws IoError naming the file.
inline void write_file_atomically(const std::string& path, const std::string& header, const std::string& payload) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid()) + "_" +
                          std::to_string(std::hash<std::thread::id>{}(std::this_thread::get_id()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw IoError(tmp, "cannot write the model cache");
    f.write(header.data(), static_cast<std::streamsize>(header.size()));
    f.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    if (!f) throw IoError(tmp, "cannot write the model cache");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError(path, "cannot write the model cache (rename failed)");
  }
}

// The header every cache file starts with: magic, format version, the model's and the parameters'
// checksums, then the payload's. `kind` names the file in messages ("model", "SIFT").
struct CacheHeader {
  const char* magic;  // 8 bytes
  std::uint32_t version;
  std::uint64_t model_sum, params_sum;
  const char* kind;
  const char* params_what;  // what another params_sum means, e.g. "other registration parameters"
};

// Writes the header and `payload` atomically to `path`.
inline void write_cache_file(const std::string& path, const CacheHeader& h, const std::string& payload) {
  Fnv sum;
  sum.bytes(payload.data(), payload.size());
  Writer header;
  header.out.append(h.magic, 8);
  header.value(h.version);
  header.value(h.model_sum);
  header.value(h.params_sum);
  header.value(sum.h);
  write_file_atomically(path, header.out, payload);
}

// Checks the header of `bytes` (read from `path`) against h and the payload against its checksum,
// leaving r at the payload. Throws FormatError naming the file: wrong magic or checksum (corrupt),
// another version, another model or other parameters (stale).
inline void check_cache_header(Reader& r, const CacheHeader& h) {
  char magic[8];
  r.bytes(magic, sizeof magic);
  if (std::memcmp(magic, h.magic, sizeof magic) != 0) r.corrupt(std::string("not a pose6d ") + h.kind + " cache: wrong magic");
  const auto version = r.value<std::uint32_t>();
  if (version != h.version) {
    throw FormatError(r.path, std::string(h.kind) + " cache of format version " + std::to_string(version) +
                                  ", this program reads " + std::to_string(h.version));
  }
  if (r.value<std::uint64_t>() != h.model_sum) {
    throw FormatError(r.path, std::string("stale ") + h.kind + " cache (made from another model)");
  }
  if (r.value<std::uint64_t>() != h.params_sum) {
    throw FormatError(r.path, std::string("stale ") + h.kind + " cache (made with " + h.params_what + ")");
  }
  const auto payload_sum = r.value<std::uint64_t>();
  Fnv payload;
  payload.bytes(r.in.data() + r.at, r.in.size() - r.at);
  if (payload.h != payload_sum) r.corrupt("its checksum does not match its content");
}

}  // namespace pose6d::registration::cache_io
