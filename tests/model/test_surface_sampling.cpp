// Surface samples: on the mesh, area-weighted, outward unit normals, deterministic per seed.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "meshes.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/model/surface_sampling.hpp"
#include "test_support.hpp"

namespace pose6d::model {
namespace {

using test::expect_error;

Eigen::Vector3d point(const PointCloud& c, std::size_t i) { return {c.x[i], c.y[i], c.z[i]}; }
Eigen::Vector3d normal(const PointCloud& c, std::size_t i) { return {c.nx[i], c.ny[i], c.nz[i]}; }

// True when p lies on some face of the mesh: within `tolerance` of its plane and inside its edges
// (barycentric coordinates >= -tolerance relative), checked face by face.
bool on_some_face(const TriangleMesh& mesh, const Eigen::Vector3d& p, double tolerance) {
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (std::abs(n.normalized().dot(p - a)) > tolerance) continue;
    // Barycentric coordinates from sub-triangle areas, signed along n.
    const double area = n.squaredNorm();
    const double wa = (c - b).cross(p - b).dot(n) / area, wb = (a - c).cross(p - c).dot(n) / area;
    const double wc = 1.0 - wa - wb;
    if (wa >= -1e-5 && wb >= -1e-5 && wc >= -1e-5) return true;
  }
  return false;
}

TEST(SurfaceSampling, CubeSamplesLieOnItsFacesWithTheirOutwardNormals) {
  const TriangleMesh cube = test::box_mesh(Eigen::Vector3f::Constant(0.1f));
  const PointCloud s = sample_surface(cube, 3000, 7);
  ASSERT_EQ(s.size(), 3000u);
  ASSERT_TRUE(s.has_normals());
  EXPECT_EQ(s.width, 3000u);
  EXPECT_EQ(s.height, 1u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = point(s, i), n = normal(s, i);
    // On the cube's surface: the largest coordinate is at the half side, the others within it.
    int axis = 0;
    p.cwiseAbs().maxCoeff(&axis);
    EXPECT_NEAR(std::abs(p[axis]), 0.05, 1e-7) << i;
    EXPECT_LE(p.cwiseAbs().maxCoeff(), 0.05 + 1e-7) << i;
    // The analytic normal of that face: the axis, pointing away from the centre.
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    expected[axis] = p[axis] > 0 ? 1.0 : -1.0;
    EXPECT_NEAR((n - expected).norm(), 0.0, 1e-6) << i;
  }
}

TEST(SurfaceSampling, SphereSamplesAreOnTheMeshWithOutwardUnitNormals) {
  const TriangleMesh sphere = test::sphere_mesh(0.05f, 12, 24);
  const PointCloud s = sample_surface(sphere, 400, 3);
  ASSERT_EQ(s.size(), 400u);
  // The tessellation's faces are at most 15 degrees across: their normals within that of the radius.
  const double cos_limit = std::cos(15.0 * M_PI / 180.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d p = point(s, i), n = normal(s, i);
    EXPECT_TRUE(on_some_face(sphere, p, 1e-7)) << i << ": " << p.transpose();
    EXPECT_NEAR(n.norm(), 1.0, 1e-6) << i;
    EXPECT_GT(n.dot(p.normalized()), cos_limit) << i;
    EXPECT_LE(p.norm(), 0.05 + 1e-7) << i;           // inside the circumscribed sphere
    EXPECT_GT(p.norm(), 0.05 * cos_limit - 1e-7) << i;  // and not far below it
  }
}

TEST(SurfaceSampling, FacesAreDrawnInProportionToTheirArea) {
  // A 0.1 x 0.2 x 0.4 m box: the two x faces (0.2 x 0.4) hold 0.08 / 0.14 of the area, the y faces
  // (0.1 x 0.4) 0.04 / 0.14, the z faces (0.1 x 0.2) 0.02 / 0.14.
  const TriangleMesh box = test::box_mesh(Eigen::Vector3f(0.1f, 0.2f, 0.4f));
  const int n = 28000;
  const PointCloud s = sample_surface(box, n, 11);
  int on_x = 0, on_y = 0, on_z = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d nrm = normal(s, i).cwiseAbs();
    on_x += nrm.x() > 0.5 ? 1 : 0;
    on_y += nrm.y() > 0.5 ? 1 : 0;
    on_z += nrm.z() > 0.5 ? 1 : 0;
  }
  EXPECT_EQ(on_x + on_y + on_z, n);
  // Binomial standard deviations are below 0.003; 0.01 is over three of them.
  EXPECT_NEAR(on_x / static_cast<double>(n), 0.08 / 0.14, 0.01);
  EXPECT_NEAR(on_y / static_cast<double>(n), 0.04 / 0.14, 0.01);
  EXPECT_NEAR(on_z / static_cast<double>(n), 0.02 / 0.14, 0.01);
}

TEST(SurfaceSampling, SameSeedSamePointsOtherSeedOthers) {
  const TriangleMesh sphere = test::sphere_mesh(0.05f);
  const PointCloud a = sample_surface(sphere, 500, 42), b = sample_surface(sphere, 500, 42);
  const PointCloud c = sample_surface(sphere, 500, 43);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.nx, b.nx);
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += point(a, i) == point(c, i) ? 1 : 0;
  EXPECT_EQ(same, 0);
  // Fewer samples with the same seed are the first ones of the longer run.
  const PointCloud first = sample_surface(sphere, 10, 42);
  for (std::size_t i = 0; i < first.size(); ++i) EXPECT_EQ(point(first, i), point(a, i)) << i;
  EXPECT_TRUE(sample_surface(sphere, 0, 42).empty());
}

TEST(SurfaceSampling, TheModelCarriesItsSamples) {
  ModelParams params;
  params.surface_points = 321;
  params.surface_seed = 5;
  const TriangleMesh sphere = test::sphere_mesh(0.05f);
  const ObjectModel m = make_object_model(3, "ball", sphere, {}, params);
  ASSERT_EQ(m.surface.size(), 321u);
  EXPECT_EQ(m.surface.x, sample_surface(sphere, 321, 5).x);
  EXPECT_TRUE(m.closed);  // a closed outward mesh
  params.surface_points = 0;
  EXPECT_TRUE(make_object_model(3, "ball", sphere, {}, params).surface.empty());
  params.surface_points = -1;
  expect_error<InvalidArgument>([&] { make_object_model(3, "ball", sphere, {}, params); },
                                {"ModelParams.surface_points", ">= 0", "-1"});
}

TEST(SurfaceSampling, BadMeshesAreNamedErrors) {
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.faces = {{0, 1, 2}};
  expect_error<InvalidArgument>([&] { sample_surface(flat, 10, 1); }, {"sample_surface", "zero area"});
  expect_error<InvalidArgument>([&] { sample_surface(TriangleMesh{}, 10, 1); }, {"sample_surface", "no faces"});
  TriangleMesh out_of_range = flat;
  out_of_range.faces = {{0, 1, 7}};
  expect_error<InvalidArgument>([&] { sample_surface(out_of_range, 10, 1); }, {"face 0", "out of range"});
  TriangleMesh nan = test::box_mesh(Eigen::Vector3f::Constant(0.1f));
  nan.vertices[3].y() = std::nanf("");
  expect_error<InvalidArgument>([&] { sample_surface(nan, 10, 1); }, {"vertex 3", "not finite"});
}

}  // namespace
}  // namespace pose6d::model
