// Inference time per object of the learn stage's networks on one thread: the classifier and the three
// pose networks of [PointNetGrasp] sections 3.4-3.5, one object at a time (what a frame's clusters
// cost), at the default shape (256 points, global feature width 256), and all four at narrower shapes
// and in batches (BM_AllFour's args). They run the folded inference form (src/learn/folded_net.hpp).
// The weights are fresh ones:
// the time does not depend on their values. Built only with the learn stage (POSE6D_TORCH).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <cmath>

#include "pose6d/learn/classifier.hpp"
#include "pose6d/learn/pose_regressor.hpp"

using namespace pose6d::learn;

namespace {

ObjectPoints object(int points) {
  ObjectPoints o;
  for (int i = 0; i < points; ++i) {
    const double t = 0.37 * (i + 1), u = 0.11 * i;
    o.xyz.insert(o.xyz.end(), {static_cast<float>(std::cos(t) * std::sin(u)),
                               static_cast<float>(std::sin(t) * std::sin(u)), static_cast<float>(std::cos(u))});
  }
  o.radius_m = 0.05f;
  o.centroid = Eigen::Vector3f(0, 0, 0.8f);
  return o;
}

RegressorConfig regressor(PoseTask task) {
  RegressorConfig c;
  c.task = task;
  return c;
}

void BM_Classify(benchmark::State& state) {
  torch::set_num_threads(1);
  const PointNetClassifier net(ClassifierConfig{});
  const std::vector<ObjectPoints> in{object(256)};
  for (auto _ : state) benchmark::DoNotOptimize(net.classify(in));
}
BENCHMARK(BM_Classify)->Unit(benchmark::kMillisecond);

void BM_PoseNetwork(benchmark::State& state) {
  torch::set_num_threads(1);
  const PointNetRegressor net(regressor(static_cast<PoseTask>(state.range(0))));
  const std::vector<ObjectPoints> in{object(256)};
  for (auto _ : state) benchmark::DoNotOptimize(net.predict(in, {1}));
  state.SetLabel(pose_task_name(static_cast<PoseTask>(state.range(0))));
}
BENCHMARK(BM_PoseNetwork)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// All four for `objects` objects at once (one frame's clusters in one batch): classify, then the
// three pose networks with the labels; args (points N, global feature width g, objects, the
// classifier's per-point width p, the rotation network's, the translation network's, the sign
// network's; 0 for g / 16). The time per object is the "per_object" counter.
void BM_AllFour(benchmark::State& state) {
  torch::set_num_threads(1);
  const int points = static_cast<int>(state.range(0)), width = static_cast<int>(state.range(1));
  const auto count = static_cast<std::size_t>(state.range(2));
  ClassifierConfig cc;
  cc.points = points;
  cc.global_features = width;
  cc.point_features = static_cast<int>(state.range(3));
  const PointNetClassifier classifier(cc);
  const auto pose = [&](PoseTask task) {
    RegressorConfig c = regressor(task);
    c.points = points;
    c.global_features = width;
    c.point_features = static_cast<int>(state.range(task == PoseTask::rotation ? 4 : task == PoseTask::translation ? 5 : 6));
    return PointNetRegressor(c);
  };
  const PointNetRegressor translation = pose(PoseTask::translation), rotation = pose(PoseTask::rotation),
                          sign = pose(PoseTask::sign);
  const std::vector<ObjectPoints> in(count, object(points));
  for (auto _ : state) {
    std::vector<int> labels;
    for (const ClassPrediction& c : classifier.classify(in)) labels.push_back(c.label);
    benchmark::DoNotOptimize(translation.predict(in, labels));
    benchmark::DoNotOptimize(rotation.predict(in, labels));
    benchmark::DoNotOptimize(sign.predict(in, labels));
  }
  state.counters["per_object"] = benchmark::Counter(static_cast<double>(state.iterations() * count),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_AllFour)
    ->Args({256, 256, 1, 0, 0, 0, 0})
    ->Args({256, 256, 8, 0, 0, 0, 0})
    ->Args({128, 256, 1, 0, 0, 0, 0})
    ->Args({256, 128, 1, 0, 0, 0, 0})
    ->Args({128, 128, 1, 0, 0, 0, 0})
    ->Args({128, 128, 8, 0, 0, 0, 0})
    ->Args({128, 128, 1, 16, 0, 0, 0})
    ->Args({128, 128, 1, 32, 0, 0, 0})
    ->Args({128, 128, 1, 64, 0, 0, 0})
    ->Args({128, 128, 1, 32, 32, 0, 0})
    ->Args({128, 128, 1, 32, 24, 0, 0})
    ->Args({128, 128, 1, 16, 32, 0, 0})
    ->Args({128, 128, 1, 32, 24, 0, 16})
    ->Args({128, 128, 1, 32, 24, 16, 16})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
