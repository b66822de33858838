#include "pose6d/synth/synth_object.hpp"

#include <string>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "random.hpp"

namespace pose6d::synth {

const std::array<std::array<std::uint8_t, 3>, 7> kPrimitiveColors = {{
    {214, 39, 40},    // cube: red
    {31, 119, 180},   // cuboid: blue
    {44, 160, 44},    // cylinder: green
    {255, 127, 14},   // I-beam: orange
    {148, 103, 189},  // two cuboids: purple
    {23, 190, 207},   // two cylinders: cyan
    {188, 189, 34},   // cuboid + cylinder: olive
}};

SynthObject make_synth_object(std::shared_ptr<const model::ObjectModel> model, const StablePoseParams& stable) {
  if (!model) throw InvalidArgument("make_synth_object: null model");
  SynthObject object;
  try {
    object.stable_poses = stable_poses(model->mesh, stable);
    std::vector<Eigen::Vector3d> points;
    points.reserve(model->mesh.vertices.size());
    for (const Eigen::Vector3f& v : model->mesh.vertices) points.push_back(v.cast<double>());
    object.hull = convex_hull(points, 1e-9).vertices;
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("model " + std::to_string(model->obj_id) + " (" + model->name + "): " + e.what());
  }
  object.model = std::move(model);
  return object;
}

SynthObject make_synth_object(model::ObjectModel model, const StablePoseParams& stable) {
  return make_synth_object(std::make_shared<const model::ObjectModel>(std::move(model)), stable);
}

std::vector<SynthObject> make_synth_objects(const model::ModelDatabase& models, const StablePoseParams& stable) {
  std::vector<SynthObject> objects;
  objects.reserve(models.size());
  for (int id : models.ids()) objects.push_back(make_synth_object(models.share(id), stable));
  return objects;
}

model::ModelDatabase database_of(const std::vector<SynthObject>& objects) {
  model::ModelDatabase database;
  for (const SynthObject& o : objects) database.add(o.model);
  return database;
}

void PrimitiveSetParams::validate() const {
  require_param(variants >= 1, "PrimitiveSetParams.variants", ">= 1", variants);
  mesh.validate();
  stable.validate();
  model.validate();
}

std::vector<SynthObject> make_primitive_objects(std::uint64_t seed, const PrimitiveSetParams& params) {
  params.validate();
  std::vector<SynthObject> objects;
  for (int v = 0; v < params.variants; ++v) {
    const std::uint64_t variant_seed = detail::stream_seed(seed, detail::kPurposeModels, static_cast<std::uint64_t>(v));
    for (std::size_t k = 0; k < kPrimitiveKinds.size(); ++k) {
      const PrimitiveShape shape = sample_primitive(kPrimitiveKinds[k], variant_seed);
      PrimitiveMeshParams mesh_params = params.mesh;
      mesh_params.color = kPrimitiveColors[k];
      model::ObjectModel model =
          model::make_object_model(1 + static_cast<int>(k) + 7 * v, primitive_name(shape.kind),
                                   primitive_mesh(shape, mesh_params), primitive_symmetries(shape), params.model);
      // The box as the shape defines it (0.1 mm steps) rather than from the float vertices, so that
      // models_info.json reads 23.9, not 23.900000378 (the two differ by less than 1e-6 mm).
      model.bbox_size = shape.bbox_size_m();
      model.bbox_min = -0.5 * model.bbox_size;
      SynthObject object = make_synth_object(std::move(model), params.stable);
      object.primitive = shape;
      objects.push_back(std::move(object));
    }
  }
  return objects;
}

}  // namespace pose6d::synth
