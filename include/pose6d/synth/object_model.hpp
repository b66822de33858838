#pragma once
// The objects a synthetic dataset is made of: a mesh in metres with its BOP models_info entry and
// its stable resting poses, from seed 001's primitives or from a folder of PLY/OBJ models.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/core/mesh.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/stable_poses.hpp"

namespace pose6d::synth {

struct ObjectModel {
  int obj_id = 0;                          // BOP object id (>= 1)
  std::string name;                        // "cube", or the model file's name
  TriangleMesh mesh;                       // model frame, metres
  io::ModelInfo info;                      // diameter, bounding box, symmetries (metres)
  std::vector<StablePose> stable_poses;    // how it can rest on a table (tabletop layout)
  std::vector<Eigen::Vector3d> hull;       // corners of its convex hull: its outline from above
  std::optional<PrimitiveShape> primitive; // set for seed 001's primitives
  bool closed = false;                     // is_closed_outward(mesh): the renderer skips back faces
};

// The BOP toolkit's diameter (bop_toolkit_lib/misc.py calc_pts_diameter, used by
// scripts/calc_model_info.py): the largest distance between two vertices of the model, metres.
// Exact; vertices far from the farthest pair are pruned by the triangle inequality, so it is fast
// for the LM-O models (0.1 s for 20k vertices instead of O(n^2)). 0 for fewer than two vertices.
double mesh_diameter(const TriangleMesh& mesh);

// The models_info.json entry of a mesh as scripts/calc_model_info.py computes it: diameter,
// axis-aligned bounding box (min corner, size), plus the given symmetries.
io::ModelInfo model_info(const TriangleMesh& mesh, const Symmetries& symmetries = {});

// Makes a model (info, stable poses) from a mesh. Throws InvalidArgument for obj_id < 1, a mesh
// without faces, with a non-finite vertex or a face index out of range, or one that spans no volume.
ObjectModel make_object_model(int obj_id, std::string name, TriangleMesh mesh, const Symmetries& symmetries = {},
                              const StablePoseParams& stable = {});

struct PrimitiveSetParams {
  int variants = 1;  // models per primitive kind, each with its own Table C.1 sizes (>= 1)
  PrimitiveMeshParams mesh;  // its colour is ignored: each kind gets its own (kPrimitiveColors)
  StablePoseParams stable;
};

// Flat colours of the seven kinds in the rgb images, in kPrimitiveKinds order.
extern const std::array<std::array<std::uint8_t, 3>, 7> kPrimitiveColors;

// The seven primitives, `variants` times: obj_id = 1 + kind index + 7 * variant (so ids 1..7 are
// one of each kind, in kPrimitiveKinds order), sizes from sample_primitive with a seed derived from
// (seed, variant). Throws InvalidArgument for variants < 1.
std::vector<ObjectModel> make_primitive_models(std::uint64_t seed, const PrimitiveSetParams& params = {});

struct ModelDirectoryParams {
  // Metres per model file unit. 0.001 (the default) is BOP's convention (models in millimetres);
  // the YCB and pybullet meshes of ../shared/data are in metres (1.0; pybullet's duck 0.05, the
  // scale its URDF applies).
  double scale = 0.001;
  // A model whose diameter comes out outside [min, max] is an error naming the file and suggesting
  // the right scale: a model in metres read as millimetres is 1000 times too small.
  double min_diameter_m = 0.005;
  double max_diameter_m = 5.0;
  StablePoseParams stable;
};

// Every *.ply and *.obj file directly in `dir` (not its sub-folders), in file-name order. A file
// named obj_NNNNNN.ply keeps its id NNNNNN; the others are numbered 1, 2, ... in order (after the
// largest kept id, so ids never collide). When `dir` holds a BOP models_info.json, its symmetries are
// taken for the ids it lists (the diameter and box are always recomputed from the mesh). A mesh
// without vertex colours keeps none (the renderer draws it grey).
// Throws IoError when `dir` is not a folder, holds no model, or a file cannot be read; FormatError
// for a malformed model or models_info.json; InvalidArgument for a bad scale or a diameter out of range.
std::vector<ObjectModel> load_model_directory(const std::string& dir, const ModelDirectoryParams& params = {});

}  // namespace pose6d::synth
