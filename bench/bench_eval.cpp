// Scoring the MegaPose LM-O results file (1645 rows, thodan/bop_toolkit's unit-test data in
// ../shared/data/bop_results_lmo) on one core:
// - BM_ScoreMegaPose: MSSD + MSPD (BOP19 recalls at all thresholds) + ADD(-S) (accuracy and curve)
//   + 5 cm / 5 deg, the dataset already loaded: the "under 1 s" figure;
// - BM_ScoreMegaPoseWithAddsAuc: the same plus ADD-S of every object for its AUC;
// - BM_LoadLmoAndResults: reading the dataset (models_eval, ground truth) and the CSV;
// - BM_AddsSymmetricObjects/point_tree vs /kdtree_nanoflann: the ADD-S of the 216 evaluated estimates
//   of the symmetric objects (eggbox, glue), with the models' geometry::ExactPointTree and with
//   pose6d::geometry::KdTree (nanoflann, float) plus the radius search that makes its answer exact.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pose6d/evaluate/bop_evaluation.hpp"
#include "pose6d/geometry/kdtree.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::geometry;
using namespace pose6d::evaluate;

const std::string kData = pose6d::bench::shared_data("");
const std::string kMegaPose =
    kData + "bop_results_lmo/cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv";

bool have_data(benchmark::State& state) {
  if (std::filesystem::exists(kMegaPose)) return true;
  state.SkipWithError(("../shared/data not found: " + kMegaPose).c_str());
  return false;
}

const EvaluationData& lmo(bool adds_auc) {
  static const auto load = [](bool auc) {
    EvaluationParams params;
    params.adds_auc = auc;
    return load_evaluation_data(kData + "lmo", params);
  };
  static const EvaluationData without = load(false);
  static const EvaluationData with = load(true);
  return adds_auc ? with : without;
}

void BM_ScoreMegaPose(benchmark::State& state) {
  if (!have_data(state)) return;
  const EvaluationData& data = lmo(false);
  const ResultRows rows = read_result_rows(kMegaPose);
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_results(data, rows));
  state.counters["rows"] = static_cast<double>(rows.rows.size());
}
BENCHMARK(BM_ScoreMegaPose)->Unit(benchmark::kMillisecond);

void BM_ScoreMegaPoseWithAddsAuc(benchmark::State& state) {
  if (!have_data(state)) return;
  const EvaluationData& data = lmo(true);
  const ResultRows rows = read_result_rows(kMegaPose);
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_results(data, rows));
}
BENCHMARK(BM_ScoreMegaPoseWithAddsAuc)->Unit(benchmark::kMillisecond);

void BM_LoadLmoAndResults(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state) {
    benchmark::DoNotOptimize(load_evaluation_data(kData + "lmo"));
    benchmark::DoNotOptimize(read_result_rows(kMegaPose));
  }
}
BENCHMARK(BM_LoadLmoAndResults)->Unit(benchmark::kMillisecond);

// The evaluated estimates of objects 10 and 11 against their ground truth (centres less than a
// diameter apart, where the toolkit computes ADD-S), as (estimate, ground truth, object).
struct AddsCase {
  Eigen::Isometry3d T_est, T_gt;
  int obj_id;
};
std::vector<AddsCase> symmetric_cases() {
  const EvaluationData& data = lmo(false);
  const ResultRows rows = read_result_rows(kMegaPose);
  const Evaluation ev = evaluate_results(data, rows);
  std::vector<AddsCase> cases;
  for (const TargetOutcome& o : ev.outcomes) {
    if (o.line == 0 || !data.models.at(o.obj_id).symmetric() || std::isinf(o.adds_m)) continue;
    const auto row = std::find(rows.lines.begin(), rows.lines.end(), o.line) - rows.lines.begin();
    const io::BopResult& r = rows.rows[static_cast<std::size_t>(row)];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = r.R;
    T.translation() = r.t_mm / 1000.0;
    cases.push_back(
        {T, data.images.at({o.scene_id, o.im_id}).gt[static_cast<std::size_t>(o.gt_index)].T_cam_obj, o.obj_id});
  }
  return cases;
}

// ADD-S with pose6d::geometry::KdTree over the model points (model frame): the float nearest neighbour,
// then a radius search around it for any point that double precision finds closer.
double adds_with_kdtree(const AddsCase& c, const model::ObjectModel& model, const KdTree& tree) {
  const Eigen::Matrix3d A_inv = c.T_est.linear().inverse();
  const double s_min = c.T_est.linear().jacobiSvd().singularValues()(2);
  double sum = 0.0;
  for (const Eigen::Vector3d& x : model.eval_points) {
    const Eigen::Vector3d p = c.T_gt * x;
    const Eigen::Vector3f q = (A_inv * (p - c.T_est.translation())).cast<float>();
    double best = (c.T_est * model.eval_points[tree.nearest(q).index] - p).norm();
    const double radius = best / s_min;
    for (const KdTree::Neighbour& n : tree.within(q, static_cast<float>(radius + 1e-6 + 1e-6 * radius))) {
      best = std::min(best, (c.T_est * model.eval_points[n.index] - p).norm());
    }
    sum += best;
  }
  return sum / static_cast<double>(model.eval_points.size());
}

void BM_AddsSymmetricObjects(benchmark::State& state) {
  if (!have_data(state)) return;
  const bool kdtree = state.range(0) == 1;
  const EvaluationData& data = lmo(false);
  const std::vector<AddsCase> cases = symmetric_cases();
  std::map<int, KdTree> trees;
  for (int id : {10, 11}) {
    std::vector<Eigen::Vector3f> points;
    for (const Eigen::Vector3d& x : data.models.at(id).eval_points) points.push_back(x.cast<float>());
    trees.emplace(id, KdTree(points));
  }
  for (auto _ : state) {
    double sum = 0.0;
    for (const AddsCase& c : cases) {
      const model::ObjectModel& model = data.models.at(c.obj_id);
      sum += kdtree ? adds_with_kdtree(c, model, trees.at(c.obj_id)) : adds_error(c.T_est, c.T_gt, model);
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["estimates"] = static_cast<double>(cases.size());
  state.SetLabel(kdtree ? "kdtree_nanoflann" : "point_tree");
}
BENCHMARK(BM_AddsSymmetricObjects)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
