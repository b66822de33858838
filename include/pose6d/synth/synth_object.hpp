#pragma once
// An object as a synthetic dataset uses it: its model (model::ObjectModel, shared with whatever
// else holds it) plus what only placing it in a scene needs: how it can rest on a table, its outline
// from above, and the [PointNetGrasp] primitive it was made from.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "pose6d/model/model_database.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/stable_poses.hpp"

namespace pose6d::synth {

struct SynthObject {
  std::shared_ptr<const model::ObjectModel> model;  // never null (make_synth_object)
  std::vector<StablePose> stable_poses;             // how it can rest on a table (tabletop layout)
  std::vector<Eigen::Vector3d> hull;                // corners of its convex hull: its outline from above
  std::optional<PrimitiveShape> primitive;          // set for the [PointNetGrasp] primitives

  int obj_id() const { return model->obj_id; }
};

// The stable poses and hull of a model. Throws InvalidArgument for a null model, or naming the
// model for one whose hull spans no volume.
SynthObject make_synth_object(std::shared_ptr<const model::ObjectModel> model, const StablePoseParams& stable = {});
// The same for a model this object alone will hold.
SynthObject make_synth_object(model::ObjectModel model, const StablePoseParams& stable = {});

// make_synth_object for every model of the database, in id order.
std::vector<SynthObject> make_synth_objects(const model::ModelDatabase& models, const StablePoseParams& stable = {});

// The objects' models as a database (shared, not copied). Throws InvalidArgument for a repeated id.
model::ModelDatabase database_of(const std::vector<SynthObject>& objects);

struct PrimitiveSetParams {
  int variants = 1;  // models per primitive kind, each with its own Table C.1 sizes (>= 1)
  PrimitiveMeshParams mesh;  // its colour is ignored: each kind gets its own (kPrimitiveColors)
  StablePoseParams stable;
  model::ModelParams model;  // surface samples, symmetry discretisation

  // Throws InvalidArgument naming the field: variants >= 1, and what the nested structs reject.
  void validate() const;
};

// Flat colours of the seven kinds in the rgb images, in kPrimitiveKinds order.
extern const std::array<std::array<std::uint8_t, 3>, 7> kPrimitiveColors;

// The seven primitives, `variants` times: obj_id = 1 + kind index + 7 * variant (so ids 1..7 are
// one of each kind, in kPrimitiveKinds order), sizes from sample_primitive with a seed derived from
// (seed, variant), models built from the meshes in memory (model::make_object_model).
// Throws InvalidArgument for variants < 1.
std::vector<SynthObject> make_primitive_objects(std::uint64_t seed, const PrimitiveSetParams& params = {});

}  // namespace pose6d::synth
