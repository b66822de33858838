#include "pose6d/refine/ransac.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <thread>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"

namespace pose6d::refine {

void RansacParams::validate() const {
  require_param(method == RansacMethod::standard || method == RansacMethod::preemptive, "RansacParams.method",
                "standard or preemptive", static_cast<int>(method));
  require_param(std::isfinite(inlier_threshold_m) && inlier_threshold_m > 0.0, "RansacParams.inlier_threshold_m",
                "finite and > 0", inlier_threshold_m);
  require_param(std::isfinite(min_sample_distance_m) && min_sample_distance_m >= 0.0,
                "RansacParams.min_sample_distance_m", "finite and >= 0", min_sample_distance_m);
  require_param(threads >= 1 && threads <= 256, "RansacParams.threads", "in [1, 256]", threads);
  require_param(max_iterations >= 1, "RansacParams.max_iterations", ">= 1", max_iterations);
  require_param(confidence > 0.0 && confidence < 1.0, "RansacParams.confidence", "in (0, 1)", confidence);
  require_param(preemptive_hypotheses >= 1, "RansacParams.preemptive_hypotheses", ">= 1", preemptive_hypotheses);
  require_param(preemptive_batch >= 1, "RansacParams.preemptive_batch", ">= 1", preemptive_batch);
  require_param(preemptive_max_draws_factor >= 1, "RansacParams.preemptive_max_draws_factor", ">= 1",
                preemptive_max_draws_factor);
  require_param(refit_rounds >= 0 && refit_rounds <= 100, "RansacParams.refit_rounds", "in [0, 100]", refit_rounds);
  fit.validate();
}

const char* ransac_method_name(RansacMethod method) {
  return method == RansacMethod::preemptive ? "preemptive" : "standard";
}

long long ransac_required_draws(double inlier_fraction, int sample_size, double confidence, long long cap) {
  if (inlier_fraction >= 1.0) return 1;
  if (!(inlier_fraction > 0.0)) return cap;
  const double all_inlier = std::pow(inlier_fraction, sample_size);
  const double denominator = std::log1p(-all_inlier);  // log(1 - w^n), < 0
  if (!(denominator < 0.0)) return cap;
  const double draws = std::ceil(std::log1p(-confidence) / denominator);
  if (!(draws < static_cast<double>(cap))) return cap;
  return std::max(1LL, static_cast<long long>(draws));
}

namespace {

// Hypotheses are drawn and scored in blocks of this many, whatever the thread count, so that the
// adaptive stop (checked after each block) and the result do not depend on the threads.
constexpr int kBlock = 128;

// SplitMix64 (Steele, Lea & Flood 2014): one 64-bit state, a full-period stream per seed; fixed
// arithmetic, so a stream is the same on every platform (std:: distributions are not).
struct Stream {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n) by the multiply-shift of the upper 32 bits (bias below n / 2^32).
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(((next() >> 32) * n) >> 32); }
};
// Hypothesis i's own stream: its sample does not depend on which thread draws it or on earlier draws.
Stream stream_for(std::uint64_t seed, std::uint64_t i) {
  Stream mixer{seed ^ (0xD1B54A32D192ED03ULL * (i + 1))};
  return Stream{mixer.next()};
}

// Runs fn(k) for k in [begin, end) on `threads` threads (the caller's included), each taking every
// threads-th k: fn must write only its own k's slot.
template <class Fn>
void parallel_for(int begin, int end, int threads, Fn fn) {
  const int count = end - begin;
  const int workers = std::min(threads, count);
  if (workers <= 1) {
    for (int k = begin; k < end; ++k) fn(k);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) {
    pool.emplace_back([=] {
      for (int k = begin + w; k < end; k += workers) fn(k);
    });
  }
  for (int k = begin; k < end; k += workers) fn(k);
  for (std::thread& t : pool) t.join();
}

struct Score {
  int inliers = 0;
  double squared = 0.0;  // sum of |T s - d|^2 over the inliers
};
// Better: more inliers, then the smaller squared sum (a tighter fit of the same set).
bool better(const Score& a, const Score& b) {
  return a.inliers != b.inliers ? a.inliers > b.inliers : a.squared < b.squared;
}

struct Problem {
  const std::vector<Eigen::Vector3d>& source;
  const std::vector<Eigen::Vector3d>& target;
  const RansacParams& params;
  double threshold_sq;

  // Adds the pairs order[from .. to) (or from .. to themselves without an order) to the score.
  void score(const Eigen::Isometry3d& T, const std::uint32_t* order, std::size_t from, std::size_t to,
             Score& s) const {
    const Eigen::Matrix3d R = T.linear();
    const Eigen::Vector3d t = T.translation();
    for (std::size_t j = from; j < to; ++j) {
      const std::size_t k = order ? order[j] : j;
      const double e = (R * source[k] + t - target[k]).squaredNorm();
      if (e <= threshold_sq) {
        ++s.inliers;
        s.squared += e;
      }
    }
  }

  // Draw i: a screened minimal sample and its fit, or false.
  bool hypothesis(std::uint64_t i, Eigen::Isometry3d& T) const {
    const auto n = static_cast<std::uint32_t>(source.size());
    Stream stream = stream_for(params.seed, i);
    const std::array<std::uint32_t, 3> s{stream.below(n), stream.below(n), stream.below(n)};
    if (s[0] == s[1] || s[0] == s[2] || s[1] == s[2]) return false;
    const double min_distance = params.min_sample_distance_m;
    const double tolerance = 2.0 * params.inlier_threshold_m;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3;
      const double ds = (source[s[a]] - source[s[b]]).norm();
      const double dt = (target[s[a]] - target[s[b]]).norm();
      if (ds < min_distance || std::abs(ds - dt) > tolerance) return false;
    }
    const RigidFit f = fit_rigid_subset(source, target, {s[0], s[1], s[2]}, params.fit);
    if (!f.ok()) return false;
    T = f.T;
    return true;
  }

  std::vector<std::uint32_t> inliers_of(const Eigen::Isometry3d& T) const {
    std::vector<std::uint32_t> out;
    for (std::size_t k = 0; k < source.size(); ++k) {
      if ((T * source[k] - target[k]).squaredNorm() <= threshold_sq) out.push_back(static_cast<std::uint32_t>(k));
    }
    return out;
  }
};

struct Best {
  bool found = false;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Score score;
};

Best standard(const Problem& problem, RansacResult& result) {
  const RansacParams& p = problem.params;
  const std::size_t n = problem.source.size();
  Best best;
  long long required = p.max_iterations;
  std::vector<Eigen::Isometry3d> T(kBlock);
  std::vector<Score> scores(kBlock);
  std::vector<char> valid(kBlock);
  int drawn = 0;
  while (drawn < required) {
    const int end = static_cast<int>(std::min<long long>(required, drawn + kBlock));
    parallel_for(drawn, end, p.threads, [&](int i) {
      const int slot = i - drawn;
      valid[slot] = problem.hypothesis(static_cast<std::uint64_t>(i), T[slot]) ? 1 : 0;
      scores[slot] = Score{};
      if (valid[slot]) problem.score(T[slot], nullptr, 0, n, scores[slot]);
    });
    for (int i = drawn; i < end; ++i) {  // in draw order: ties go to the earlier draw
      const int slot = i - drawn;
      if (!valid[slot]) continue;
      ++result.hypotheses_scored;
      if (!best.found || better(scores[slot], best.score)) {
        best = Best{true, T[slot], scores[slot]};
      }
    }
    drawn = end;
    if (best.found) {
      const double w = static_cast<double>(best.score.inliers) / static_cast<double>(n);
      required = std::min<long long>(p.max_iterations, ransac_required_draws(w, 3, p.confidence, p.max_iterations));
    }
  }
  result.samples_drawn = drawn;
  return best;
}

Best preemptive(const Problem& problem, RansacResult& result) {
  const RansacParams& p = problem.params;
  const std::size_t n = problem.source.size();
  // The hypotheses: the first preemptive_hypotheses draws that pass the screening, in draw order.
  std::vector<Eigen::Isometry3d> hypotheses;
  const long long max_draws = static_cast<long long>(p.preemptive_hypotheses) * p.preemptive_max_draws_factor;
  std::vector<Eigen::Isometry3d> T(kBlock);
  std::vector<char> valid(kBlock);
  long long drawn = 0;
  while (static_cast<int>(hypotheses.size()) < p.preemptive_hypotheses && drawn < max_draws) {
    const int count = static_cast<int>(std::min<long long>(kBlock, max_draws - drawn));
    parallel_for(0, count, p.threads, [&](int slot) {
      valid[slot] = problem.hypothesis(static_cast<std::uint64_t>(drawn + slot), T[slot]) ? 1 : 0;
    });
    int used = count;
    for (int slot = 0; slot < count; ++slot) {
      if (!valid[slot]) continue;
      hypotheses.push_back(T[slot]);
      if (static_cast<int>(hypotheses.size()) == p.preemptive_hypotheses) {
        used = slot + 1;  // the draws after the last hypothesis needed were not needed
        break;
      }
    }
    drawn += used;
  }
  result.samples_drawn = static_cast<int>(drawn);
  result.hypotheses_scored = static_cast<int>(hypotheses.size());
  if (hypotheses.empty()) return {};

  // The pairs in a random order of their own (the stream after all draws), so that each batch is a
  // fair sample of them whatever order the caller gave.
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  Stream shuffle = stream_for(p.seed, std::numeric_limits<std::uint64_t>::max());
  for (std::size_t k = n - 1; k > 0; --k) {
    std::swap(order[k], order[shuffle.below(static_cast<std::uint32_t>(k + 1))]);
  }

  std::vector<int> alive(hypotheses.size());
  std::iota(alive.begin(), alive.end(), 0);
  std::vector<Score> scores(hypotheses.size());
  std::size_t scored = 0;
  while (true) {
    const std::size_t next = std::min(n, scored + static_cast<std::size_t>(p.preemptive_batch));
    parallel_for(0, static_cast<int>(alive.size()), p.threads, [&](int a) {
      const int h = alive[a];
      problem.score(hypotheses[h], order.data(), scored, next, scores[h]);
    });
    scored = next;
    std::sort(alive.begin(), alive.end(), [&](int a, int b) {
      if (better(scores[a], scores[b])) return true;
      if (better(scores[b], scores[a])) return false;
      return a < b;
    });
    if (alive.size() == 1 || scored == n) break;  // one left, or all pairs scored: the best wins
    alive.resize((alive.size() + 1) / 2);         // drop the worse half
  }
  return Best{true, hypotheses[alive.front()], scores[alive.front()]};
}

}  // namespace

RansacResult ransac_rigid(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3d>& target,
                          const RansacParams& params) {
  params.validate();
  if (source.size() != target.size()) {
    throw InvalidArgument("ransac_rigid: source has " + std::to_string(source.size()) + " points but target has " +
                          std::to_string(target.size()));
  }
  if (source.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidArgument("ransac_rigid: more than 2^32 - 1 correspondences");
  }
  for (std::size_t k = 0; k < source.size(); ++k) {
    if (!source[k].allFinite() || !target[k].allFinite()) {
      throw InvalidArgument("ransac_rigid: correspondence " + std::to_string(k) + " is not finite");
    }
  }
  RansacResult result;
  if (source.size() < 3) {
    result.reason = "fewer than 3 correspondences (" + std::to_string(source.size()) + ")";
    return result;
  }
  const Problem problem{source, target, params, params.inlier_threshold_m * params.inlier_threshold_m};
  const Best best = params.method == RansacMethod::preemptive ? preemptive(problem, result) : standard(problem, result);
  if (!best.found) {
    result.reason = "no sample of 3 correspondences passed the screening (distinct, " +
                    param_value_text(params.min_sample_distance_m) +
                    " m apart, distances kept, not collinear) in " + std::to_string(result.samples_drawn) +
                    " draws";
    return result;
  }

  // Refit on the inliers, then on the inliers of the refit pose, until the set stops changing: the
  // least-squares pose of all inliers is more accurate than any 3-point sample's.
  result.T = best.T;
  result.inliers = problem.inliers_of(best.T);
  for (int round = 0; round < params.refit_rounds; ++round) {
    const RigidFit f = fit_rigid_subset(source, target, result.inliers, params.fit);
    if (!f.ok()) break;
    std::vector<std::uint32_t> inliers = problem.inliers_of(f.T);
    if (inliers.size() < 3) break;  // the refit lost the consensus: keep the pose before it
    const bool same = inliers == result.inliers;
    result.T = f.T;
    result.inliers = std::move(inliers);
    ++result.refits;
    if (same) break;
  }
  double squared = 0.0;
  for (const std::uint32_t k : result.inliers) squared += (result.T * source[k] - target[k]).squaredNorm();
  result.found = true;
  result.inlier_fraction = static_cast<double>(result.inliers.size()) / static_cast<double>(source.size());
  result.inlier_rms_m = result.inliers.empty() ? 0.0 : std::sqrt(squared / static_cast<double>(result.inliers.size()));
  return result;
}

}  // namespace pose6d::refine
