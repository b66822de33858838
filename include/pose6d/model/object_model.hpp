#pragma once
// One object model, as every stage that needs one sees it: the synthetic renderer (mesh, colours,
// closed), the pose errors (eval points, diameter, symmetry transformations, the exact closest-point
// tree of ADD-S) and the estimators that register a model to a scene (surface points with normals).
// Built once (model_database.hpp loads sets of them) and then only read.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose6d/core/mesh.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/geometry/exact_point_tree.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/model/symmetry.hpp"

namespace pose6d::model {

// How the derived parts of a model are computed.
struct ModelParams {
  // Points sampled on the mesh surface (ObjectModel::surface), area-weighted; 0 = none. >= 0.
  int surface_points = 2048;
  std::uint64_t surface_seed = 1;  // the same seed gives the same points, bit for bit
  // Discretisation of continuous symmetries, a fraction of the diameter (> 0; the BOP default).
  double max_symmetry_step = kBopMaxSymmetryStep;

  // Throws InvalidArgument naming ModelParams, the field and its allowed range.
  void validate() const;
};

struct ObjectModel {
  int obj_id = 0;    // BOP object id (>= 1); 0 for a bare point model (make_point_model)
  std::string name;  // "cube", or the model file's name
  // Model frame, metres. The vertex colours are mesh.colors, when the model has them (has_colors()).
  TriangleMesh mesh;
  // The points the pose errors average over ([BOP]: the models_eval vertices when the dataset has
  // them, else the mesh's vertices), model frame, metres.
  std::vector<Eigen::Vector3d> eval_points;
  double diameter_m = 0.0;                                // largest distance between two vertices
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();     // axis-aligned bounding box: min corner, m
  Eigen::Vector3d bbox_size = Eigen::Vector3d::Zero();    // and extent, m
  Symmetries symmetries;                                  // as declared (models_info.json)
  // symmetry_transformations(symmetries): what MSSD, MSPD and the rotation error minimise over,
  // the identity first.
  std::vector<Eigen::Isometry3d> symmetry_transforms{Eigen::Isometry3d::Identity()};
  // Points sampled uniformly on the surface (area-weighted) with the unit normals of their faces,
  // unorganised; ModelParams::surface_points of them (none when that is 0 or the mesh has no faces).
  PointCloud surface;
  bool closed = false;  // is_closed_outward(mesh): the renderer may skip back faces
  // The exact closest-point search over eval_points that ADD-S uses; never null once built.
  std::shared_ptr<const geometry::ExactPointTree> eval_tree;

  bool symmetric() const { return symmetry_transforms.size() > 1; }
  bool has_colors() const { return mesh.has_colors(); }
};

// The BOP toolkit's diameter (bop_toolkit_lib/misc.py calc_pts_diameter, used by
// scripts/calc_model_info.py): the largest distance between two vertices of the mesh, metres.
// Exact; vertices far from the farthest pair are pruned by the triangle inequality, so it is fast
// for the LM-O models (0.1 s for 20k vertices instead of O(n^2)). 0 for fewer than two vertices.
double mesh_diameter(const TriangleMesh& mesh);

// A model from a mesh alone: eval points = its vertices, diameter = mesh_diameter, box from the
// vertices. Throws InvalidArgument (naming "model <id> (<name>)") for obj_id < 1, a mesh without
// faces, with a non-finite vertex or a face index out of range, one of zero size or zero area, or
// bad params.
ObjectModel make_object_model(int obj_id, std::string name, TriangleMesh mesh, const Symmetries& symmetries = {},
                              const ModelParams& params = {});

// A model whose eval points and diameter are given (a BOP dataset's models_eval vertices and
// models_info diameter); the box still comes from the mesh. A mesh without faces is accepted here
// (a BOP point set: what the pose errors need, except VSD, which renders nothing of it); it gets no
// surface samples and is not closed. Throws as the overload above (but for the faces), and for no
// vertices, no eval points, a non-finite one, or a diameter not finite and > 0.
ObjectModel make_object_model(int obj_id, std::string name, TriangleMesh mesh, std::vector<Eigen::Vector3d> eval_points,
                              double diameter_m, const Symmetries& symmetries, const ModelParams& params = {});

// A model known only by its points, for the pose errors of a point set (no mesh, no surface, obj_id
// 0): eval points, diameter and the symmetry transformations as given (the identity first).
// Throws InvalidArgument for no points, a non-finite point (naming its index), a diameter not finite
// and > 0, or an empty symmetry list.
ObjectModel make_point_model(std::vector<Eigen::Vector3d> points, double diameter_m,
                             std::vector<Eigen::Isometry3d> symmetry_transforms = {Eigen::Isometry3d::Identity()});

// The model's models_info.json entry (diameter, box, declared symmetries), as
// scripts/calc_model_info.py of the BOP toolkit writes it.
io::ModelInfo model_info(const ObjectModel& model);

}  // namespace pose6d::model
