#include "pose6d/synth/object_model.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "random.hpp"

namespace pose6d::synth {

namespace fs = std::filesystem;

const std::array<std::array<std::uint8_t, 3>, 7> kPrimitiveColors = {{
    {214, 39, 40},    // cube: red
    {31, 119, 180},   // cuboid: blue
    {44, 160, 44},    // cylinder: green
    {255, 127, 14},   // I-beam: orange
    {148, 103, 189},  // two cuboids: purple
    {23, 190, 207},   // two cylinders: cyan
    {188, 189, 34},   // cuboid + cylinder: olive
}};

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

io::ModelInfo model_info(const TriangleMesh& mesh, const Symmetries& symmetries) {
  if (mesh.vertices.empty()) throw InvalidArgument("model_info: mesh has no vertices");
  io::ModelInfo info;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  info.min = lo;
  info.size = hi - lo;
  info.diameter = mesh_diameter(mesh);
  info.symmetries_discrete = symmetries.discrete;
  info.symmetries_continuous = symmetries.continuous;
  return info;
}

ObjectModel make_object_model(int obj_id, std::string name, TriangleMesh mesh, const Symmetries& symmetries,
                              const StablePoseParams& stable) {
  if (obj_id < 1) throw InvalidArgument("make_object_model: obj_id must be >= 1, got " + std::to_string(obj_id));
  const std::string where = "model " + std::to_string(obj_id) + " (" + name + ")";
  if (mesh.faces.empty()) throw InvalidArgument(where + ": mesh has no faces");
  for (const Eigen::Vector3f& v : mesh.vertices) {
    if (!v.allFinite()) throw InvalidArgument(where + ": mesh has a non-finite vertex");
  }
  for (const auto& f : mesh.faces) {
    for (std::uint32_t i : f) {
      if (i >= mesh.vertices.size()) throw InvalidArgument(where + ": face index out of range");
    }
  }
  ObjectModel model;
  model.obj_id = obj_id;
  model.name = std::move(name);
  model.info = model_info(mesh, symmetries);
  if (!(model.info.diameter > 0.0)) throw InvalidArgument(where + ": mesh has zero size");
  try {
    model.stable_poses = stable_poses(mesh, stable);
    std::vector<Eigen::Vector3d> points;
    points.reserve(mesh.vertices.size());
    for (const Eigen::Vector3f& v : mesh.vertices) points.push_back(v.cast<double>());
    model.hull = convex_hull(points, 1e-9).vertices;
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(where + ": " + e.what());
  }
  model.closed = is_closed_outward(mesh);
  model.mesh = std::move(mesh);
  return model;
}

std::vector<ObjectModel> make_primitive_models(std::uint64_t seed, const PrimitiveSetParams& params) {
  if (params.variants < 1) {
    throw InvalidArgument("make_primitive_models: variants must be >= 1, got " + std::to_string(params.variants));
  }
  std::vector<ObjectModel> models;
  for (int v = 0; v < params.variants; ++v) {
    const std::uint64_t variant_seed = detail::stream_seed(seed, detail::kPurposeModels, static_cast<std::uint64_t>(v));
    for (std::size_t k = 0; k < kPrimitiveKinds.size(); ++k) {
      const PrimitiveShape shape = sample_primitive(kPrimitiveKinds[k], variant_seed);
      PrimitiveMeshParams mesh_params = params.mesh;
      mesh_params.color = kPrimitiveColors[k];
      ObjectModel model = make_object_model(1 + static_cast<int>(k) + 7 * v, primitive_name(shape.kind),
                                            primitive_mesh(shape, mesh_params), primitive_symmetries(shape), params.stable);
      // The box as the shape defines it (0.1 mm steps) rather than from the float vertices, so that
      // models_info.json reads 23.9, not 23.900000378 (the two differ by less than 1e-6 mm).
      model.info.size = shape.bbox_size_m();
      model.info.min = -0.5 * model.info.size;
      model.primitive = shape;
      models.push_back(std::move(model));
    }
  }
  return models;
}

namespace {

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

}  // namespace

std::vector<ObjectModel> load_model_directory(const std::string& dir, const ModelDirectoryParams& params) {
  if (!std::isfinite(params.scale) || !(params.scale > 0.0)) {
    throw InvalidArgument("load_model_directory: scale must be finite and > 0, got " + std::to_string(params.scale));
  }
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(dir, "not a folder of models");
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = lower(e.path().extension().string());
    if (e.is_regular_file() && (ext == ".ply" || ext == ".obj")) files.push_back(e.path().filename().string());
  }
  if (ec) throw IoError(dir, "cannot list: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw IoError(dir, "holds no .ply or .obj model");

  std::map<int, io::ModelInfo> bop_info;
  const fs::path info_path = fs::path(dir) / "models_info.json";
  if (fs::is_regular_file(info_path, ec)) bop_info = io::read_models_info(info_path.string());

  int next_id = 1;
  for (const std::string& f : files) next_id = std::max(next_id, bop_id(f) + 1);
  std::vector<ObjectModel> models;
  std::map<int, std::string> taken;
  for (const std::string& f : files) {
    const std::string path = (fs::path(dir) / f).string();
    int id = bop_id(f);
    if (id < 0 || taken.count(id) != 0) id = next_id++;
    taken[id] = f;
    TriangleMesh mesh = io::read_mesh(path, params.scale);
    Symmetries symmetries;
    const auto it = bop_info.find(id);
    if (it != bop_info.end() && bop_id(f) == id) {
      symmetries.discrete = it->second.symmetries_discrete;
      symmetries.continuous = it->second.symmetries_continuous;
    }
    ObjectModel model = make_object_model(id, f, std::move(mesh), symmetries, params.stable);
    const double d = model.info.diameter;
    if (d < params.min_diameter_m || d > params.max_diameter_m) {
      throw InvalidArgument(path + ": diameter " + std::to_string(d) + " m at scale " + std::to_string(params.scale) +
                            " m per unit is outside [" + std::to_string(params.min_diameter_m) + ", " +
                            std::to_string(params.max_diameter_m) + "] m: wrong units? (BOP models are in mm: scale "
                            "0.001; meshes in metres: scale 1)");
    }
    models.push_back(std::move(model));
  }
  std::sort(models.begin(), models.end(), [](const ObjectModel& a, const ObjectModel& b) { return a.obj_id < b.obj_id; });
  return models;
}

}  // namespace pose6d::synth
