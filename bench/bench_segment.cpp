// The preprocessing chain (segment stage) on 640x480 organised frames, stage by stage:
// z-clip, RANSAC plane on a subset, plane removal, radius filter, DBSCAN, surface-break split,
// occlusion merge, and the whole chain (standard and fast presets), at full and half resolution.
//
// Frames (argument 0..2): 0 = the synthetic floor + box frame of the demo (make_box_scene, D435
// intrinsics), 1 = mOSD test0 (two boxes on a table, Kinect), 2 = mOSD test55 (15 objects).
// mOSD frames come from ../shared/data; without it their benchmarks report an error and skip.
// Run single-threaded (each stage's threads = 1); report CPU time, repeat, compare medians:
//   build-seg/bench/bench_segment --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <filesystem>
#include <string>
#include <vector>

#include "pose6d/geometry/decimation.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "pose6d/segment/sampling.hpp"
#include "pose6d/synth/box_scene.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::geometry;
using namespace pose6d::segment;

struct Frame {
  std::string name;
  PointCloud cloud;
  // Each stage's input, from one run of the standard chain.
  PreprocessResult chain;
  bool ok = false;
};

Frame make_frame(int which, int step) {
  Frame f;
  PointCloud full;
  if (which == 0) {
    const synth::BoxScene scene = synth::make_box_scene();
    full = depth_to_cloud(scene.depth, CameraIntrinsics::realsense_d435());
    f.name = "synthetic box";
  } else {
    const std::string name = which == 1 ? "test0" : "test55";
    const std::string path = pose6d::bench::shared_data("mosd/test/" + std::string(name) + ".pcd");
    if (!std::filesystem::is_regular_file(path)) return f;
    full = io::read_pcd(path);
    f.name = "mOSD " + name;
  }
  if (step > 1) {
    decimate_organised(full, step, f.cloud);
    f.name += " 1/" + std::to_string(step);
  } else {
    f.cloud = std::move(full);
  }
  preprocess(f.cloud, PreprocessParams{}, f.chain);
  f.ok = f.chain.ok();
  return f;
}

const Frame& frame(int which, int step) {
  static std::vector<Frame> frames = [] {
    std::vector<Frame> v;
    for (int s : {1, 2})
      for (int w = 0; w < 3; ++w) v.push_back(make_frame(w, s));
    return v;
  }();
  return frames[static_cast<std::size_t>((step == 2 ? 3 : 0) + which)];
}

bool usable(benchmark::State& state, const Frame& f) {
  if (!f.ok) {
    state.SkipWithError("frame not available (../shared/data missing?) or the chain found nothing");
    return false;
  }
  state.SetLabel(f.name);
  return true;
}

void BM_Clip(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  ZClipResult out;
  for (auto _ : state) {
    clip_z(f.cloud, ZClipParams{}, out);
    benchmark::DoNotOptimize(out.indices.data());
  }
  state.counters["points"] = static_cast<double>(out.indices.size());
}

void BM_FitPlane(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  PlaneFitResult r;
  for (auto _ : state) {
    r = fit_plane(f.cloud, f.chain.clip.indices, PlaneFitParams{});
    benchmark::DoNotOptimize(r.plane.d);
  }
  state.counters["iterations"] = r.iterations;
  state.counters["refit_inliers"] = static_cast<double>(r.refit_inliers);
}

// The fast preset's plane: 500-point subset, refit on 20000 points.
void BM_FitPlaneFast(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  const PlaneFitParams p = PreprocessParams::fast().plane;
  PlaneFitResult r;
  for (auto _ : state) {
    r = fit_plane(f.cloud, f.chain.clip.indices, p);
    benchmark::DoNotOptimize(r.plane.d);
  }
  state.counters["iterations"] = r.iterations;
}

void BM_RemovePlane(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  PlaneRemovalResult out;
  for (auto _ : state) {
    remove_plane(f.cloud, f.chain.clip.indices, f.chain.plane.plane, PlaneRemovalParams{}, out);
    benchmark::DoNotOptimize(out.rest.data());
  }
  state.counters["rest"] = static_cast<double>(out.rest.size());
}

void BM_RadiusFilter(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  RadiusFilterResult out;
  for (auto _ : state) {
    radius_filter(f.cloud, f.chain.removal.rest, RadiusFilterParams{}, out);
    benchmark::DoNotOptimize(out.kept.data());
  }
  state.counters["points"] = static_cast<double>(f.chain.removal.rest.size());
}

void BM_Dbscan(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  Clusters out;
  for (auto _ : state) {
    dbscan(f.cloud, f.chain.filter.kept, DbscanParams{}, out);
    benchmark::DoNotOptimize(out.clusters.data());
  }
  state.counters["points"] = static_cast<double>(f.chain.filter.kept.size());
  state.counters["clusters"] = static_cast<double>(out.size());
}

// The fast preset's DBSCAN: the 3 x 3 window, min_points 5.
void BM_DbscanFast(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  const DbscanParams p = PreprocessParams::fast().dbscan;
  Clusters out;
  for (auto _ : state) {
    dbscan(f.cloud, f.chain.removal.rest, p, out);
    benchmark::DoNotOptimize(out.clusters.data());
  }
  state.counters["points"] = static_cast<double>(f.chain.removal.rest.size());
}

void BM_SurfaceBreaks(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  Clusters out;
  for (auto _ : state) {
    split_surface_breaks(f.cloud, f.chain.dbscan, SurfaceBreakParams{}, out);
    benchmark::DoNotOptimize(out.clusters.data());
  }
  state.counters["pieces"] = static_cast<double>(out.size());
}

void BM_OcclusionMerge(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  Clusters out;
  for (auto _ : state) {
    merge_occluded_parts(f.cloud, f.chain.pieces, OcclusionMergeParams{}, out);
    benchmark::DoNotOptimize(out.clusters.data());
  }
  state.counters["objects"] = static_cast<double>(out.size());
}

// The whole chain into a reused result, as a frame loop runs it.
void BM_Preprocess(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  if (!usable(state, f)) return;
  const PreprocessParams p = state.range(2) == 0 ? PreprocessParams::standard() : PreprocessParams::fast();
  PreprocessResult out;
  for (auto _ : state) {
    preprocess(f.cloud, p, out);
    benchmark::DoNotOptimize(out.objects.clusters.data());
  }
  state.counters["objects"] = static_cast<double>(out.objects.size());
  state.counters["clip_ms"] = out.times.clip_ms;
  state.counters["plane_ms"] = out.times.plane_ms;
  state.counters["removal_ms"] = out.times.removal_ms;
  state.counters["filter_ms"] = out.times.filter_ms;
  state.counters["dbscan_ms"] = out.times.dbscan_ms;
  state.counters["breaks_ms"] = out.times.breaks_ms;
  state.counters["occlusion_ms"] = out.times.occlusion_ms;
}

void BM_FarthestPoint1024(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)), 1);
  if (!usable(state, f)) return;
  const Indices& object = f.chain.objects.clusters.front();
  FarthestPointResult out;
  for (auto _ : state) {
    farthest_point_sampling(f.cloud, object, FarthestPointParams{}, out);
    benchmark::DoNotOptimize(out.indices.data());
  }
  state.counters["object_points"] = static_cast<double>(object.size());
}

void frames_args(benchmark::internal::Benchmark* b) {
  for (int step : {1, 2})
    for (int w = 0; w < 3; ++w) b->Args({w, step});
}
void preprocess_args(benchmark::internal::Benchmark* b) {
  for (int step : {1, 2})
    for (int w = 0; w < 3; ++w)
      for (int preset : {0, 1}) b->Args({w, step, preset});
}

}  // namespace

BENCHMARK(BM_Clip)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FitPlane)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FitPlaneFast)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RemovePlane)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RadiusFilter)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Dbscan)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DbscanFast)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SurfaceBreaks)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OcclusionMerge)->Apply(frames_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Preprocess)->Apply(preprocess_args)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FarthestPoint1024)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
