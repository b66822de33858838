// The search and normal kernels the model-based estimators build on, on one 640x480 frame:
// KdTree build, k-nearest (k = 30) and radius (1 cm) queries for every valid point, and normals by
// PCA on the 30 nearest neighbours (estimate_normals) and from the 5x5 pixel window
// (estimate_normals_organised). bench/compare_normals.py runs BM_NormalsKnn30 beside Open3D's
// estimate_normals(KDTreeSearchParamKNN(30)) on the same points and prints the ratio.
//
// The frame: POSE6D_BENCH_DEPTH (a 16-bit PNG) with POSE6D_BENCH_CAMERA (a camera.json), by default
// the LM-O frame ../shared/data/lmo/test/000002/depth/000003.png; without it, the demo's synthetic
// box scene. POSE6D_BENCH_POINTS_OUT=F.xyz also writes the frame's valid points (metres, one
// "x y z" line each) for the Open3D side of the comparison, and POSE6D_BENCH_NORMALS_OUT=F.txt their
// estimate_normals (k = 30) normals, one "nx ny nz" line per point, to compare the answers.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/geometry/kdtree.hpp"
#include "pose6d/geometry/normals.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/synth/box_scene.hpp"

namespace {

using pose6d::PointCloud;
using pose6d::geometry::KdTree;

struct Frame {
  PointCloud organised;  // one point per pixel
  PointCloud points;     // the valid ones, packed (what the k-d tree and Open3D see)
};

const Frame& frame() {
  static const Frame f = [] {
    const char* depth_env = std::getenv("POSE6D_BENCH_DEPTH");
    const char* camera_env = std::getenv("POSE6D_BENCH_CAMERA");
    const std::string depth = depth_env ? depth_env : pose6d::bench::shared_data("lmo/test/000002/depth/000003.png");
    const std::string camera = camera_env ? camera_env : pose6d::bench::shared_data("lmo/camera.json");
    Frame out;
    pose6d::DepthImage image;
    pose6d::CameraIntrinsics intrinsics;
    if (std::filesystem::is_regular_file(depth) && std::filesystem::is_regular_file(camera)) {
      image = pose6d::io::read_depth(depth);
      intrinsics = pose6d::io::read_camera_json(camera);
    } else {
      image = pose6d::synth::make_box_scene().depth;
    }
    pose6d::geometry::depth_to_cloud(image, intrinsics, {}, out.organised);
    pose6d::geometry::depth_to_points(image, intrinsics, {}, out.points);
    if (const char* path = std::getenv("POSE6D_BENCH_POINTS_OUT")) {
      if (std::FILE* file = std::fopen(path, "w")) {
        for (std::size_t i = 0; i < out.points.size(); ++i) {
          std::fprintf(file, "%.9g %.9g %.9g\n", out.points.x[i], out.points.y[i], out.points.z[i]);
        }
        std::fclose(file);
      }
    }
    if (const char* path = std::getenv("POSE6D_BENCH_NORMALS_OUT")) {
      PointCloud with_normals = out.points;
      pose6d::geometry::estimate_normals(with_normals);
      if (std::FILE* file = std::fopen(path, "w")) {
        for (std::size_t i = 0; i < with_normals.size(); ++i) {
          std::fprintf(file, "%.9g %.9g %.9g\n", with_normals.nx[i], with_normals.ny[i], with_normals.nz[i]);
        }
        std::fclose(file);
      }
    }
    return out;
  }();
  return f;
}

void BM_KdTreeBuild(benchmark::State& state) {
  const PointCloud& points = frame().points;
  for (auto _ : state) {
    const KdTree tree(points);
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_KdTreeBuild)->Unit(benchmark::kMillisecond);

// k nearest neighbours of every point (the query set of normal estimation).
void BM_KnnAllPoints(benchmark::State& state) {
  const PointCloud& points = frame().points;
  const KdTree tree(points);
  const auto k = static_cast<std::size_t>(state.range(0));
  std::vector<KdTree::Neighbour> out;
  for (auto _ : state) {
    for (std::size_t i = 0; i < points.size(); ++i) {
      tree.knn(Eigen::Vector3f(points.x[i], points.y[i], points.z[i]), k, out);
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_KnnAllPoints)->Arg(30)->Unit(benchmark::kMillisecond);

// Everything within 1 cm of every point.
void BM_RadiusAllPoints(benchmark::State& state) {
  const PointCloud& points = frame().points;
  const KdTree tree(points);
  std::vector<KdTree::Neighbour> out;
  std::size_t found = 0;
  for (auto _ : state) {
    found = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      tree.within(Eigen::Vector3f(points.x[i], points.y[i], points.z[i]), 0.01f, 0, out);
      found += out.size();
    }
  }
  state.counters["mean_found"] = static_cast<double>(found) / static_cast<double>(points.size());
}
BENCHMARK(BM_RadiusAllPoints)->Unit(benchmark::kMillisecond);

// PCA normals from the 30 nearest neighbours, tree build included (what Open3D's estimate_normals
// does on a cloud without a tree).
void BM_NormalsKnn30(benchmark::State& state) {
  PointCloud points = frame().points;
  pose6d::geometry::NormalParams params;
  params.k = 30;
  for (auto _ : state) {
    pose6d::geometry::estimate_normals(points, params);
    benchmark::DoNotOptimize(points.nx.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_NormalsKnn30)->Unit(benchmark::kMillisecond);

// PCA normals from the 5x5 pixel window of the organised frame (no tree).
void BM_NormalsOrganised5x5(benchmark::State& state) {
  PointCloud cloud = frame().organised;
  for (auto _ : state) {
    pose6d::geometry::estimate_normals_organised(cloud);
    benchmark::DoNotOptimize(cloud.nx.data());
  }
  state.counters["points"] = static_cast<double>(cloud.count_valid());
}
BENCHMARK(BM_NormalsOrganised5x5)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
