// PLY reader, ascii and binary (both byte orders), as a mesh (vertices and faces) and as a cloud.
#include "fuzz_support.hpp"
#include "pose6d/io/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = pose6d::fuzz::as_text(data, size);
  pose6d::fuzz::run("fuzz.ply", [&] {
    const pose6d::TriangleMesh mesh = pose6d::io::read_ply_mesh_from_memory(bytes, "fuzz.ply", 0.001);
    const std::size_t n = mesh.vertices.size();
    if ((!mesh.normals.empty() && mesh.normals.size() != n) || (!mesh.colors.empty() && mesh.colors.size() != n)) {
      __builtin_trap();
    }
    for (const auto& face : mesh.faces) {
      for (const std::uint32_t v : face) {
        if (v >= n) __builtin_trap();  // the reader promises indices in range
      }
    }
  });
  pose6d::fuzz::run("fuzz.ply", [&] { pose6d::io::read_ply_cloud_from_memory(bytes, "fuzz.ply"); });
  return 0;
}
