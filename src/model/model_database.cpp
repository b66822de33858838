#include "pose6d/model/model_database.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/model/point_model.hpp"

namespace pose6d::model {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// The database

ModelDatabase::ModelDatabase(std::vector<ObjectModel> models) {
  for (ObjectModel& m : models) add(std::move(m));
}

void ModelDatabase::add(ObjectModel model) { add(std::make_shared<const ObjectModel>(std::move(model))); }

void ModelDatabase::add(std::shared_ptr<const ObjectModel> model) {
  if (!model) throw InvalidArgument("ModelDatabase::add: null model");
  if (model->obj_id < 1)
    throw InvalidArgument("ModelDatabase::add: obj_id must be >= 1, got " + std::to_string(model->obj_id));
  const int id = model->obj_id;
  if (!models_.emplace(id, std::move(model)).second)
    throw InvalidArgument("ModelDatabase::add: object " + std::to_string(id) + " is already there");
}

const ObjectModel* ModelDatabase::find(int obj_id) const {
  const auto it = models_.find(obj_id);
  return it == models_.end() ? nullptr : it->second.get();
}

std::shared_ptr<const ObjectModel> ModelDatabase::share(int obj_id) const {
  const auto it = models_.find(obj_id);
  if (it != models_.end()) return it->second;
  std::string known;
  for (const auto& entry : models_) known += (known.empty() ? "" : ", ") + std::to_string(entry.first);
  throw InvalidArgument("model database: no object " + std::to_string(obj_id) + " (known ids: " +
                        (known.empty() ? "none" : known) + ")");
}

const ObjectModel& ModelDatabase::at(int obj_id) const { return *share(obj_id); }

std::vector<int> ModelDatabase::ids() const {
  std::vector<int> ids;
  ids.reserve(models_.size());
  for (const auto& entry : models_) ids.push_back(entry.first);
  return ids;
}

void ModelDatabaseParams::validate() const {
  if (!std::isfinite(scale) || !(scale > 0.0))
    throw InvalidArgument("ModelDatabaseParams.scale must be finite and > 0, got " + std::to_string(scale));
  if (!std::isfinite(min_diameter_m) || !std::isfinite(max_diameter_m) || !(min_diameter_m > 0.0) ||
      !(max_diameter_m > min_diameter_m)) {
    throw InvalidArgument("ModelDatabaseParams.min_diameter_m and max_diameter_m must be finite with 0 < min < max, got " +
                          std::to_string(min_diameter_m) + " and " + std::to_string(max_diameter_m));
  }
  if (!std::isfinite(box_tolerance) || box_tolerance < 0.0)
    throw InvalidArgument("ModelDatabaseParams.box_tolerance must be finite and >= 0, got " +
                          std::to_string(box_tolerance));
  model.validate();
}

// ---------------------------------------------------------------------------------------------
// Loaders

namespace {

// The diameter sanity check: a model read at the wrong scale is 1000 times too small or large.
void check_diameter(const std::string& path, double diameter_m, double scale, const ModelDatabaseParams& p) {
  if (diameter_m >= p.min_diameter_m && diameter_m <= p.max_diameter_m) return;
  // The scale that would bring the diameter to 10 cm, rounded to a power of ten: the hint.
  const double hint = scale * std::pow(10.0, std::round(std::log10(0.1 / diameter_m)));
  char suggestion[64];
  std::snprintf(suggestion, sizeof suggestion, "%g", hint);
  throw InvalidArgument(path + ": diameter " + std::to_string(diameter_m) + " m at scale " + std::to_string(scale) +
                        " m per unit is outside [" + std::to_string(p.min_diameter_m) + ", " +
                        std::to_string(p.max_diameter_m) + "] m: wrong units? (BOP models are in mm: scale 0.001; "
                        "meshes in metres: scale 1; this one looks like scale " + suggestion + ")");
}

// make_object_model's complaints about a mesh are complaints about its file.
template <class F>
ObjectModel from_file(const std::string& path, F make) {
  try {
    return make();
  } catch (const InvalidArgument& e) {
    throw FormatError(path, e.what());
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// NNNNNN from "obj_NNNNNN.<ext>", or -1.
int bop_id(const std::string& file_name) {
  const std::string stem = fs::path(file_name).stem().string();
  if (stem.size() != 10 || stem.compare(0, 4, "obj_") != 0) return -1;
  int id = 0;
  for (std::size_t i = 4; i < stem.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(stem[i]))) return -1;
    id = id * 10 + (stem[i] - '0');
  }
  return id >= 1 ? id : -1;
}

std::string bop_file_name(int obj_id) {
  char name[32];
  std::snprintf(name, sizeof name, "obj_%06d.ply", obj_id);
  return name;
}

// A BOP mesh as stored (millimetres, float) and in metres the way the evaluation has always
// converted it, so that its errors stay bit for bit those of the BOP toolkit tests.
struct BopMesh {
  TriangleMesh mesh;                         // metres: float(mm) * 0.001f
  std::vector<Eigen::Vector3d> points;       // metres: double(float(mm)) / 1000
};
BopMesh read_bop_mesh(const std::string& path, int obj_id, const std::string& info_path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw IoError(path, "missing: " + info_path + " lists object " + std::to_string(obj_id));
  BopMesh out;
  out.mesh = io::read_ply_mesh(path, 1.0);
  out.points.reserve(out.mesh.vertices.size());
  for (std::size_t i = 0; i < out.mesh.vertices.size(); ++i) {
    Eigen::Vector3f& v = out.mesh.vertices[i];
    if (!v.allFinite()) throw FormatError(path, "vertex " + std::to_string(i) + " is not finite");
    out.points.push_back(v.cast<double>() / 1000.0);
    v *= 0.001f;
  }
  return out;
}

}  // namespace

ModelDatabase load_bop_models(const std::string& path, const ModelDatabaseParams& params) {
  params.validate();
  std::error_code ec;
  if (!fs::is_directory(path, ec)) throw IoError(path, "not a folder (a BOP dataset or its models folder)");
  fs::path models_dir = path;
  fs::path eval_dir;
  if (fs::is_directory(fs::path(path) / "models", ec)) {
    models_dir = fs::path(path) / "models";
    if (params.use_models_eval && fs::is_directory(fs::path(path) / "models_eval", ec))
      eval_dir = fs::path(path) / "models_eval";
  }
  const std::string info_path = (models_dir / "models_info.json").string();
  if (!fs::is_regular_file(info_path, ec))
    throw IoError(info_path, "missing: neither a BOP dataset (no models/ folder) nor a BOP models folder");
  const std::map<int, io::ModelInfo> infos = io::read_models_info(info_path);

  ModelDatabase database;
  for (const auto& [obj_id, info] : infos) {
    const std::string file = (models_dir / bop_file_name(obj_id)).string();
    BopMesh mesh = read_bop_mesh(file, obj_id, info_path);
    if (!eval_dir.empty()) {
      mesh.points = read_bop_mesh((eval_dir / bop_file_name(obj_id)).string(), obj_id, info_path).points;
    }
    check_diameter(file, info.diameter, 0.001, params);
    ObjectModel model = from_file(file, [&] {
      return make_object_model(obj_id, bop_file_name(obj_id), std::move(mesh.mesh), std::move(mesh.points),
                               info.diameter, symmetries_of(info), params.model);
    });
    // The box of the file against the mesh's: the same within rounding, or the entry is not this
    // mesh's. An entry without a box (size 0: the toolkit itself reads only diameter and symmetries)
    // is not checked.
    if (info.size == Eigen::Vector3d::Zero()) {
      database.add(std::move(model));
      continue;
    }
    const double gap = std::max((model.bbox_min - info.min).cwiseAbs().maxCoeff(),
                                (model.bbox_size - info.size).cwiseAbs().maxCoeff());
    if (!(gap <= params.box_tolerance * info.diameter)) {
      throw FormatError(info_path, "object " + std::to_string(obj_id) + ": the bounding box differs from " + file +
                                       "'s by " + std::to_string(gap * 1e3) + " mm, more than box_tolerance " +
                                       std::to_string(params.box_tolerance) + " of the diameter: another mesh or other units?");
    }
    database.add(std::move(model));
  }
  return database;
}

ModelDatabase load_model_directory(const std::string& dir, const ModelDatabaseParams& params) {
  params.validate();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(dir, "not a folder of models");
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = lower(e.path().extension().string());
    if (e.is_regular_file() && (ext == ".ply" || ext == ".obj" || ext == ".pcd")) files.push_back(e.path().filename().string());
  }
  if (ec) throw IoError(dir, "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw IoError(dir, "holds no .ply, .obj or .pcd model");

  std::map<int, io::ModelInfo> bop_info;
  const fs::path info_path = fs::path(dir) / "models_info.json";
  if (fs::is_regular_file(info_path, ec)) bop_info = io::read_models_info(info_path.string());

  int next_id = 1;
  for (const std::string& f : files) next_id = std::max(next_id, bop_id(f) + 1);
  ModelDatabase database;
  for (const std::string& f : files) {
    const std::string path = (fs::path(dir) / f).string();
    int id = bop_id(f);
    if (id < 0 || database.contains(id)) id = next_id++;
    // A PCD is a point cloud; a PLY may be one too (vertices only): a point model, such as a scan.
    TriangleMesh mesh = lower(fs::path(f).extension().string()) == ".pcd"
                            ? mesh_from_points(io::read_point_cloud(path, params.scale))
                            : io::read_mesh(path, params.scale);
    if (mesh.vertices.empty()) throw FormatError(path, "holds no valid point");
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      if (!mesh.vertices[i].allFinite()) throw FormatError(path, "vertex " + std::to_string(i) + " is not finite");
    }
    Symmetries symmetries;
    const auto it = bop_info.find(id);
    if (it != bop_info.end() && bop_id(f) == id) symmetries = symmetries_of(it->second);
    ObjectModel model = from_file(path, [&] {
      if (!mesh.faces.empty()) return make_object_model(id, f, std::move(mesh), symmetries, params.model);
      // Without faces: eval points are the points, the diameter theirs; no surface samples (a
      // registration estimates its normals: point_model.hpp).
      std::vector<Eigen::Vector3d> points;
      points.reserve(mesh.vertices.size());
      for (const Eigen::Vector3f& v : mesh.vertices) points.push_back(v.cast<double>());
      const double diameter = mesh_diameter(mesh);
      return make_object_model(id, f, std::move(mesh), std::move(points), diameter, symmetries, params.model);
    });
    check_diameter(path, model.diameter_m, params.scale, params);
    database.add(std::move(model));
  }
  return database;
}

}  // namespace pose6d::model
