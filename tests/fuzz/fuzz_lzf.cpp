// The LZF codec of binary_compressed PCD, directly: the first 4 input bytes give the expected
// size (so that the fuzzer reaches the decoder's own checks without building a PCD header), and
// every input must survive compress -> decompress unchanged.
#include <cstring>

#include "fuzz_support.hpp"
#include "pose6d/io/lzf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = pose6d::fuzz::as_text(data, size);
  if (size >= 4) {
    std::uint32_t expected = 0;
    std::memcpy(&expected, data, 4);
    pose6d::fuzz::run("fuzz.lzf", [&] { pose6d::io::lzf_decompress(bytes.substr(4), expected, "fuzz.lzf"); });
  }
  const std::string packed = pose6d::io::lzf_compress(bytes);
  if (pose6d::io::lzf_decompress(packed, bytes.size(), "round trip") != bytes) __builtin_trap();
  return 0;
}
