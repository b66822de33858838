// BOP results CSV (scene_id,im_id,obj_id,score,R,t,time).
#include <cmath>

#include "fuzz_support.hpp"
#include "pose6d/io/bop.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pose6d::fuzz::run("results.csv", [&] {
    for (const auto& r : pose6d::io::read_results_csv_from_memory(pose6d::fuzz::as_text(data, size), "results.csv")) {
      // The reader refuses non-finite values.
      if (!std::isfinite(r.score) || !r.R.allFinite() || !r.t_mm.allFinite() || !std::isfinite(r.time_s)) {
        __builtin_trap();
      }
    }
  });
  return 0;
}
