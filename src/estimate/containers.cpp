#include "pose6d/estimate/containers.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "pose6d/core/param_check.hpp"

namespace pose6d::estimate {

void ContainerParams::validate() const { validate("ContainerParams"); }

void ContainerParams::validate(const std::string& path) const {
  require_param(std::isfinite(footprint_margin_m) && footprint_margin_m >= 0, (path + ".footprint_margin_m").c_str(),
                "finite and >= 0", footprint_margin_m);
  require_param(min_inside_fraction >= 0 && min_inside_fraction <= 1, (path + ".min_inside_fraction").c_str(),
                "in [0, 1]", min_inside_fraction);
  require_param(min_piece_inside_fraction >= 0 && min_piece_inside_fraction <= 1,
                (path + ".min_piece_inside_fraction").c_str(), "in [0, 1]", min_piece_inside_fraction);
  require_param(std::isfinite(rim_margin_m) && rim_margin_m >= 0, (path + ".rim_margin_m").c_str(), "finite and >= 0",
                rim_margin_m);
  require_param(base_quantile >= 0 && base_quantile <= 1, (path + ".base_quantile").c_str(), "in [0, 1]", base_quantile);
  require_param(std::isfinite(piece_tolerance_m) && piece_tolerance_m >= 0, (path + ".piece_tolerance_m").c_str(),
                "finite and >= 0", piece_tolerance_m);
}

namespace {

// Whether p (camera frame) stands in a's footprint grown by margin: a's frame has z along the
// plane normal, so its x-y plane holds the footprint.
bool stands_in(const Eigen::Vector3d& p, const PlacedBox& a, double margin) {
  const Eigen::Vector3d q = a.T_cam_obj.inverse() * p;
  return std::abs(q.x()) <= a.length / 2 + margin && std::abs(q.y()) <= a.width / 2 + margin;
}

// B's points, their heights above the plane (B's bottom face is on it) and its base, once.
struct Measured {
  std::vector<Eigen::Vector3d> points;
  double base = 0;
};

Measured measure(const PlacedBox& b, std::vector<Eigen::Vector3d> points, double quantile) {
  Measured m;
  m.points = std::move(points);
  if (m.points.empty()) return m;
  std::vector<double> heights;
  heights.reserve(m.points.size());
  const Eigen::Isometry3d T_obj_cam = b.T_cam_obj.inverse();
  for (const Eigen::Vector3d& p : m.points) heights.push_back((T_obj_cam * p).z() + b.height / 2);
  const auto q = static_cast<std::size_t>(quantile * static_cast<double>(heights.size() - 1));
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(q), heights.end());
  m.base = heights[q];
  return m;
}

}  // namespace

std::vector<ContainerRelation> relate_containers(const std::vector<PlacedBox>& boxes, const BoxPoints& points_of,
                                                 const ContainerParams& params) {
  params.validate();
  std::vector<ContainerRelation> relations(boxes.size());
  if (!params.enabled) return relations;
  // Largest footprint first (ties by index), so that each box takes the largest box it lies in.
  std::vector<std::size_t> order(boxes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto area = [&](std::size_t k) { return boxes[k].length * boxes[k].width; };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return area(a) > area(b); });
  for (std::size_t j = 1; j < order.size(); ++j) {
    const std::size_t b = order[j];
    std::optional<Measured> measured;  // B's points, read at the first A whose footprint holds B's centre
    for (std::size_t i = 0; i < j; ++i) {
      const std::size_t a = order[i];
      if (relations[a].role == ContainerRole::piece || !(area(a) > area(b))) continue;
      if (!stands_in(boxes[b].T_cam_obj.translation(), boxes[a], params.footprint_margin_m)) continue;
      if (!measured) measured = measure(boxes[b], points_of(b), params.base_quantile);
      if (measured->points.empty()) break;
      if (!(measured->base < boxes[a].height - params.rim_margin_m)) continue;  // on it, not in it
      std::size_t inside = 0;
      for (const Eigen::Vector3d& p : measured->points) inside += stands_in(p, boxes[a], params.footprint_margin_m);
      const double fraction = static_cast<double>(inside) / static_cast<double>(measured->points.size());
      const bool rim_high = std::abs(boxes[b].height - boxes[a].height) <= params.piece_tolerance_m;
      const bool scrap = measured->points.size() < params.min_content_points;
      if ((rim_high || scrap) && fraction >= params.min_piece_inside_fraction) {
        relations[b] = {ContainerRole::piece, a};
        break;
      }
      if (!rim_high && fraction >= params.min_inside_fraction) {
        relations[b] = {ContainerRole::content, a};
        break;
      }
    }
  }
  return relations;
}

}  // namespace pose6d::estimate
