// Wavefront OBJ reader.
#include "fuzz_support.hpp"
#include "pose6d/io/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pose6d::fuzz::run("fuzz.obj", [&] {
    const pose6d::TriangleMesh mesh = pose6d::io::read_obj_from_memory(pose6d::fuzz::as_text(data, size), "fuzz.obj");
    const std::size_t n = mesh.vertices.size();
    if ((!mesh.normals.empty() && mesh.normals.size() != n) || (!mesh.colors.empty() && mesh.colors.size() != n)) {
      __builtin_trap();
    }
    for (const auto& face : mesh.faces) {
      for (const std::uint32_t v : face) {
        if (v >= n) __builtin_trap();
      }
    }
  });
  return 0;
}
