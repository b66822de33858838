// The whole locate of one 640x480 frame (the locator's speed target: median <= 2 ms on one core on
// the synthetic frames, <= 3 ms on the real ones), with the per-stage times averaged over the
// iterations as counters. Frames: a synthetic D435 tabletop (one box of [PointNetGrasp]'s sizes, the
// D435 noise model), the analytic demo box on a floor (noise-free), and, when ../shared/data is
// there, mOSD test0 (BM_LocateMosdTest0) and the nine real frames of docs/benchmarks.md: the three RealSense frames of uoc (depth PNG
// and camera_params.json) and the six mOSD Kinect clouds (test43 is unorganised). Each benchmark
// keeps one PlaneLocator and one LocateResult, as a frame loop would (file reading is not timed).
// Run: taskset -c 1 build/bench/bench_locate --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//      (--benchmark_filter=Real for the nine real frames)
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <filesystem>

#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"

namespace {

struct StageSums {
  double deproject = 0, plane = 0, choice = 0, removal = 0, workspace = 0, cluster = 0, pose = 0;
  void add(const pose6d::estimate::LocateTimings& t) {
    deproject += t.deproject_ms, plane += t.plane_ms, choice += t.choice_ms, removal += t.removal_ms;
    workspace += t.workspace_ms, cluster += t.cluster_ms, pose += t.pose_ms;
  }
};

void report(benchmark::State& state, const StageSums& s, const pose6d::estimate::LocateResult& r) {
  const auto avg = benchmark::Counter::kAvgIterations;
  state.counters["deproject_ms"] = benchmark::Counter(s.deproject, avg);
  state.counters["plane_ms"] = benchmark::Counter(s.plane, avg);
  state.counters["choice_ms"] = benchmark::Counter(s.choice, avg);  // the support choice and its refit
  state.counters["removal_ms"] = benchmark::Counter(s.removal, avg);
  state.counters["workspace_ms"] = benchmark::Counter(s.workspace, avg);
  state.counters["cluster_ms"] = benchmark::Counter(s.cluster, avg);
  state.counters["pose_ms"] = benchmark::Counter(s.pose, avg);
  state.counters["objects"] = static_cast<double>(r.objects.size());
}

pose6d::estimate::LocateParams preset(std::int64_t k) {
  return k == 0 ? pose6d::estimate::LocateParams::fast() : k == 2 ? pose6d::estimate::LocateParams::accurate() : pose6d::estimate::LocateParams::standard();
}

// A D435 frame of one cuboid on a table, 0.8-1.2 m away.
const pose6d::synth::SynthFrame& d435_frame() {
  static const pose6d::synth::SynthFrame frame = [] {
    using namespace pose6d::synth;
    const PrimitiveShape shape = sample_primitive(PrimitiveKind::cuboid, 3);
    std::vector<SynthObject> models;
    models.push_back(make_synth_object(pose6d::model::make_object_model(1, "cuboid", primitive_mesh(shape), primitive_symmetries(shape))));
    SynthParams sp;
    sp.tabletop.objects = 1;
    sp.tabletop.distance_min_m = 0.8;
    sp.tabletop.distance_max_m = 1.2;
    sp.sensor.kind = SensorKind::d435;
    sp.render.shade = false;
    sp.seed = 5;
    FrameGenerator generator(models, sp);
    SynthFrame f;
    generator.make(0, 0, f, false);
    return f;
  }();
  return frame;
}

// Arg 0: preset (0 fast, 1 standard, 2 accurate).
void BM_LocateD435Box(benchmark::State& state) {
  const pose6d::synth::SynthFrame& frame = d435_frame();
  pose6d::estimate::PlaneLocator locator(preset(state.range(0)));
  pose6d::estimate::LocateResult r;
  StageSums sums;
  for (auto _ : state) {
    locator.locate(frame.depth, pose6d::CameraIntrinsics{}, frame.T_world_cam, {}, r);
    sums.add(r.timings);
    benchmark::DoNotOptimize(r.objects.data());
  }
  report(state, sums, r);
}
BENCHMARK(BM_LocateD435Box)->Arg(0)->Arg(1)->Arg(2)->ArgName("preset")->Unit(benchmark::kMillisecond);

void BM_LocateDemoBox(benchmark::State& state) {
  const pose6d::synth::BoxSceneParams p;
  const pose6d::synth::BoxScene scene = pose6d::synth::make_box_scene(p);
  pose6d::estimate::LocateParams params;
  if (state.range(0) != 0) params.size_m = Eigen::Vector2f(0.20f, 0.12f);
  pose6d::estimate::PlaneLocator locator(params);
  pose6d::estimate::LocateResult r;
  StageSums sums;
  for (auto _ : state) {
    locator.locate(scene.depth, p.camera, scene.T_world_cam, {}, r);
    sums.add(r.timings);
    benchmark::DoNotOptimize(r.objects.data());
  }
  report(state, sums, r);
}
BENCHMARK(BM_LocateDemoBox)->Arg(0)->Arg(1)->ArgName("with_size")->Unit(benchmark::kMillisecond);

void BM_LocateMosdTest0(benchmark::State& state) {
  const std::string path = pose6d::bench::shared_data("mosd/test/test0.pcd");
  if (!std::filesystem::is_regular_file(path)) {
    state.SkipWithError("../shared/data/mosd/test/test0.pcd not found");
    return;
  }
  const pose6d::PointCloud cloud = pose6d::io::read_pcd(path);
  pose6d::estimate::PlaneLocator locator;
  pose6d::estimate::LocateResult r;
  StageSums sums;
  for (auto _ : state) {
    locator.locate(cloud, std::nullopt, {}, r);
    sums.add(r.timings);
    benchmark::DoNotOptimize(r.objects.data());
  }
  report(state, sums, r);
}
BENCHMARK(BM_LocateMosdTest0)->Unit(benchmark::kMillisecond);

// The nine real frames, by index: 0-2 the uoc RealSense depth frames 000000, 000005, 000007, 3-8
// the mOSD clouds test0, test16, test24, test31, test43, test55 (standard preset, no T_world_cam,
// as `pose6d locate` runs them).
const char* const kRealFrameNames[] = {"uoc/000000", "uoc/000005", "uoc/000007", "mosd/test0",  "mosd/test16",
                                       "mosd/test24", "mosd/test31", "mosd/test43", "mosd/test55"};

void BM_LocateRealFrame(benchmark::State& state) {
  const auto k = static_cast<std::size_t>(state.range(0));
  const std::string name = kRealFrameNames[k];
  state.SetLabel(name);
  const bool uoc = k < 3;
  const std::string path = uoc ? pose6d::bench::shared_data(name + "-depth.png")
                               : pose6d::bench::shared_data("mosd/test/" + name.substr(5) + ".pcd");
  if (!std::filesystem::is_regular_file(path)) {
    state.SkipWithError((path + " not found").c_str());
    return;
  }
  pose6d::estimate::PlaneLocator locator;
  pose6d::estimate::LocateResult r;
  StageSums sums;
  if (uoc) {
    const pose6d::DepthImage depth = pose6d::io::read_depth(path);
    const pose6d::CameraIntrinsics camera = pose6d::io::read_camera_json(pose6d::bench::shared_data("uoc/camera_params.json"));
    for (auto _ : state) {
      locator.locate(depth, camera, std::nullopt, {}, r);
      sums.add(r.timings);
      benchmark::DoNotOptimize(r.objects.data());
    }
  } else {
    const pose6d::PointCloud cloud = pose6d::io::read_pcd(path);
    for (auto _ : state) {
      locator.locate(cloud, std::nullopt, {}, r);
      sums.add(r.timings);
      benchmark::DoNotOptimize(r.objects.data());
    }
  }
  report(state, sums, r);
}
BENCHMARK(BM_LocateRealFrame)->DenseRange(0, 8)->ArgName("frame")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
