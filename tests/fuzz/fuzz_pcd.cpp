// PCD reader: ascii, binary and binary_compressed (with its LZF decoder) all start from the header,
// so one target covers the three encodings; the seed corpus holds files of each.
#include "fuzz_support.hpp"
#include "pose6d/io/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pose6d::fuzz::run("fuzz.pcd", [&] {
    const pose6d::PointCloud cloud = pose6d::io::read_pcd_from_memory(pose6d::fuzz::as_text(data, size), "fuzz.pcd");
    // What the reader returns must be consistent: every field has one value per point.
    const std::size_t n = cloud.x.size();
    if (cloud.y.size() != n || cloud.z.size() != n || std::size_t{cloud.width} * cloud.height != n ||
        (!cloud.rgba.empty() && cloud.rgba.size() != n) || (!cloud.label.empty() && cloud.label.size() != n) ||
        (!cloud.nx.empty() && (cloud.nx.size() != n || cloud.ny.size() != n || cloud.nz.size() != n))) {
      __builtin_trap();
    }
  });
  return 0;
}
