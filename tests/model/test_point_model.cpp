// Point models: folders of scanned objects as point clouds (PCD, PLY without faces), their normals
// the file's or estimated facing out.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"
#include "pose6d/io/pcd.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/model/point_model.hpp"
#include "test_support.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::model;

// n points uniform on a sphere of radius r about c (Gaussian directions), metres.
PointCloud sphere_points(int n, float r, const Eigen::Vector3f& c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g(0.0f, 1.0f);
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3f p = c + r * Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    cloud.x.push_back(p.x()), cloud.y.push_back(p.y()), cloud.z.push_back(p.z());
  }
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.height = 1;
  return cloud;
}

TEST(PointModel, PcdWithoutNormalsLoadsAsAPointModelWithOutwardNormals) {
  test::TempDir dir;
  const Eigen::Vector3f centre(0.01f, -0.02f, 0.03f);
  io::write_pcd(dir.file("ball.pcd"), sphere_points(3000, 0.04f, centre, 1));
  const ModelDatabaseParams p = [] {
    ModelDatabaseParams q;
    q.scale = 1.0;
    return q;
  }();
  const ModelDatabase db = load_model_directory(dir.path().string(), p);
  ASSERT_EQ(db.size(), 1u);
  const ObjectModel& m = db.at(1);
  EXPECT_TRUE(m.mesh.faces.empty());
  EXPECT_EQ(m.eval_points.size(), 3000u);
  EXPECT_TRUE(m.surface.empty());
  EXPECT_NEAR(m.diameter_m, 0.08, 0.002);  // two nearly opposite points of 3000
  EXPECT_LE(m.diameter_m, 0.08 + 1e-6);

  const PointCloud n = points_with_normals(m);
  ASSERT_GE(n.size(), 2990u);
  // A sphere's outward normal is the direction from its centre, which the code never sees.
  double worst = 1.0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const Eigen::Vector3f radial = (Eigen::Vector3f(n.x[i], n.y[i], n.z[i]) - centre).normalized();
    worst = std::min(worst, static_cast<double>(radial.dot(Eigen::Vector3f(n.nx[i], n.ny[i], n.nz[i]))));
  }
  EXPECT_GT(worst, 0.95);
}

TEST(PointModel, PlyWithoutFacesKeepsTheFilesNormals) {
  test::TempDir dir;
  PointCloud cloud = sphere_points(500, 0.05f, Eigen::Vector3f::Zero(), 2);
  cloud.nx.assign(cloud.size(), 0.0f), cloud.ny.assign(cloud.size(), 0.0f), cloud.nz.assign(cloud.size(), 1.0f);
  io::write_ply(dir.file("obj_000004.ply"), cloud);
  ModelDatabaseParams p;
  p.scale = 1.0;
  const ModelDatabase db = load_model_directory(dir.path().string(), p);
  const ObjectModel& m = db.at(4);  // the BOP name keeps its id
  const PointCloud n = points_with_normals(m);
  ASSERT_EQ(n.size(), 500u);
  for (std::size_t i = 0; i < n.size(); ++i) ASSERT_EQ(n.nz[i], 1.0f);  // as written, not estimated
}

TEST(PointModel, TooFewPointsOrAnEmptyFolderAreClearErrors) {
  test::TempDir dir;
  EXPECT_NE(test::message_of<IoError>([&] { load_model_directory(dir.path().string()); })
                .find("holds no .ply, .obj or .pcd model"),
            std::string::npos);
  ObjectModel two = make_point_model({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0, 0)}, 0.1);
  two.mesh.vertices = {Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0.1f, 0, 0)};
  two.name = "pair.pcd";
  test::expect_contains(test::message_of<InvalidArgument>([&] { points_with_normals(two); }), "(pair.pcd): only 0 of its 2 points");
}

}  // namespace
