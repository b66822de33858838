// The scene side of the point-pair features: Hough voting over (model point, alpha) per reference
// point ([Drost10] sec. 3.3-3.4, [Vidal18] sec. 2.2) and pose clustering ([Drost10] sec. 3.5).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/geometry/voxel_grid.hpp"
#include "pose6d/registration/ppf.hpp"
#include "ppf_feature.hpp"

namespace pose6d::registration {

void PpfMatchParams::validate() const {
  require_param(reference_step >= 1, "PpfMatchParams.reference_step", ">= 1", reference_step);
  require_param(std::isfinite(neighbour_margin) && neighbour_margin >= 0.0 && neighbour_margin <= 0.5,
                "PpfMatchParams.neighbour_margin", "in [0, 0.5]", neighbour_margin);
  require_param(std::isfinite(cluster_rotation_deg) && cluster_rotation_deg > 0.0 && cluster_rotation_deg <= 180.0,
                "PpfMatchParams.cluster_rotation_deg", "in (0, 180]", cluster_rotation_deg);
  require_param(std::isfinite(cluster_translation_rel) && cluster_translation_rel > 0.0 && cluster_translation_rel <= 1.0,
                "PpfMatchParams.cluster_translation_rel", "in (0, 1]", cluster_translation_rel);
  require_param(std::isfinite(reference_voxel_rel) && reference_voxel_rel >= 0.0 && reference_voxel_rel <= 1.0,
                "PpfMatchParams.reference_voxel_rel", "in [0, 1] (0: every reference_step-th point)", reference_voxel_rel);
  require_param(peaks_per_reference >= 1 && peaks_per_reference <= 8, "PpfMatchParams.peaks_per_reference", "in [1, 8]",
                peaks_per_reference);
  require_param(std::isfinite(peak_fraction) && peak_fraction > 0.0 && peak_fraction <= 1.0,
                "PpfMatchParams.peak_fraction", "in (0, 1]", peak_fraction);
  require_param(max_hypotheses >= 1, "PpfMatchParams.max_hypotheses", ">= 1", max_hypotheses);
  require_param(threads >= 1 && threads <= 256, "PpfMatchParams.threads", "in [1, 256]", threads);
}

PpfScene make_ppf_scene(const PointCloud& cloud, double voxel_m, const std::vector<std::uint8_t>* keep) {
  if (!cloud.has_normals() || cloud.nx.size() != cloud.size()) {
    throw InvalidArgument("make_ppf_scene: the scene cloud has no normals (geometry::estimate_normals_organised)");
  }
  if (keep && keep->size() != cloud.size()) {
    throw InvalidArgument("make_ppf_scene: keep has " + std::to_string(keep->size()) + " entries for a cloud of " +
                          std::to_string(cloud.size()) + " points");
  }
  if (!std::isfinite(voxel_m) || voxel_m <= 0.0) {
    throw InvalidArgument("make_ppf_scene: voxel must be finite and > 0, got " + param_value_text(voxel_m));
  }
  // Only points with a normal (a NaN normal would spoil its voxel's average), inside `keep`.
  PointCloud usable;
  usable.nx.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (keep && (*keep)[i] == 0) continue;
    if (!cloud.valid(i) || !std::isfinite(cloud.nx[i]) || !std::isfinite(cloud.ny[i]) || !std::isfinite(cloud.nz[i])) continue;
    usable.x.push_back(cloud.x[i]);
    usable.y.push_back(cloud.y[i]);
    usable.z.push_back(cloud.z[i]);
    usable.nx.push_back(cloud.nx[i]);
    usable.ny.push_back(cloud.ny[i]);
    usable.nz.push_back(cloud.nz[i]);
  }
  usable.width = static_cast<std::uint32_t>(usable.x.size());
  PpfScene scene;
  scene.points = usable.empty() ? usable : geometry::voxel_downsample(usable, voxel_m);
  // Opposite normals in one voxel average to nothing: drop what did not come out a unit normal.
  PointCloud& s = scene.points;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const float len = std::sqrt(s.nx[i] * s.nx[i] + s.ny[i] * s.ny[i] + s.nz[i] * s.nz[i]);
    if (!(len > 0.5f)) continue;
    s.x[kept] = s.x[i], s.y[kept] = s.y[i], s.z[kept] = s.z[i];
    s.nx[kept] = s.nx[i] / len, s.ny[kept] = s.ny[i] / len, s.nz[kept] = s.nz[i] / len;
    ++kept;
  }
  s.resize(kept);
  scene.tree = std::make_unique<geometry::KdTree>(s);
  return scene;
}

namespace {

// One peak of one reference point's accumulator.
struct ReferencePeak {
  std::uint32_t reference = 0;  // scene point index
  std::uint32_t model_point = 0;
  int alpha_bin = 0;
  std::uint32_t votes = 0;  // 0: no vote
};

// The scene points on a grid of cubic cells one radius (the model's diameter) wide, so that a
// reference's partners are among the 27 cells around its own: a handful of distance tests per
// partner instead of a KD-tree query that sorts its thousand answers (the tree's radius search was
// a tenth of the matching's time). Points are kept in cell order (x fastest), each cell a range.
class NeighbourGrid {
 public:
  NeighbourGrid(const PointCloud& s, float cell_m) : inv_cell_(1.0f / cell_m) {
    lo_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Eigen::Vector3f p(s.x[i], s.y[i], s.z[i]);
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    for (int a = 0; a < 3; ++a) {
      // A scene a few metres across at a few-centimetre cell: cap the cells per axis (a coarser
      // grid only costs more distance tests, never a missed partner).
      dims_[a] = std::clamp(static_cast<int>((hi[a] - lo_[a]) * inv_cell_) + 1, 1, 1024);
    }
    cell_scale_ = Eigen::Vector3f::Constant(inv_cell_);
    for (int a = 0; a < 3; ++a) {
      const float span = std::max(hi[a] - lo_[a], 1e-6f);
      cell_scale_[a] = std::min(inv_cell_, static_cast<float>(dims_[a]) / span * 0.999f);
    }
    const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    begin_.assign(cells + 1, 0);
    std::vector<std::uint32_t> cell_of(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      cell_of[i] = static_cast<std::uint32_t>(cell_index(Eigen::Vector3f(s.x[i], s.y[i], s.z[i])));
      ++begin_[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < begin_.size(); ++c) begin_[c] += begin_[c - 1];
    order_.resize(s.size());
    std::vector<std::uint32_t> fill(begin_.begin(), begin_.end() - 1);
    for (std::size_t i = 0; i < s.size(); ++i) order_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    px_.resize(s.size()), py_.resize(s.size()), pz_.resize(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) px_[k] = s.x[order_[k]], py_[k] = s.y[order_[k]], pz_[k] = s.z[order_[k]];
  }

  // The points within `radius` of p (distance <= radius, compared squared), p's own index too,
  // in cell order: the same set for any thread, in the same order.
  void within(const Eigen::Vector3f& p, float radius, std::vector<geometry::KdTree::Neighbour>& out) const {
    out.clear();
    const float r2 = radius * radius;
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((p[a] - lo_[a]) * cell_scale_[a]), 0, dims_[a] - 1);
    for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, dims_[2] - 1); ++z)
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims_[1] - 1); ++y) {
        // The x cells of one row are consecutive ranges: one loop over them.
        const std::size_t row = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0];
        const std::uint32_t b = begin_[row + std::max(c[0] - 1, 0)];
        const std::uint32_t e = begin_[row + std::min(c[0] + 1, dims_[0] - 1) + 1];
        for (std::uint32_t k = b; k < e; ++k) {
          const float dx = px_[k] - p.x(), dy = py_[k] - p.y(), dz = pz_[k] - p.z();
          const float d2 = dx * dx + dy * dy + dz * dz;
          if (d2 <= r2) out.push_back({order_[k], std::sqrt(d2)});
        }
      }
  }

 private:
  std::size_t cell_index(const Eigen::Vector3f& p) const {
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((p[a] - lo_[a]) * cell_scale_[a]), 0, dims_[a] - 1);
    return (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
  }
  float inv_cell_;
  Eigen::Vector3f lo_, cell_scale_;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> begin_, order_;
  std::vector<float> px_, py_, pz_;
};

// One worker's buffers, reused over its reference points.
struct Voter {
  // Model points x alpha bins. A row (one model point's alpha bins) is cleared when a reference
  // first votes in it (row_epoch != epoch), so a reference costs its votes, not the table's size.
  std::vector<std::uint16_t> accumulator;
  std::vector<std::uint32_t> row_epoch;
  std::uint32_t epoch = 0;
  std::vector<std::uint32_t> touched_rows;  // model points voted for by the current reference
  std::vector<std::uint32_t> flags;         // per feature key: alpha_s bins already voted
  std::vector<int> touched_keys;
  std::vector<geometry::KdTree::Neighbour> neighbours;
  std::size_t pairs = 0, votes = 0;
};

// The bins of one feature dimension to vote in: its own, and the neighbour across the nearer edge
// when within `margin` of it ([Vidal18]). Returns how many (1 or 2).
int dimension_bins(float value, int bins, float margin, int out[2]) {
  const int b = std::min(static_cast<int>(value), bins - 1);
  out[0] = b;
  const float frac = value - static_cast<float>(b);
  if (frac < margin && b > 0) {
    out[1] = b - 1;
    return 2;
  }
  if (frac > 1.0f - margin && b + 1 < bins) {
    out[1] = b + 1;
    return 2;
  }
  return 1;
}

// The accumulator's peaks of one reference, most votes first (ties: the lower cell), into
// peaks[0 .. peaks_per_reference) (unused ones keep 0 votes): its maximum, then the best cell of each
// other model point holding at least peak_fraction of the maximum. One cell per model point: a
// model point's neighbouring alpha bins are the same pose split by the quantisation.
void vote_reference(const PpfModel& model, const PpfScene& scene, const NeighbourGrid& grid, std::uint32_t r,
                    const PpfMatchParams& params, Voter& voter, ReferencePeak* peaks) {
  const PointCloud& s = scene.points;
  const Eigen::Vector3f pr(s.x[r], s.y[r], s.z[r]);
  const Eigen::Vector3f nr(s.nx[r], s.ny[r], s.nz[r]);
  const Eigen::Matrix3f R_r = Eigen::Quaternionf::FromTwoVectors(nr, Eigen::Vector3f::UnitX()).toRotationMatrix();
  const int nA = model.alpha_bins(), nAng = model.angle_bins(), nD = model.distance_bins();
  const float inv_d = static_cast<float>(1.0 / model.distance_step_m());
  const float inv_a = static_cast<float>(180.0 / (model.params().angle_step_deg * M_PI));
  const float inv_alpha = static_cast<float>(nA / (2.0 * M_PI));
  const float margin = static_cast<float>(params.neighbour_margin);
  const auto& offsets = model.offsets();
  const auto& entries = model.entries();

  // A new epoch: every row is stale (cleared on its first vote). On wrap-around clear the epochs.
  if (++voter.epoch == 0) {
    std::fill(voter.row_epoch.begin(), voter.row_epoch.end(), 0u);
    voter.epoch = 1;
  }
  const std::uint32_t epoch = voter.epoch;
  std::uint16_t* const acc = voter.accumulator.data();
  std::uint32_t* const row_epoch = voter.row_epoch.data();
  std::uint16_t best = 0;
  std::size_t best_cell = 0;
  grid.within(pr, static_cast<float>(model.diameter_m()), voter.neighbours);
  for (const auto& nb : voter.neighbours) {
    const std::uint32_t j = nb.index;
    if (j == r || nb.distance <= 0.0f) continue;
    const Eigen::Vector3f d = Eigen::Vector3f(s.x[j], s.y[j], s.z[j]) - pr;
    const Eigen::Vector3f nj(s.nx[j], s.ny[j], s.nz[j]);
    const detail::FeatureBins f = detail::feature_bins(nr, nj, d, nb.distance, inv_d, inv_a);
    if (f.f[0] >= static_cast<float>(nD)) continue;
    ++voter.pairs;
    const float alpha_s = detail::pair_alpha(R_r * d);
    const int alpha_s_bin = std::clamp(static_cast<int>((alpha_s + detail::kPi) * inv_alpha), 0, nA - 1);
    const std::uint32_t alpha_bit = std::uint32_t{1} << alpha_s_bin;
    // alpha = alpha_m - alpha_s lies in (-2 pi, 2 pi); shifted by 2 pi it is in (0, 4 pi), and its
    // bin (in [0, 2 nA)) is taken modulo nA by one subtraction.
    const float shift = 2.0f * detail::kPi - alpha_s;

    int bins[4][2];
    int counts[4];
    counts[0] = dimension_bins(f.f[0], nD, margin, bins[0]);
    for (int k = 1; k < 4; ++k) counts[k] = dimension_bins(f.f[k], nAng, margin, bins[k]);
    for (int i0 = 0; i0 < counts[0]; ++i0)
      for (int i1 = 0; i1 < counts[1]; ++i1)
        for (int i2 = 0; i2 < counts[2]; ++i2)
          for (int i3 = 0; i3 < counts[3]; ++i3) {
            const int key = detail::feature_key(bins[0][i0], bins[1][i1], bins[2][i2], bins[3][i3], nAng);
            const std::uint32_t begin = offsets[static_cast<std::size_t>(key)];
            const std::uint32_t end = offsets[static_cast<std::size_t>(key) + 1];
            if (begin == end) continue;
            if (params.vote_flags) {
              std::uint32_t& flag = voter.flags[static_cast<std::size_t>(key)];
              if (flag & alpha_bit) continue;
              if (flag == 0) voter.touched_keys.push_back(key);
              flag |= alpha_bit;
            }
            for (std::uint32_t e = begin; e < end; ++e) {
              const std::uint32_t point = entries[e].point;
              int bin = static_cast<int>((entries[e].alpha + shift) * inv_alpha);
              if (bin >= nA) bin -= nA;
              bin = std::clamp(bin, 0, nA - 1);
              std::uint16_t* const row = acc + static_cast<std::size_t>(point) * nA;
              if (row_epoch[point] != epoch) {
                row_epoch[point] = epoch;
                std::fill(row, row + nA, std::uint16_t{0});
                if (params.peaks_per_reference > 1) voter.touched_rows.push_back(point);
              }
              std::uint16_t& c = row[bin];
              if (c < std::numeric_limits<std::uint16_t>::max()) ++c;
              const std::size_t cell = static_cast<std::size_t>(point) * nA + static_cast<std::size_t>(bin);
              if (c > best || (c == best && cell < best_cell)) {
                best = c;
                best_cell = cell;
              }
            }
            voter.votes += end - begin;
          }
  }
  for (int key : voter.touched_keys) voter.flags[static_cast<std::size_t>(key)] = 0;
  voter.touched_keys.clear();
  const int wanted = params.peaks_per_reference;
  for (int k = 0; k < wanted; ++k) peaks[k] = ReferencePeak{r, 0, 0, 0};
  if (best == 0) {
    voter.touched_rows.clear();
    return;
  }
  peaks[0] = ReferencePeak{r, static_cast<std::uint32_t>(best_cell / static_cast<std::size_t>(nA)),
                           static_cast<int>(best_cell % static_cast<std::size_t>(nA)), best};
  if (wanted > 1) {
    // The further peaks: each other model point's best cell, kept while among the wanted - 1 best
    // (a small sorted insertion; wanted <= 8). The threshold is at least 1 vote.
    const std::uint32_t floor_votes = std::max<std::uint32_t>(
        1, static_cast<std::uint32_t>(std::ceil(params.peak_fraction * static_cast<double>(best))));
    int found = 1;
    for (std::uint32_t point : voter.touched_rows) {
      if (point == peaks[0].model_point) continue;
      const std::uint16_t* const row = acc + static_cast<std::size_t>(point) * nA;
      int bin = 0;
      for (int a = 1; a < nA; ++a)
        if (row[a] > row[bin]) bin = a;
      const std::uint32_t v = row[bin];
      if (v < floor_votes) continue;
      const std::size_t cell = static_cast<std::size_t>(point) * nA + static_cast<std::size_t>(bin);
      // Insert into peaks[1 .. found) by (votes desc, cell asc), dropping the last when full.
      auto better = [&](const ReferencePeak& p) {
        const std::size_t pc = static_cast<std::size_t>(p.model_point) * nA + static_cast<std::size_t>(p.alpha_bin);
        return v > p.votes || (v == p.votes && cell < pc);
      };
      int at = found;
      while (at > 1 && better(peaks[at - 1])) --at;
      if (at >= wanted) continue;
      const int last = std::min(found, wanted - 1);
      for (int k = last; k > at; --k) peaks[k] = peaks[k - 1];
      peaks[at] = ReferencePeak{r, point, bin, v};
      found = std::min(found + 1, wanted);
    }
  }
  voter.touched_rows.clear();
}

// Every step-th scene point ([Drost10]): the scene's points are in voxel order, so this thins them
// evenly on average, but a small object can fall between the chosen ones.
std::vector<std::uint32_t> reference_points_by_step(std::size_t n, int step) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < n; i += static_cast<std::size_t>(step)) out.push_back(static_cast<std::uint32_t>(i));
  return out;
}

// One reference per occupied cell of a grid of voxel_m: the scene point nearest the cell's centre
// (ties: the lower index), the cells in key order. Even coverage whatever the points' order: every
// surface patch a voxel wide, a small object's too, gets its reference.
std::vector<std::uint32_t> reference_points_on_grid(const PointCloud& s, double voxel_m) {
  struct Best {
    std::uint32_t index;
    double d2;
  };
  std::unordered_map<std::uint64_t, Best> cells;
  const double inv = 1.0 / voxel_m;
  // 21 bits per axis, offset so that a scene of +-1000 voxels either side of the camera fits.
  constexpr std::int64_t kOffset = std::int64_t{1} << 20;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double p[3] = {s.x[i], s.y[i], s.z[i]};
    std::uint64_t key = 0;
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(p[a] * inv);
      const double off = p[a] * inv - (c + 0.5);
      d2 += off * off;
      const std::int64_t q = std::clamp<std::int64_t>(static_cast<std::int64_t>(c) + kOffset, 0, 2 * kOffset - 1);
      key = (key << 21) | static_cast<std::uint64_t>(q);
    }
    const auto [it, inserted] = cells.try_emplace(key, Best{static_cast<std::uint32_t>(i), d2});
    if (!inserted && d2 < it->second.d2) it->second = Best{static_cast<std::uint32_t>(i), d2};
  }
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed;
  keyed.reserve(cells.size());
  for (const auto& [key, best] : cells) keyed.emplace_back(key, best.index);
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> out;
  out.reserve(keyed.size());
  for (const auto& k : keyed) out.push_back(k.second);
  return out;
}

struct Cluster {
  Eigen::Isometry3d first;  // the pose that opened it (the comparison's centre)
  double votes = 0.0;
  int poses = 0;
  Eigen::Vector4d quaternion_sum = Eigen::Vector4d::Zero();  // vote-weighted, signs aligned to first's
  Eigen::Vector3d translation_sum = Eigen::Vector3d::Zero();
};

}  // namespace

std::vector<PpfHypothesis> match_ppf(const PpfModel& model, const PpfScene& scene, const PpfMatchParams& params,
                                      PpfMatchStats* stats) {
  params.validate();
  const std::size_t n = scene.points.size();
  if (stats) *stats = PpfMatchStats{n, 0, 0, 0};
  if (n < 2 || !scene.tree) return {};

  const std::vector<std::uint32_t> references =
      params.reference_voxel_rel > 0.0 ? reference_points_on_grid(scene.points, params.reference_voxel_rel * model.diameter_m())
                                       : reference_points_by_step(n, params.reference_step);
  const std::size_t per_reference = static_cast<std::size_t>(params.peaks_per_reference);
  std::vector<ReferencePeak> peaks(references.size() * per_reference);

  // Fixed blocks of reference points, taken in turn by the workers: each peak depends on its
  // reference alone, so the thread count changes nothing.
  constexpr std::size_t kBlock = 32;
  const std::size_t blocks = (references.size() + kBlock - 1) / kBlock;
  const std::size_t cells = model.points().size() * static_cast<std::size_t>(model.alpha_bins());
  const std::size_t keys = model.offsets().size() - 1;
  const int workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(params.threads), std::max<std::size_t>(blocks, 1)));
  std::vector<Voter> voters(static_cast<std::size_t>(workers));
  std::atomic<std::size_t> next{0};
  const NeighbourGrid grid(scene.points, static_cast<float>(model.diameter_m()));
  auto work = [&](Voter& voter) {
    voter.accumulator.assign(cells, 0);
    voter.row_epoch.assign(model.points().size(), 0);
    voter.flags.assign(keys, 0);
    for (std::size_t b = next++; b < blocks; b = next++) {
      const std::size_t end = std::min(references.size(), (b + 1) * kBlock);
      for (std::size_t k = b * kBlock; k < end; ++k) vote_reference(model, scene, grid, references[k], params, voter, &peaks[k * per_reference]);
    }
  };
  if (workers == 1) {
    work(voters[0]);
  } else {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work, std::ref(voters[static_cast<std::size_t>(w)]));
    work(voters[0]);
    for (auto& t : pool) t.join();
  }
  if (stats) {
    stats->reference_points = references.size();
    for (const Voter& v : voters) stats->pairs += v.pairs, stats->votes += v.votes;
  }

  // One pose per peak (peaks_per_reference per reference): T_cam_obj = T_s^-1 R_x(alpha) T_m, alpha at its bin's centre.
  struct Candidate {
    Eigen::Isometry3d T;
    double votes;
    std::size_t order;
  };
  std::vector<Candidate> candidates;
  const double alpha_step = 2.0 * M_PI / model.alpha_bins();
  for (std::size_t k = 0; k < peaks.size(); ++k) {
    const ReferencePeak& p = peaks[k];
    if (p.votes == 0) continue;
    const PointCloud& s = scene.points;
    const Eigen::Vector3f pr(s.x[p.reference], s.y[p.reference], s.z[p.reference]);
    const Eigen::Vector3f nr(s.nx[p.reference], s.ny[p.reference], s.nz[p.reference]);
    const Eigen::Isometry3d T_s = detail::to_local_frame(pr, nr).cast<double>();
    const Eigen::Isometry3d T_m = model.to_local()[p.model_point].cast<double>();
    const Eigen::Isometry3d R_alpha(Eigen::AngleAxisd((p.alpha_bin + 0.5) * alpha_step, Eigen::Vector3d::UnitX()));
    candidates.push_back({T_s.inverse() * R_alpha * T_m, static_cast<double>(p.votes), k});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.votes > b.votes; });

  // Greedy clustering, most votes first ([Drost10] sec. 3.5).
  const double max_angle = params.cluster_rotation_deg * M_PI / 180.0;
  const double max_shift = params.cluster_translation_rel * model.diameter_m();
  std::vector<Cluster> clusters;
  for (const Candidate& c : candidates) {
    const Eigen::Quaterniond q(c.T.linear());
    Cluster* home = nullptr;
    for (Cluster& cl : clusters) {
      if ((cl.first.translation() - c.T.translation()).norm() > max_shift) continue;
      const Eigen::Quaterniond qf(cl.first.linear());
      if (qf.angularDistance(q) > max_angle) continue;
      home = &cl;
      break;
    }
    if (!home) {
      clusters.push_back(Cluster{c.T, 0.0, 0, Eigen::Vector4d::Zero(), Eigen::Vector3d::Zero()});
      home = &clusters.back();
    }
    const Eigen::Quaterniond qf(home->first.linear());
    Eigen::Vector4d qv = q.coeffs();
    if (qv.dot(qf.coeffs()) < 0.0) qv = -qv;
    home->votes += c.votes;
    home->poses += 1;
    home->quaternion_sum += c.votes * qv;
    home->translation_sum += c.votes * c.T.translation();
  }
  std::stable_sort(clusters.begin(), clusters.end(), [](const Cluster& a, const Cluster& b) { return a.votes > b.votes; });
  std::vector<PpfHypothesis> out;
  for (const Cluster& cl : clusters) {
    if (out.size() >= static_cast<std::size_t>(params.max_hypotheses)) break;
    PpfHypothesis h;
    Eigen::Quaterniond q;
    q.coeffs() = cl.quaternion_sum.normalized();
    h.T_cam_obj = Eigen::Isometry3d::Identity();
    h.T_cam_obj.linear() = q.toRotationMatrix();
    h.T_cam_obj.translation() = cl.translation_sum / cl.votes;
    h.votes = cl.votes;
    h.poses = cl.poses;
    out.push_back(h);
  }
  return out;
}

}  // namespace pose6d::registration
