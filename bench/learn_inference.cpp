// Inference time per object of the learn stage's networks on one thread: the classifier and the three
// pose networks of [PointNetGrasp] sections 3.4-3.5, one object at a time (what a frame's clusters
// cost), at the default shape (256 points, global feature width 256). The weights are fresh ones:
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

// All four for one object: classify, then the three pose networks with its label.
void BM_AllFour(benchmark::State& state) {
  torch::set_num_threads(1);
  const PointNetClassifier classifier(ClassifierConfig{});
  const PointNetRegressor translation(regressor(PoseTask::translation)), rotation(regressor(PoseTask::rotation)),
      sign(regressor(PoseTask::sign));
  const std::vector<ObjectPoints> in{object(256)};
  for (auto _ : state) {
    const std::vector<int> label{classifier.classify(in).front().label};
    benchmark::DoNotOptimize(translation.predict(in, label));
    benchmark::DoNotOptimize(rotation.predict(in, label));
    benchmark::DoNotOptimize(sign.predict(in, label));
  }
}
BENCHMARK(BM_AllFour)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
