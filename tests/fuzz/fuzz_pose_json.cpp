// Rigid-transform JSON ({"R", "t"} or {"matrix"}).
#include "fuzz_support.hpp"
#include "pose6d/io/pose_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pose6d::fuzz::run("pose.json", [&] {
    const Eigen::Isometry3d T = pose6d::io::read_pose_json_from_memory(pose6d::fuzz::as_text(data, size), "pose.json");
    if (!T.matrix().allFinite()) __builtin_trap();
  });
  return 0;
}
