// Camera intrinsics JSON (BOP camera.json or one scene_camera.json entry).
#include "fuzz_support.hpp"
#include "pose6d/io/camera_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pose6d::fuzz::run("camera.json", [&] {
    const pose6d::CameraIntrinsics c =
        pose6d::io::read_camera_json_from_memory(pose6d::fuzz::as_text(data, size), "camera.json");
    c.validate();  // what the reader returns must be valid (it would throw InvalidArgument otherwise)
  });
  return 0;
}
