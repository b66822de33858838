// Deprojecting a 640x480 depth frame into a point cloud (issue: foundation, bench target: at least
// 3x Open3D's PointCloud.create_from_depth_image on the same frame; bench/compare_deproject.py
// runs both and prints the ratio).
//
// The frame: POSE6D_BENCH_DEPTH (a 16-bit PNG) with POSE6D_BENCH_CAMERA (a camera.json), by default
// the LM-O frame ../shared/data/lmo/test/000002/depth/000003.png; without it, the demo's synthetic
// box scene.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>

#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/geometry/voxel_grid.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/synth/box_scene.hpp"

namespace {

struct Frame {
  pose6d::DepthImage depth;
  pose6d::CameraIntrinsics camera;
};

const Frame& frame() {
  static const Frame f = [] {
    const char* depth_env = std::getenv("POSE6D_BENCH_DEPTH");
    const char* camera_env = std::getenv("POSE6D_BENCH_CAMERA");
    const std::string depth = depth_env ? depth_env : pose6d::bench::shared_data("lmo/test/000002/depth/000003.png");
    const std::string camera = camera_env ? camera_env : pose6d::bench::shared_data("lmo/camera.json");
    if (std::filesystem::is_regular_file(depth) && std::filesystem::is_regular_file(camera)) {
      return Frame{pose6d::io::read_depth(depth), pose6d::io::read_camera_json(camera)};
    }
    const pose6d::synth::BoxScene scene = pose6d::synth::make_box_scene();
    return Frame{scene.depth, pose6d::CameraIntrinsics::realsense_d435()};
  }();
  return f;
}

// The organised cloud: one point per pixel, NaN where there is no depth, into a reused cloud as a
// frame loop does.
void BM_DepthToCloud(benchmark::State& state) {
  const Frame& f = frame();
  pose6d::PointCloud cloud;
  for (auto _ : state) {
    pose6d::geometry::depth_to_cloud(f.depth, f.camera, {}, cloud);
    benchmark::DoNotOptimize(cloud.z.data());
  }
  state.counters["pixels"] = static_cast<double>(f.depth.data.size());
}
BENCHMARK(BM_DepthToCloud)->Unit(benchmark::kMicrosecond);

// The same with a fresh cloud every frame (allocation and first-touch page faults included).
void BM_DepthToCloudFreshAllocation(benchmark::State& state) {
  const Frame& f = frame();
  for (auto _ : state) {
    pose6d::PointCloud cloud = pose6d::geometry::depth_to_cloud(f.depth, f.camera);
    benchmark::DoNotOptimize(cloud.z.data());
  }
  state.counters["pixels"] = static_cast<double>(f.depth.data.size());
}
BENCHMARK(BM_DepthToCloudFreshAllocation)->Unit(benchmark::kMicrosecond);

// What Open3D returns: only the valid points, packed, in one pass.
void BM_DepthToPoints(benchmark::State& state) {
  const Frame& f = frame();
  pose6d::PointCloud dense;
  for (auto _ : state) {
    pose6d::geometry::depth_to_points(f.depth, f.camera, {}, dense);
    benchmark::DoNotOptimize(dense.z.data());
  }
  state.counters["valid"] = static_cast<double>(dense.size());
}
BENCHMARK(BM_DepthToPoints)->Unit(benchmark::kMicrosecond);

void BM_VoxelDownsample1cm(benchmark::State& state) {
  const Frame& f = frame();
  const pose6d::PointCloud cloud = pose6d::geometry::depth_to_cloud(f.depth, f.camera);
  std::size_t out = 0;
  for (auto _ : state) {
    const pose6d::PointCloud down = pose6d::geometry::voxel_downsample(cloud, 0.01);
    out = down.size();
    benchmark::DoNotOptimize(down.x.data());
  }
  state.counters["voxels"] = static_cast<double>(out);
}
BENCHMARK(BM_VoxelDownsample1cm)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
