#include "placement.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "geometry2d.hpp"
#include "pose6d/core/rotation.hpp"

namespace pose6d::synth::detail {
namespace {

bool inside_rectangle(const Polygon& outline, const Eigen::Vector2d& at, double half_x, double half_y) {
  for (const Eigen::Vector2d& p : outline) {
    const Eigen::Vector2d q = p + at;
    if (std::abs(q.x()) > half_x || std::abs(q.y()) > half_y) return false;
  }
  return true;
}
}  // namespace

int place_resting_objects(const std::vector<SynthObject>& models, const std::vector<std::vector<Eigen::Vector3d>>& hulls,
                          int count, const PlacementArea& area, Rng& rng, std::vector<PlacedObject>& placed) {
  std::vector<Polygon> placed_outline;
  std::vector<Eigen::Vector2d> placed_at;
  std::vector<std::size_t> pool;
  int left_out = 0;
  for (int k = 0; k < count; ++k) {
    if (pool.empty()) {
      for (std::size_t m = 0; m < models.size(); ++m) pool.push_back(m);
    }
    const std::size_t pick = static_cast<std::size_t>(rng.below(pool.size()));
    const std::size_t m = pool[pick];
    pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(pick));
    const SynthObject& model = models[m];

    bool done = false;
    for (int attempt = 0; attempt < area.max_tries && !done; ++attempt) {
      double u = rng.uniform();
      std::size_t s = 0;
      while (s + 1 < model.stable_poses.size() && u >= model.stable_poses[s].probability) {
        u -= model.stable_poses[s].probability;
        ++s;
      }
      const Eigen::Matrix3d R =
          Eigen::AngleAxisd(rng.uniform(0.0, 2.0 * kPi), Eigen::Vector3d::UnitZ()).toRotationMatrix() * model.stable_poses[s].R_rest;
      // (The two draws as one expression, as the layouts always drew them: their order is the
      // compiler's, and the same for every scene.)
      const Eigen::Vector2d xy(rng.uniform(-area.half_x_m, area.half_x_m), rng.uniform(-area.half_y_m, area.half_y_m));
      const Polygon outline = footprint(hulls[m], R);
      bool free = !area.outline_inside || inside_rectangle(outline, xy, area.half_x_m, area.half_y_m);
      for (std::size_t j = 0; j < placed_outline.size() && free; ++j) {
        free = separated(outline, xy, placed_outline[j], placed_at[j], area.min_gap_m);
      }
      if (!free) continue;
      double lowest = INFINITY;  // resting on the top: the lowest vertex at z = 0
      for (const Eigen::Vector3f& v : model.model->mesh.vertices) lowest = std::min(lowest, (R * v.cast<double>()).z());
      PlacedObject p;
      p.model = m;
      p.obj_id = model.obj_id();
      p.T_world_obj.linear() = R;
      p.T_world_obj.translation() = Eigen::Vector3d(xy.x(), xy.y(), -lowest);
      placed.push_back(p);
      placed_outline.push_back(outline);
      placed_at.push_back(xy);
      done = true;
    }
    if (!done) ++left_out;
  }
  return left_out;
}

}  // namespace pose6d::synth::detail
