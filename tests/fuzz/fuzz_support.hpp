#pragma once
// Shared by the libFuzzer targets: run one reader on the input and accept only pose6d's own
// exceptions. Anything else that escapes (std::bad_alloc, std::length_error, a nlohmann or OpenCV
// exception, ...) propagates out of LLVMFuzzerTestOneInput, which libFuzzer reports as a crash: the
// library promises a pose6d::Error naming the input for every bad file.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "pose6d/core/error.hpp"

namespace pose6d::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The messages must name the input: a check that every reader keeps that promise.
inline void check_message(const pose6d::Error& e, const std::string& source) {
  if (std::string_view(e.what()).find(source) == std::string_view::npos) __builtin_trap();
}

template <class F>
void run(const std::string& source, F read) {
  try {
    read();
  } catch (const pose6d::Error& e) {
    check_message(e, source);
  }
}

}  // namespace pose6d::fuzz
