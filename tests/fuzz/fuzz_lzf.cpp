// The LZF codec of binary_compressed PCD, directly: the first 2 input bytes give the expected
// size (little-endian; 16 bits keep the decoder's zero-filled output, and so each execution, small),
// the rest is the stream, so that the fuzzer reaches the decoder's own checks without building a
// PCD header. Every input must also survive compress -> decompress unchanged.

#include "fuzz_support.hpp"
#include "pose6d/io/lzf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = pose6d::fuzz::as_text(data, size);
  if (size >= 2) {
    const std::size_t expected = data[0] | (std::size_t{data[1]} << 8);
    pose6d::fuzz::run("fuzz.lzf", [&] { pose6d::io::lzf_decompress(bytes.substr(2), expected, "fuzz.lzf"); });
  }
  const std::string packed = pose6d::io::lzf_compress(bytes);
  if (pose6d::io::lzf_decompress(packed, bytes.size(), "round trip") != bytes) __builtin_trap();
  return 0;
}
