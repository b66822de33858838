// The refine stage's kernels on one core: point-to-plane ICP (refine/icp.hpp) per object per frame,
// projective and KD-tree, and RANSAC on 3D-3D correspondences (refine/ransac.hpp), standard and
// preemptive.
//
// ICP frames: each asymmetric LM-O object (1, 5, 6, 8, 9, 12) at one random view about 0.9 m from
// the Kinect, rendered in front of a wall and measured by the Kinect model (bench/refine_scenes.hpp);
// 16 starts 1 cm and 5 degrees off the true pose (a tracking step), cycled. The KD-tree is built
// once per frame, outside the time (BM_KdTreeBuildFrame times it). Default IcpParams.
// RANSAC: 1000 correspondences on the driller's surface samples, 1.5 mm noise, the given share of
// them wrong (paired with another point of the object or with clutter), default RansacParams.
//
// Usage: build/bench/bench_refine [--benchmark_filter=Icp] (run on an idle core: taskset -c 1)
#include <benchmark/benchmark.h>

#include <map>
#include <random>
#include <vector>

#include "bench_data.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/refine/ransac.hpp"
#include "refine_scenes.hpp"

namespace {

using namespace pose6d;

const model::ModelDatabase& models() {
  static const model::ModelDatabase db = model::load_bop_models(bench::shared_data("lmo"));
  return db;
}

struct IcpFrame {
  const model::ObjectModel* model = nullptr;
  PointCloud organised;
  PointCloud packed;
  std::vector<Eigen::Isometry3d> starts;
};

const IcpFrame& icp_frame(int obj_id) {
  static std::map<int, IcpFrame> frames;
  auto it = frames.find(obj_id);
  if (it != frames.end()) return it->second;
  IcpFrame f;
  f.model = &models().at(obj_id);
  std::mt19937_64 rng(1000 + obj_id);
  const Eigen::Isometry3d T_gt = bench::random_view(rng);
  synth::Renderer renderer;
  const CameraIntrinsics camera = bench::lmo_camera();
  const DepthImage depth = bench::render_kinect(*f.model, T_gt, rng(), renderer);
  f.organised = geometry::depth_to_cloud(depth, camera);
  geometry::depth_to_points(depth, camera, {}, f.packed);
  for (int k = 0; k < 16; ++k) f.starts.push_back(bench::perturbed(T_gt, 5.0 * M_PI / 180.0, 0.01, rng));
  return frames.emplace(obj_id, std::move(f)).first->second;
}

void BM_IcpProjective(benchmark::State& state) {
  const IcpFrame& f = icp_frame(static_cast<int>(state.range(0)));
  const CameraIntrinsics camera = bench::lmo_camera();
  std::size_t k = 0;
  int iterations = 0;
  for (auto _ : state) {
    const refine::IcpResult r = refine::icp_projective(f.model->surface, f.organised, camera, f.starts[k++ % 16]);
    iterations += r.iterations;
    benchmark::DoNotOptimize(r.T);
  }
  state.counters["gn_steps"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_IcpProjective)->Arg(1)->Arg(5)->Arg(6)->Arg(8)->Arg(9)->Arg(12)->Unit(benchmark::kMillisecond);

void BM_IcpKdTree(benchmark::State& state) {
  const IcpFrame& f = icp_frame(static_cast<int>(state.range(0)));
  const geometry::KdTree tree(f.packed);
  std::size_t k = 0;
  for (auto _ : state) {
    const refine::IcpResult r = refine::icp_kdtree(f.model->surface, f.packed, tree, f.starts[k++ % 16]);
    benchmark::DoNotOptimize(r.T);
  }
}
BENCHMARK(BM_IcpKdTree)->Arg(1)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);

void BM_KdTreeBuildFrame(benchmark::State& state) {
  const IcpFrame& f = icp_frame(8);
  for (auto _ : state) {
    const geometry::KdTree tree(f.packed);
    benchmark::DoNotOptimize(tree.size());
  }
}
BENCHMARK(BM_KdTreeBuildFrame)->Unit(benchmark::kMillisecond);

struct Matches {
  std::vector<Eigen::Vector3d> source, target;
};

Matches matches(int outlier_percent) {
  const model::ObjectModel& m = models().at(8);
  std::mt19937_64 rng(static_cast<std::uint64_t>(outlier_percent));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = bench::random_rotation(rng);
  T.translation() = Eigen::Vector3d(-0.1, 0.05, 0.85);
  std::uniform_int_distribution<std::size_t> pick(0, m.surface.size() - 1);
  std::uniform_int_distribution<int> percent(0, 99);
  std::uniform_real_distribution<double> cube(-0.25, 0.25);
  std::normal_distribution<double> noise(0.0, 0.0015);
  auto at = [&](std::size_t i) { return Eigen::Vector3d(m.surface.x[i], m.surface.y[i], m.surface.z[i]); };
  Matches out;
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d s = at(pick(rng));
    Eigen::Vector3d d = T * s;
    if (percent(rng) < outlier_percent) {
      d = k % 3 == 0 ? T.translation() + Eigen::Vector3d(cube(rng), cube(rng), cube(rng)) : T * at(pick(rng));
    }
    out.source.push_back(s);
    out.target.push_back(d + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

void run_ransac(benchmark::State& state, refine::RansacMethod method) {
  const Matches c = matches(static_cast<int>(state.range(0)));
  refine::RansacParams p;
  p.method = method;
  int drawn = 0;
  for (auto _ : state) {
    const refine::RansacResult r = refine::ransac_rigid(c.source, c.target, p);
    drawn += r.samples_drawn;
    benchmark::DoNotOptimize(r.T);
  }
  state.counters["draws"] = benchmark::Counter(drawn, benchmark::Counter::kAvgIterations);
}
void BM_RansacStandard(benchmark::State& state) { run_ransac(state, refine::RansacMethod::standard); }
void BM_RansacPreemptive(benchmark::State& state) { run_ransac(state, refine::RansacMethod::preemptive); }
BENCHMARK(BM_RansacStandard)->Arg(50)->Arg(70)->Arg(90)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RansacPreemptive)->Arg(50)->Arg(70)->Arg(90)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
