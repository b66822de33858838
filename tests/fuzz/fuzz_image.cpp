// Depth and colour image loading through pose6d's wrapper (src/io/image_io.cpp): the format
// sniffing and the header size checks are ours; the decoders are OpenCV's (libpng, libjpeg,
// libtiff, not instrumented), reached only after our checks pass.
#include "fuzz_support.hpp"
#include "pose6d/io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = pose6d::fuzz::as_text(data, size);
  pose6d::fuzz::run("fuzz.png", [&] {
    const pose6d::DepthImage d = pose6d::io::read_depth_from_memory(bytes, "fuzz.png");
    if (d.data.size() != static_cast<std::size_t>(d.width) * d.height) __builtin_trap();
  });
  pose6d::fuzz::run("fuzz.png", [&] {
    const pose6d::ColorImage c = pose6d::io::read_color_from_memory(bytes, "fuzz.png");
    if (c.data.size() != static_cast<std::size_t>(c.width) * c.height * 3) __builtin_trap();
  });
  return 0;
}
