#pragma once
// The object models of a run, loaded once and then only read: from a BOP dataset (models/,
// models_eval/, models_info.json), from a folder of PLY/OBJ meshes, or from meshes in memory (the
// synthetic primitives). Looked up by object id, iterated in id order. Copies share the models
// (they are immutable), so a database is passed by value as cheaply as a pointer.
#include <cstddef>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pose6d/model/object_model.hpp"

namespace pose6d::model {

class ModelDatabase {
  using Map = std::map<int, std::shared_ptr<const ObjectModel>>;

 public:
  ModelDatabase() = default;
  // Throws InvalidArgument for an obj_id < 1 or one that is there twice.
  explicit ModelDatabase(std::vector<ObjectModel> models);

  // Adds a model. Throws InvalidArgument for a null model, obj_id < 1 or an id already there.
  void add(ObjectModel model);
  void add(std::shared_ptr<const ObjectModel> model);

  // The model with this id, or nullptr.
  const ObjectModel* find(int obj_id) const;
  // The model with this id; throws InvalidArgument naming the id and the known ids.
  const ObjectModel& at(int obj_id) const;
  // The same model, shared (for holders that outlive the database); throws as at().
  std::shared_ptr<const ObjectModel> share(int obj_id) const;
  bool contains(int obj_id) const { return models_.count(obj_id) != 0; }

  std::size_t size() const { return models_.size(); }
  bool empty() const { return models_.empty(); }
  std::vector<int> ids() const;  // ascending

  // Iterates the models (const ObjectModel&) in ascending id order.
  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = ObjectModel;
    using difference_type = std::ptrdiff_t;
    using pointer = const ObjectModel*;
    using reference = const ObjectModel&;
    const_iterator() = default;
    explicit const_iterator(Map::const_iterator it) : it_(it) {}
    reference operator*() const { return *it_->second; }
    pointer operator->() const { return it_->second.get(); }
    const_iterator& operator++() {
      ++it_;
      return *this;
    }
    const_iterator operator++(int) {
      const_iterator before = *this;
      ++it_;
      return before;
    }
    bool operator==(const const_iterator& other) const { return it_ == other.it_; }
    bool operator!=(const const_iterator& other) const { return it_ != other.it_; }

   private:
    Map::const_iterator it_;
  };
  const_iterator begin() const { return const_iterator(models_.begin()); }
  const_iterator end() const { return const_iterator(models_.end()); }

 private:
  Map models_;
};

// How the loaders read and check the model files.
struct ModelDatabaseParams {
  // Metres per file unit, for load_model_directory (> 0). 0.001 (the default) is BOP's convention
  // (models in millimetres); the YCB and pybullet meshes of ../shared/data are in metres (1.0;
  // pybullet's duck 0.05, the scale its URDF applies). load_bop_models reads millimetres, as the
  // BOP format defines them, whatever this says.
  double scale = 0.001;
  // A model whose diameter comes out outside [min, max] metres is an error naming the file and
  // suggesting the right scale: a model in metres read as millimetres is 1000 times too small.
  // 0 < min < max.
  double min_diameter_m = 0.005;
  double max_diameter_m = 5.0;
  // load_bop_models: the box of models_info.json, when it gives one, must match the mesh's within this
  // fraction of the diameter (>= 0): a larger gap means the entry describes another mesh or other units. 1 %: the
  // decimated LM-O models_eval meshes stay within 0.5 % of the box of models/ (the eggbox: 0.86 mm
  // of its 1.8 dm), which models_info.json describes.
  double box_tolerance = 0.01;
  // load_bop_models on a dataset root: take the eval points from models_eval/ when it is there
  // ([BOP]: the errors are computed on those resampled vertices).
  bool use_models_eval = true;
  ModelParams model;  // surface samples, symmetry discretisation

  // Throws InvalidArgument naming ModelDatabaseParams, the field and its allowed range.
  void validate() const;
};

// A BOP dataset's models. `path` is either the dataset root (it has a models/ folder) or a models
// folder itself (it has models_info.json; e.g. <root>/models_eval to evaluate as the BOP toolkit
// does, meshes and eval points both from there). Reads every object models_info.json lists:
// obj_NNNNNN.ply in millimetres, converted to metres as the evaluation always has (vertices read
// as stored, mesh = float * 0.001f, eval points = double / 1000), the diameter and symmetries from
// models_info.json, the box from the mesh after checking models_info's against it (when it has one;
// a mesh without faces, a BOP point set, is accepted with no surface samples); with a dataset
// root and models_eval/ present, the eval points are models_eval's vertices.
// Throws IoError naming the path for a missing folder, models_info.json or model file (a listed
// object without its .ply says so); FormatError for a malformed file, a non-finite vertex or a box
// that disagrees with models_info.json; InvalidArgument for a diameter outside the sanity range
// (suggesting the scale) or bad params.
ModelDatabase load_bop_models(const std::string& path, const ModelDatabaseParams& params = {});

// Every *.ply, *.obj and *.pcd file directly in `dir` (not its sub-folders), in file-name order, at
// params.scale metres per file unit. A file named obj_NNNNNN.ply keeps its id NNNNNN; the others
// are numbered 1, 2, ... in order (after the largest kept id, so ids never collide). When `dir`
// holds a BOP models_info.json, its symmetries are taken for the ids it lists (the diameter and box
// are always recomputed from the mesh). Eval points are the mesh's vertices. A mesh without vertex
// colours keeps none (the renderer draws it grey). A PCD, or a PLY without faces, is a point model
// (a scanned object): its points are the mesh's vertices (normals and colours kept when the file
// has them) and eval points, its diameter theirs, and it has no surface samples
// (model::points_with_normals gives registration its points with normals).
// Throws IoError when `dir` is not a folder, holds no model, or a file cannot be read; FormatError
// for a malformed model (a non-finite vertex included) or models_info.json; InvalidArgument for a
// bad scale or a diameter out of range (naming the file and suggesting the scale).
ModelDatabase load_model_directory(const std::string& dir, const ModelDatabaseParams& params = {});

}  // namespace pose6d::model
