// Writing one 640x480 8-bit mask PNG, the file `pose6d synth` writes twice per object and image
// (mask/ and mask_visib/). The mask: a disc of 90 px radius and a 120 x 60 px block beside it, the
// size of an object at 0.8 m, the rest 0, as the BOP writer's masks are.
// Run: build/bench/bench_mask_png --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

#include "pose6d/core/image.hpp"
#include "pose6d/io/image_io.hpp"

namespace {

pose6d::Image<std::uint8_t> object_mask() {
  pose6d::Image<std::uint8_t> mask(640, 480, 1, 0);
  for (int v = 0; v < mask.height; ++v) {
    for (int u = 0; u < mask.width; ++u) {
      const bool disc = std::hypot(u - 300.0, v - 220.0) < 90.0;
      const bool block = u >= 380 && u < 500 && v >= 250 && v < 310;
      mask.at(u, v) = disc || block ? 255 : 0;
    }
  }
  return mask;
}

void BM_WriteMaskPng640x480(benchmark::State& state) {
  const pose6d::Image<std::uint8_t> mask = object_mask();
  const std::string path = (std::filesystem::temp_directory_path() / "pose6d_bench_mask.png").string();
  for (auto _ : state) pose6d::io::write_mask_png(path, mask);
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteMaskPng640x480)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
