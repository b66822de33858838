#include "pose6d/model/object_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/model/surface_sampling.hpp"

namespace pose6d::model {

void ModelParams::validate() const {
  if (surface_points < 0) {
    throw InvalidArgument("ModelParams.surface_points must be >= 0, got " + std::to_string(surface_points));
  }
  if (!std::isfinite(max_symmetry_step) || !(max_symmetry_step > 0.0)) {
    throw InvalidArgument("ModelParams.max_symmetry_step must be finite and > 0, got " +
                          std::to_string(max_symmetry_step));
  }
}

double mesh_diameter(const TriangleMesh& mesh) {
  const std::size_t n = mesh.vertices.size();
  if (n < 2) return 0.0;
  std::vector<Eigen::Vector3d> p(n);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = mesh.vertices[i].cast<double>();
    lo = lo.cwiseMin(p[i]);
    hi = hi.cwiseMax(p[i]);
  }
  // |p_i - p_j| <= r_i + r_j with r the distance from any fixed centre: visiting the points by
  // decreasing r, nothing after the point where r_i + r_0 <= best can beat best.
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = (p[i] - centre).norm();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&r](std::size_t a, std::size_t b) { return r[a] > r[b] || (r[a] == r[b] && a < b); });
  double best_sq = 0.0;
  double best = 0.0;
  for (std::size_t a = 1; a < n; ++a) {
    const std::size_t i = order[a];
    if (r[i] + r[order[0]] <= best) break;
    for (std::size_t b = 0; b < a; ++b) {
      const std::size_t j = order[b];
      if (r[i] + r[j] <= best) break;
      const double d = (p[i] - p[j]).squaredNorm();
      if (d > best_sq) {
        best_sq = d;
        best = std::sqrt(d);
      }
    }
  }
  return best;
}

namespace {

std::vector<Eigen::Vector3d> vertices_of(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) points.push_back(v.cast<double>());
  return points;
}

// The checks every mesh model passes, with the model named in the message.
void check_mesh(const std::string& where, const TriangleMesh& mesh, bool need_faces) {
  if (need_faces && mesh.faces.empty()) throw InvalidArgument(where + ": mesh has no faces");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite())
      throw InvalidArgument(where + ": mesh vertex " + std::to_string(i) + " is not finite");
  }
  for (const auto& f : mesh.faces) {
    for (std::uint32_t i : f) {
      if (i >= mesh.vertices.size()) throw InvalidArgument(where + ": face index out of range");
    }
  }
}

}  // namespace

ObjectModel make_object_model(int obj_id, std::string name, TriangleMesh mesh, const Symmetries& symmetries,
                              const ModelParams& params) {
  const std::string where = "model " + std::to_string(obj_id) + " (" + name + ")";
  if (obj_id < 1) throw InvalidArgument("make_object_model: obj_id must be >= 1, got " + std::to_string(obj_id));
  check_mesh(where, mesh, true);
  const double diameter = mesh_diameter(mesh);
  if (!(diameter > 0.0)) throw InvalidArgument(where + ": mesh has zero size");
  std::vector<Eigen::Vector3d> points = vertices_of(mesh);
  return make_object_model(obj_id, std::move(name), std::move(mesh), std::move(points), diameter, symmetries, params);
}

ObjectModel make_object_model(int obj_id, std::string name, TriangleMesh mesh, std::vector<Eigen::Vector3d> eval_points,
                              double diameter_m, const Symmetries& symmetries, const ModelParams& params) {
  params.validate();
  const std::string where = "model " + std::to_string(obj_id) + " (" + name + ")";
  if (obj_id < 1) throw InvalidArgument("make_object_model: obj_id must be >= 1, got " + std::to_string(obj_id));
  check_mesh(where, mesh, false);
  if (mesh.vertices.empty()) throw InvalidArgument(where + ": mesh has no vertices");
  if (!std::isfinite(diameter_m) || !(diameter_m > 0.0))
    throw InvalidArgument(where + ": the diameter must be finite and > 0, got " + std::to_string(diameter_m));
  if (eval_points.empty()) throw InvalidArgument(where + ": no eval points");

  ObjectModel model;
  model.obj_id = obj_id;
  model.name = std::move(name);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  model.bbox_min = lo;
  model.bbox_size = hi - lo;
  model.diameter_m = diameter_m;
  model.symmetries = symmetries;
  try {
    model.symmetry_transforms = symmetry_transformations(symmetries, params.max_symmetry_step);
    model.eval_tree = std::make_shared<const geometry::ExactPointTree>(eval_points);
    // A point set without faces (BOP models_eval may be one) has no surface to sample.
    if (!mesh.faces.empty())
      model.surface = sample_surface(mesh, static_cast<std::size_t>(params.surface_points), params.surface_seed);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(where + ": " + e.what());
  }
  model.eval_points = std::move(eval_points);
  model.closed = is_closed_outward(mesh);
  model.mesh = std::move(mesh);
  return model;
}

ObjectModel make_point_model(std::vector<Eigen::Vector3d> points, double diameter_m,
                             std::vector<Eigen::Isometry3d> symmetry_transforms) {
  if (points.empty()) throw InvalidArgument("make_point_model: the model has no points");
  if (!std::isfinite(diameter_m) || diameter_m <= 0.0) {
    throw InvalidArgument("make_point_model: the diameter must be finite and > 0, got " + std::to_string(diameter_m));
  }
  if (symmetry_transforms.empty())
    throw InvalidArgument("make_point_model: the symmetry list is empty (it starts with the identity)");
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite())
      throw InvalidArgument("make_point_model: point " + std::to_string(i) + " is not finite");
  }
  ObjectModel model;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  model.bbox_min = lo;
  model.bbox_size = hi - lo;
  model.eval_tree = std::make_shared<const geometry::ExactPointTree>(points);
  model.eval_points = std::move(points);
  model.diameter_m = diameter_m;
  model.symmetry_transforms = std::move(symmetry_transforms);
  return model;
}

io::ModelInfo model_info(const ObjectModel& model) {
  io::ModelInfo info;
  info.diameter = model.diameter_m;
  info.min = model.bbox_min;
  info.size = model.bbox_size;
  info.symmetries_discrete = model.symmetries.discrete;
  info.symmetries_continuous = model.symmetries.continuous;
  return info;
}

}  // namespace pose6d::model
