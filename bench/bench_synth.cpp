// Synthetic tabletop frames per second, one core, 640x480 (the synth stage's target: >= 100 frames/s with
// five LM-O-size objects, noise on). A frame is what FrameGenerator::make does for one image: a new
// camera pose (the arrangement is fixed per scene), rendering of the five objects and the table,
// the sensor model; optionally the BOP ground-truth info and masks (each object rendered alone
// again), and without the file writing (PNG encoding; `pose6d synth` prints its share).
//
// Objects: the real LM-O models 1, 5, 6, 8, 9 (ape, can, cat, driller, duck: 5.8k-22.8k vertices,
// 11.7k-45.7k faces, 130k faces in all) from $POSE6D_SHARED_DATA (default ../shared/data beside the
// checkout), resting on the table in their stable poses; [PointNetGrasp]'s seven primitives for comparison.
// Run: build/bench/bench_synth --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "pose6d/io/ply.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/sensor.hpp"

using namespace pose6d;
using namespace pose6d::synth;

namespace {

using pose6d::bench::shared_data;

const std::vector<SynthObject>* lmo_models() {
  static const std::vector<SynthObject>* models = []() -> const std::vector<SynthObject>* {
    try {
      auto* m = new std::vector<SynthObject>();
      for (int id : {1, 5, 6, 8, 9}) {
        char name[64];
        std::snprintf(name, sizeof name, "lmo/models/obj_%06d.ply", id);
        m->push_back(make_synth_object(model::make_object_model(id, name, io::read_ply_mesh(shared_data(name), 0.001))));
      }
      return m;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_synth: LM-O models not available: %s\n", e.what());
      return nullptr;
    }
  }();
  return models;
}

const std::vector<SynthObject>& primitive_models() {
  static const std::vector<SynthObject> models = make_primitive_objects(1);
  return models;
}

SensorKind sensor_of(std::int64_t arg) {
  return arg == 0 ? SensorKind::none : arg == 1 ? SensorKind::d435 : SensorKind::kinect;
}

void run_frames(benchmark::State& state, const std::vector<SynthObject>& models, bool gt_info, bool normals = false) {
  SynthParams params;
  params.render.shade = state.range(0) != 0;
  params.render.normals = normals;
  params.sensor.kind = sensor_of(state.range(1));
  params.tabletop.objects = 5;
  params.seed = 7;
  FrameGenerator generator(models, params);
  SynthFrame frame;
  generator.make(0, 0, frame, gt_info);  // the layout of scene 0 and the first buffers
  int im = 1;
  for (auto _ : state) {
    generator.make(0, im++, frame, gt_info);
    benchmark::DoNotOptimize(frame.depth.data.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  const SynthTimings& t = generator.timings();
  const double n = static_cast<double>(state.iterations()) + 1.0;
  state.counters["render_ms"] = t.render_ms / n;
  state.counters["sensor_ms"] = t.sensor_ms / n;
  if (gt_info) state.counters["gt_info_ms"] = t.gt_info_ms / n;
}

// Args: shade (0/1), sensor (0 none, 1 d435, 2 kinect).
void BM_TabletopLmo(benchmark::State& state) {
  const auto* models = lmo_models();
  if (models == nullptr) {
    state.SkipWithError("LM-O models not found (set POSE6D_SHARED_DATA)");
    return;
  }
  run_frames(state, *models, false);
}
BENCHMARK(BM_TabletopLmo)
    ->ArgNames({"shade", "sensor"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

// The RGB-D frame with the renderer's optional normal image as well (what a sensor model with
// grazing-angle effects would need).
void BM_TabletopLmoWithNormals(benchmark::State& state) {
  const auto* models = lmo_models();
  if (models == nullptr) {
    state.SkipWithError("LM-O models not found (set POSE6D_SHARED_DATA)");
    return;
  }
  run_frames(state, *models, false, true);
}
BENCHMARK(BM_TabletopLmoWithNormals)->ArgNames({"shade", "sensor"})->Args({1, 1})->Unit(benchmark::kMillisecond);

void BM_TabletopLmoWithGtInfo(benchmark::State& state) {
  const auto* models = lmo_models();
  if (models == nullptr) {
    state.SkipWithError("LM-O models not found (set POSE6D_SHARED_DATA)");
    return;
  }
  run_frames(state, *models, true);
}
BENCHMARK(BM_TabletopLmoWithGtInfo)->ArgNames({"shade", "sensor"})->Args({1, 1})->Unit(benchmark::kMillisecond);

void BM_TabletopPrimitives(benchmark::State& state) { run_frames(state, primitive_models(), false); }
BENCHMARK(BM_TabletopPrimitives)->ArgNames({"shade", "sensor"})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMillisecond);

// The sensor model alone on one rendered tabletop frame of the LM-O objects.
void BM_Sensor(benchmark::State& state) {
  const auto* models = lmo_models();
  if (models == nullptr) {
    state.SkipWithError("LM-O models not found (set POSE6D_SHARED_DATA)");
    return;
  }
  SynthParams params;
  params.render.shade = false;
  FrameGenerator generator(*models, params);
  SynthFrame frame;
  generator.make(0, 0, frame, false);
  SensorParams sensor;
  sensor.kind = sensor_of(state.range(0));
  SensorSimulator simulator(sensor);
  DepthImage out;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    simulator.simulate(frame.render.depth, params.camera, seed++, out);
    benchmark::DoNotOptimize(out.data.data());
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sensor)->ArgName("sensor")->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
