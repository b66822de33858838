// The whole locate of one 640x480 frame (issue 4 target: median <= 2 ms on one core), per stage
// as counters. Frames: the demo's box on a floor (noise-free) and, when ../shared/data is there,
// the mOSD tabletop scene test0 (a real Kinect cloud, organised).
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <filesystem>

#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/synth/box_scene.hpp"

namespace {

void report(benchmark::State& state, const pose6d::LocateResult& r) {
  state.counters["plane_ms"] = r.timings.plane_ms;
  state.counters["removal_ms"] = r.timings.removal_ms;
  state.counters["cluster_ms"] = r.timings.cluster_ms;
  state.counters["pose_ms"] = r.timings.pose_ms;
  state.counters["objects"] = static_cast<double>(r.objects.size());
}

void BM_LocateDemoBox(benchmark::State& state) {
  const pose6d::synth::BoxSceneParams p;
  const pose6d::synth::BoxScene scene = pose6d::synth::make_box_scene(p);
  pose6d::LocateParams params;
  if (state.range(0) != 0) params.size_m = Eigen::Vector2f(0.20f, 0.12f);
  pose6d::PlaneLocator locator(params);
  pose6d::LocateResult r;
  for (auto _ : state) {
    locator.locate(scene.depth, p.camera, scene.T_world_cam, {}, r);
    benchmark::DoNotOptimize(r.objects.data());
  }
  report(state, r);
}
BENCHMARK(BM_LocateDemoBox)->Arg(0)->Arg(1)->ArgName("with_size")->Unit(benchmark::kMillisecond);

void BM_LocateMosdTest0(benchmark::State& state) {
  const std::string path = pose6d::bench::shared_data("mosd/test/test0.pcd");
  if (!std::filesystem::is_regular_file(path)) {
    state.SkipWithError("../shared/data/mosd/test/test0.pcd not found");
    return;
  }
  const pose6d::PointCloud cloud = pose6d::io::read_pcd(path);
  pose6d::PlaneLocator locator;
  pose6d::LocateResult r;
  for (auto _ : state) {
    locator.locate(cloud, std::nullopt, {}, r);
    benchmark::DoNotOptimize(r.objects.data());
  }
  report(state, r);
}
BENCHMARK(BM_LocateMosdTest0)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
