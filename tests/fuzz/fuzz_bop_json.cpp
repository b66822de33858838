// The BOP JSON files. This source is compiled once per file (tests/fuzz/CMakeLists.txt), with
// POSE6D_FUZZ_BOP_FILE set to 1 scene_camera, 2 scene_gt, 3 scene_gt_info, 4 models_info,
// 5 test_targets, so that each reader has its own target and corpus.
#include <cmath>

#include "fuzz_support.hpp"
#include "pose6d/io/bop.hpp"

namespace {

[[maybe_unused]] void check_finite(const Eigen::Isometry3d& T) {
  if (!T.matrix().allFinite()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = pose6d::fuzz::as_text(data, size);
  namespace io = pose6d::io;
#if POSE6D_FUZZ_BOP_FILE == 1
  pose6d::fuzz::run("scene_camera.json", [&] {
    for (const auto& [id, scene] : io::read_scene_camera_from_memory(text, "scene_camera.json")) {
      scene.camera.validate();
      if (scene.T_cam_world) check_finite(*scene.T_cam_world);
    }
  });
#elif POSE6D_FUZZ_BOP_FILE == 2
  pose6d::fuzz::run("scene_gt.json", [&] {
    for (const auto& [id, poses] : io::read_scene_gt_from_memory(text, "scene_gt.json")) {
      for (const auto& p : poses) check_finite(p.T_cam_obj);
    }
  });
#elif POSE6D_FUZZ_BOP_FILE == 3
  pose6d::fuzz::run("scene_gt_info.json", [&] {
    for (const auto& [id, infos] : io::read_scene_gt_info_from_memory(text, "scene_gt_info.json")) {
      for (const auto& i : infos) {
        if (!std::isfinite(i.visib_fract)) __builtin_trap();
      }
    }
  });
#elif POSE6D_FUZZ_BOP_FILE == 4
  pose6d::fuzz::run("models_info.json", [&] {
    for (const auto& [id, m] : io::read_models_info_from_memory(text, "models_info.json")) {
      if (!(m.diameter > 0.0) || !std::isfinite(m.diameter) || !m.min.allFinite() || !m.size.allFinite()) {
        __builtin_trap();
      }
      for (const auto& S : m.symmetries_discrete) check_finite(S);
    }
  });
#elif POSE6D_FUZZ_BOP_FILE == 5
  pose6d::fuzz::run("test_targets_bop19.json", [&] { io::read_targets_from_memory(text, "test_targets_bop19.json"); });
#else
#error "POSE6D_FUZZ_BOP_FILE must be 1 to 5"
#endif
  return 0;
}
