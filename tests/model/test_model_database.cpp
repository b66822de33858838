// The model database: LM-O from its BOP folders, folders of PLY/OBJ meshes with units, meshes in
// memory, lookups, and the errors of bad input.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "meshes.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/model/surface_sampling.hpp"
#include "test_support.hpp"

namespace pose6d::model {
namespace {

using test::expect_error;
using test::shared_data;
using test::TempDir;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(ModelDatabase, LmoFromTheDatasetRoot) {
  POSE6D_REQUIRE_DATA();
  const auto start = std::chrono::steady_clock::now();
  const ModelDatabase db = load_bop_models(shared_data("lmo"));
  std::printf("load_bop_models(lmo): %.3f s for %zu models (models + models_eval, 2048 surface points each)\n",
              seconds_since(start), db.size());
  EXPECT_EQ(db.ids(), (std::vector<int>{1, 5, 6, 8, 9, 10, 11, 12}));
  const std::map<int, io::ModelInfo> info = io::read_models_info(shared_data("lmo/models/models_info.json"));
  std::vector<int> iterated;
  for (const ObjectModel& m : db) {
    iterated.push_back(m.obj_id);
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", m.obj_id);
    // The mesh of models/ in metres: the file's millimetres times 0.001.
    const TriangleMesh mm = io::read_ply_mesh(shared_data(std::string("lmo/models/") + name), 1.0);
    ASSERT_EQ(m.mesh.vertices.size(), mm.vertices.size()) << name;
    EXPECT_EQ(m.mesh.faces.size(), mm.faces.size()) << name;
    for (std::size_t i = 0; i < mm.vertices.size(); i += 997)
      EXPECT_EQ(m.mesh.vertices[i], mm.vertices[i] * 0.001f) << name << " vertex " << i;
    EXPECT_TRUE(m.has_colors()) << name;  // the LM-O models carry vertex colours
    // The eval points are the models_eval vertices (decimated: fewer than the mesh's), in metres.
    const TriangleMesh eval = io::read_ply_mesh(shared_data(std::string("lmo/models_eval/") + name), 1.0);
    ASSERT_EQ(m.eval_points.size(), eval.vertices.size()) << name;
    EXPECT_LT(m.eval_points.size(), m.mesh.vertices.size()) << name;
    for (std::size_t i = 0; i < eval.vertices.size(); i += 101)
      EXPECT_EQ(m.eval_points[i], eval.vertices[i].cast<double>() / 1000.0) << name << " eval point " << i;
    ASSERT_TRUE(m.eval_tree);
    EXPECT_EQ(m.eval_tree->size(), m.eval_points.size());
    // Diameter as models_info.json gives it; the box from the mesh, within the file's rounding.
    EXPECT_EQ(m.diameter_m, info.at(m.obj_id).diameter) << name;
    EXPECT_NEAR((m.bbox_min - info.at(m.obj_id).min).cwiseAbs().maxCoeff(), 0.0, 2e-5) << name;
    EXPECT_NEAR((m.bbox_size - info.at(m.obj_id).size).cwiseAbs().maxCoeff(), 0.0, 2e-5) << name;
    EXPECT_EQ(m.surface.size(), 2048u) << name;
    EXPECT_EQ(m.name, name);
  }
  EXPECT_EQ(iterated, db.ids());
  // The eggbox (10) and the glue (11) declare one discrete symmetry each: a half turn about z, to
  // within 2 degrees (the file's: 179.8 and 178.5 degrees about axes 0.5 and 0.9 degrees off z).
  for (int id : {10, 11}) {
    const ObjectModel& m = db.at(id);
    ASSERT_EQ(m.symmetries.discrete.size(), 1u) << id;
    EXPECT_TRUE(m.symmetries.continuous.empty()) << id;
    ASSERT_EQ(m.symmetry_transforms.size(), 2u) << id;
    EXPECT_TRUE(m.symmetry_transforms[0].isApprox(Eigen::Isometry3d::Identity()));
    EXPECT_EQ(m.symmetry_transforms[1].matrix(), info.at(id).symmetries_discrete[0].matrix());
    const Eigen::AngleAxisd turn(m.symmetry_transforms[1].linear());
    EXPECT_NEAR(turn.angle(), M_PI, 2.0 * M_PI / 180.0) << id;
    EXPECT_GT(std::abs(turn.axis().z()), std::cos(2.0 * M_PI / 180.0)) << id;
    EXPECT_TRUE(m.symmetric());
  }
  for (int id : {1, 5, 6, 8, 9, 12}) EXPECT_FALSE(db.at(id).symmetric()) << id;

  const auto sampling = std::chrono::steady_clock::now();
  std::size_t samples = 0;
  for (const ObjectModel& m : db) samples += sample_surface(m.mesh, 2048, 1).size();
  std::printf("sample_surface: %.4f s for 2048 points on each of the 8 LM-O meshes\n", seconds_since(sampling));
  EXPECT_EQ(samples, 8u * 2048u);
}

TEST(ModelDatabase, LmoModelsEvalFolderAsTheModels) {
  POSE6D_REQUIRE_DATA();
  // What the evaluation loads: models_eval/ alone, meshes and eval points both from there.
  ModelDatabaseParams p;
  p.model.surface_points = 0;
  const ModelDatabase db = load_bop_models(shared_data("lmo/models_eval"), p);
  ASSERT_EQ(db.size(), 8u);
  const TriangleMesh eval = io::read_ply_mesh(shared_data("lmo/models_eval/obj_000005.ply"), 1.0);
  const ObjectModel& can = db.at(5);
  ASSERT_EQ(can.eval_points.size(), eval.vertices.size());
  ASSERT_EQ(can.mesh.vertices.size(), eval.vertices.size());
  EXPECT_EQ(can.eval_points.back(), eval.vertices.back().cast<double>() / 1000.0);
  EXPECT_TRUE(can.surface.empty());
  // Without models_eval: from the root, eval points are the mesh's vertices.
  p.use_models_eval = false;
  const ModelDatabase plain = load_bop_models(shared_data("lmo"), p);
  EXPECT_EQ(plain.at(5).eval_points.size(), plain.at(5).mesh.vertices.size());
}

TEST(ModelDatabase, LookupsByIdAndMeshesInMemory) {
  std::vector<ObjectModel> models;
  models.push_back(make_object_model(7, "box", test::box_mesh(Eigen::Vector3f(0.1f, 0.2f, 0.3f))));
  models.push_back(make_object_model(2, "ball", test::sphere_mesh(0.05f)));
  const ModelDatabase db(std::move(models));
  EXPECT_EQ(db.ids(), (std::vector<int>{2, 7}));
  ASSERT_NE(db.find(7), nullptr);
  EXPECT_EQ(db.find(7)->name, "box");
  EXPECT_EQ(db.find(3), nullptr);
  expect_error<InvalidArgument>([&] { db.at(3); }, {"no object 3", "known ids: 2, 7"});
  const ObjectModel& box = db.at(7);
  EXPECT_NEAR(box.diameter_m, std::sqrt(0.01 + 0.04 + 0.09), 1e-7);  // the space diagonal
  EXPECT_NEAR((box.bbox_size - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 0.0, 1e-7);
  EXPECT_NEAR((box.bbox_min + 0.5 * box.bbox_size).norm(), 0.0, 1e-7);
  EXPECT_EQ(box.eval_points.size(), 8u);  // the corners
  EXPECT_TRUE(box.closed);
  EXPECT_FALSE(box.has_colors());
  // Copies share the models.
  const ModelDatabase copy = db;
  EXPECT_EQ(&copy.at(7), &db.at(7));
  ModelDatabase more = db;
  expect_error<InvalidArgument>([&] { more.add(make_object_model(2, "again", test::sphere_mesh(0.05f))); },
                                {"object 2", "already"});
  // A continuous symmetry is discretised into 315 rotations (the BOP default step).
  Symmetries about_z;
  about_z.continuous.push_back({Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()});
  EXPECT_EQ(make_object_model(1, "ball", test::sphere_mesh(0.05f), about_z).symmetry_transforms.size(), 315u);
  // model_info gives back the models_info.json entry.
  const io::ModelInfo info = model_info(box);
  EXPECT_EQ(info.diameter, box.diameter_m);
  EXPECT_EQ(info.size, box.bbox_size);
}

// A cube of side `side` (file units) as OBJ text.
std::string cube_obj(double side) {
  const TriangleMesh m = test::box_mesh(Eigen::Vector3f::Constant(1.0f));
  std::string text;
  char line[128];
  for (const Eigen::Vector3f& v : m.vertices) {
    std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", v.x() * side, v.y() * side, v.z() * side);
    text += line;
  }
  for (const auto& f : m.faces) {
    std::snprintf(line, sizeof line, "f %u %u %u\n", f[0] + 1, f[1] + 1, f[2] + 1);
    text += line;
  }
  return text;
}

TEST(ModelDatabase, FolderOfMeshesWithUnits) {
  TempDir dir;
  test::write_text(dir.file("b_cube.obj"), cube_obj(5.0));  // 5 cm, in centimetres
  test::write_text(dir.file("a_cube.OBJ"), cube_obj(8.0));
  TriangleMesh box_cm = test::box_mesh(Eigen::Vector3f(2.0f, 4.0f, 6.0f));
  io::write_ply(dir.file("obj_000003.ply"), box_cm);
  ModelDatabaseParams cm;
  cm.scale = 0.01;
  const ModelDatabase db = load_model_directory(dir.path().string(), cm);
  // obj_000003 keeps its id; the others follow the largest kept id, in file-name order.
  EXPECT_EQ(db.ids(), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(db.at(4).name, "a_cube.OBJ");
  EXPECT_EQ(db.at(5).name, "b_cube.obj");
  EXPECT_NEAR(db.at(5).bbox_size.x(), 0.05, 1e-6);
  EXPECT_NEAR(db.at(4).diameter_m, 0.08 * std::sqrt(3.0), 1e-6);
  EXPECT_NEAR((db.at(3).bbox_size - Eigen::Vector3d(0.02, 0.04, 0.06)).norm(), 0.0, 1e-6);
  EXPECT_EQ(db.at(3).eval_points.size(), 8u);
  // A cube of 5 cm written in metres, read as millimetres (the default): 0.05 mm across, refused
  // with the scale it looks like.
  TempDir metres;
  test::write_text(metres.file("cube_m.obj"), cube_obj(0.05));
  const std::string message = test::message_of<InvalidArgument>([&] { load_model_directory(metres.path().string()); });
  test::expect_contains(message, "cube_m.obj");
  test::expect_contains(message, "wrong units");
  test::expect_contains(message, "looks like scale 1)");
  ModelDatabaseParams m;
  m.scale = 1.0;
  EXPECT_NEAR(load_model_directory(metres.path().string(), m).at(1).bbox_size.z(), 0.05, 1e-7);
}

TEST(ModelDatabase, BadInputIsANamedError) {
  expect_error<IoError>([] { load_bop_models("/nonexistent/lmo"); }, {"/nonexistent/lmo", "not a folder"});
  expect_error<IoError>([] { load_model_directory("/nonexistent/models"); }, {"/nonexistent/models", "not a folder"});
  TempDir dir;
  expect_error<IoError>([&] { load_bop_models(dir.path().string()); }, {"models_info.json", "missing"});

  // models_info.json naming a model whose file is not there.
  const TriangleMesh cube = test::box_mesh(Eigen::Vector3f::Constant(100.0f));  // mm
  io::write_ply(dir.file("obj_000001.ply"), cube);
  io::ModelInfo info;
  info.diameter = 0.1 * std::sqrt(3.0);
  info.min = Eigen::Vector3d::Constant(-0.05);
  info.size = Eigen::Vector3d::Constant(0.1);
  io::write_models_info(dir.file("models_info.json"), {{1, info}, {7, info}});
  expect_error<IoError>([&] { load_bop_models(dir.path().string()); },
                        {"obj_000007.ply", "missing", "models_info.json lists object 7"});
  io::write_models_info(dir.file("models_info.json"), {{1, info}});
  ModelDatabaseParams p;
  p.model.surface_points = 16;
  EXPECT_EQ(load_bop_models(dir.path().string(), p).size(), 1u);

  // A box that is not the mesh's (another mesh, other units).
  io::ModelInfo wrong = info;
  wrong.size.z() = 0.2;
  io::write_models_info(dir.file("models_info.json"), {{1, wrong}});
  expect_error<FormatError>([&] { load_bop_models(dir.path().string()); },
                            {"models_info.json", "object 1", "bounding box", "obj_000001.ply"});

  // A diameter in metres written as if millimetres: 1000 times too small.
  io::ModelInfo tiny = info;
  tiny.diameter = info.diameter / 1000.0;
  io::write_models_info(dir.file("models_info.json"), {{1, tiny}});
  expect_error<InvalidArgument>([&] { load_bop_models(dir.path().string()); },
                                {"obj_000001.ply", "diameter", "wrong units"});

  // A non-finite vertex, in a BOP model and in a folder's OBJ.
  TriangleMesh nan = cube;
  nan.vertices[2].x() = std::nanf("");
  io::write_ply(dir.file("obj_000001.ply"), nan);
  io::write_models_info(dir.file("models_info.json"), {{1, info}});
  expect_error<FormatError>([&] { load_bop_models(dir.path().string()); }, {"obj_000001.ply", "vertex 2", "not finite"});
  TempDir folder;
  test::write_text(folder.file("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 inf 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n");
  expect_error<FormatError>([&] { load_model_directory(folder.path().string()); }, {"bad.obj", "vertex 2", "not finite"});

  // Parameters out of range name the struct and field.
  ModelDatabaseParams bad;
  bad.scale = 0.0;
  expect_error<InvalidArgument>([&] { load_model_directory(folder.path().string(), bad); },
                                {"ModelDatabaseParams.scale", "> 0"});
  bad = {};
  bad.max_diameter_m = bad.min_diameter_m;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"ModelDatabaseParams.min_diameter_m", "min < max"});
  bad = {};
  bad.box_tolerance = -1.0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"ModelDatabaseParams.box_tolerance", ">= 0"});
  bad = {};
  bad.model.max_symmetry_step = 0.0;
  expect_error<InvalidArgument>([&] { bad.validate(); }, {"ModelParams.max_symmetry_step", "> 0"});
}

}  // namespace
}  // namespace pose6d::model
