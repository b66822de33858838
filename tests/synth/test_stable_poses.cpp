// Convex hulls, centres of mass and stable resting poses.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/cloud_io.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/stable_poses.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;
using pose6d::test::shared_data;

namespace {

using pose6d::kPi;

// A closed prism (counter-clockwise faces seen from outside) over the polygon `base` (counter-
// clockwise in x-y) from z = 0 to `height`, its top face shifted by `shear` along x.
TriangleMesh sheared_prism(const std::vector<Eigen::Vector2f>& base, float height, float shear) {
  TriangleMesh m;
  const auto n = static_cast<std::uint32_t>(base.size());
  for (const Eigen::Vector2f& p : base) m.vertices.emplace_back(p.x(), p.y(), 0.0f);
  for (const Eigen::Vector2f& p : base) m.vertices.emplace_back(p.x() + shear, p.y(), height);
  for (std::uint32_t k = 1; k + 1 < n; ++k) {
    m.faces.push_back({0, k + 1, k});          // bottom, facing -z
    m.faces.push_back({n, n + k, n + k + 1});  // top, facing +z
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t k1 = (k + 1) % n;
    m.faces.push_back({k, k1, n + k1});
    m.faces.push_back({k, n + k1, n + k});
  }
  return m;
}

}  // namespace

TEST(ConvexHull, RandomCloudIsEnclosedByAClosedHullOfItsOwnPoints) {
  std::vector<Eigen::Vector3d> pts;
  std::uint64_t x = 99;
  auto next = [&x] {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(x >> 11) * 0x1.0p-53 - 0.5;
  };
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(next(), next(), next());
    if (p.norm() < 0.5) pts.push_back(p);  // a ball: many corners
  }
  const ConvexHull hull = convex_hull(pts);
  ASSERT_GE(hull.vertices.size(), 4u);
  // Closed 2-manifold: every directed edge has its twin, V - E + F = 2.
  std::set<std::pair<int, int>> edges;
  for (const auto& f : hull.faces) {
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(edges.insert({f[k], f[(k + 1) % 3]}).second);
  }
  for (const auto& [a, b] : edges) EXPECT_EQ(edges.count({b, a}), 1u);
  EXPECT_EQ(static_cast<long>(hull.vertices.size()) - static_cast<long>(edges.size() / 2) + static_cast<long>(hull.faces.size()), 2);
  // Every input point lies inside or on every face plane.
  for (const auto& f : hull.faces) {
    const Eigen::Vector3d& a = hull.vertices[f[0]];
    const Eigen::Vector3d n = (hull.vertices[f[1]] - a).cross(hull.vertices[f[2]] - a).normalized();
    for (const Eigen::Vector3d& p : pts) EXPECT_LE(n.dot(p - a), 1e-9);
  }
  // Hull corners are input points.
  for (const Eigen::Vector3d& v : hull.vertices) {
    bool found = false;
    for (const Eigen::Vector3d& p : pts) found = found || p == v;
    EXPECT_TRUE(found);
  }
}

TEST(ConvexHull, CubeWithDuplicateAndInteriorPointsHasEightCorners) {
  const TriangleMesh mesh = primitive_mesh(make_cube(0.1));
  std::vector<Eigen::Vector3d> pts;
  for (const Eigen::Vector3f& v : mesh.vertices) pts.push_back(v.cast<double>());  // each corner 3 times
  pts.emplace_back(0.0, 0.0, 0.0);
  pts.emplace_back(0.05, 0.0, 0.0);  // on a face
  const ConvexHull hull = convex_hull(pts);
  EXPECT_EQ(hull.vertices.size(), 8u);
  EXPECT_EQ(hull.faces.size(), 12u);
}

TEST(ConvexHull, DegenerateInputIsAnInvalidArgument) {
  expect_error<InvalidArgument>([] { convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}); }, {"at least 4"});
  expect_error<InvalidArgument>([] { convex_hull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.2, 0}}); }, {"plane"});
  expect_error<InvalidArgument>([] { convex_hull({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}); }, {"line"});
}

TEST(StablePoses, CubeRestsOnSixFacesEquallyLikely) {
  const std::vector<StablePose> poses = stable_poses(primitive_mesh(make_cube(0.07)));
  ASSERT_EQ(poses.size(), 6u);
  std::set<std::tuple<int, int, int>> normals;
  for (const StablePose& p : poses) {
    EXPECT_NEAR(p.probability, 1.0 / 6.0, 1e-9);
    EXPECT_NEAR(p.stability_angle_rad, kPi / 4, 1e-6);  // tilt by 45 degrees about an edge to topple
    EXPECT_NEAR((p.R_rest * p.facet_normal - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-12);
    EXPECT_TRUE(p.R_rest.isUnitary(1e-12));
    normals.insert({static_cast<int>(std::lround(p.facet_normal.x())), static_cast<int>(std::lround(p.facet_normal.y())),
                    static_cast<int>(std::lround(p.facet_normal.z()))});
  }
  EXPECT_EQ(normals.size(), 6u);
}

TEST(StablePoses, CuboidPrefersItsLargestFacesAndTallCylinderItsSide) {
  const std::vector<StablePose> cuboid = stable_poses(primitive_mesh(make_cuboid(0.03, 0.1, 0.06)));
  ASSERT_EQ(cuboid.size(), 6u);
  // Most probable first: lying on the 10 x 6 faces (normal along x), then 3 x 10 (z), then 3 x 6 (y).
  EXPECT_NEAR(std::abs(cuboid[0].facet_normal.x()), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(cuboid[2].facet_normal.z()), 1.0, 1e-9);
  EXPECT_NEAR(std::abs(cuboid[5].facet_normal.y()), 1.0, 1e-9);
  double total = 0.0;
  for (const StablePose& p : cuboid) total += p.probability;
  EXPECT_NEAR(total, 1.0, 1e-12);

  const std::vector<StablePose> cylinder = stable_poses(primitive_mesh(make_cylinder(0.02, 0.08)));
  ASSERT_EQ(cylinder.size(), 66u);  // 2 caps + 64 side facets (stable by 2.8 degrees)
  double on_caps = 0.0;
  for (const StablePose& p : cylinder) {
    if (std::abs(p.facet_normal.z()) > 0.99) on_caps += p.probability;
  }
  EXPECT_GT(on_caps, 0.05);
  EXPECT_LT(on_caps, 0.3);  // a tall cylinder mostly ends up on its side
}

TEST(StablePoses, AFacetTheCentreOfMassOverhangsIsNotStable) {
  // A parallelepiped leaning so far that its centre of mass lies beyond its base: it cannot stand on
  // its bottom (nor its top) face, only on its slanted sides.
  const TriangleMesh leaning = sheared_prism({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 1.0f, 2.0f);
  const Eigen::Vector3d com = mesh_centre_of_mass(leaning);
  EXPECT_NEAR((com - Eigen::Vector3d(1.5, 0.5, 0.5)).norm(), 0.0, 1e-9);
  const std::vector<StablePose> poses = stable_poses(leaning);
  ASSERT_FALSE(poses.empty());
  for (const StablePose& p : poses) EXPECT_LT(std::abs(p.facet_normal.z()), 0.95) << p.facet_normal.transpose();
  // Not leaning: it stands on both.
  const std::vector<StablePose> upright = stable_poses(sheared_prism({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, 1.0f, 0.0f));
  int flat = 0;
  for (const StablePose& p : upright) flat += std::abs(p.facet_normal.z()) > 0.99 ? 1 : 0;
  EXPECT_EQ(flat, 2);
}

TEST(StablePoses, CentreOfMassOfStackedPartsIsTheVolumeWeightedMean) {
  const PrimitiveShape shape = make_two_cuboids(Eigen::Vector3d(0.03, 0.08, 0.05), Eigen::Vector3d(0.08, 0.1, 0.08));
  const TriangleMesh mesh = primitive_mesh(shape);
  const double v_top = 0.03 * 0.08 * 0.05, v_bottom = 0.08 * 0.1 * 0.08;
  const double z = (v_top * shape.parts[0].centre_m.z() + v_bottom * shape.parts[1].centre_m.z()) / (v_top + v_bottom);
  EXPECT_NEAR((mesh_centre_of_mass(mesh) - Eigen::Vector3d(0, 0, z)).norm(), 0.0, 1e-8);
  EXPECT_NEAR(mesh_volume_m3(mesh), v_top + v_bottom, 1e-9);
}

TEST(StablePoses, BadParametersAreNamed) {
  StablePoseParams p;
  p.min_stability_angle_rad = -1;
  expect_error<InvalidArgument>([&p] { stable_poses(primitive_mesh(make_cube(0.05)), p); }, {"min_stability_angle_rad"});
  TriangleMesh flat;
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  flat.faces = {{0, 1, 2}, {1, 3, 2}};
  expect_error<InvalidArgument>([&flat] { stable_poses(flat); }, {"plane"});
}

TEST(StablePoses, TheScannedYcbSugarBoxRestsOnItsSixSides) {
  POSE6D_REQUIRE_DATA();
  // A real scan (8k vertices): its flat sides are many hull triangles of nearly one normal each,
  // merged into one facet apiece; curved corners give no stable facet.
  const TriangleMesh box = io::read_mesh(shared_data("meshes/ycb/004_sugar_box_textured.obj"), 1.0);
  const std::vector<StablePose> poses = stable_poses(box);
  ASSERT_EQ(poses.size(), 6u);
  double total = 0.0;
  for (const StablePose& p : poses) {
    total += p.probability;
    int opposite = 0;
    for (const StablePose& q : poses) opposite += p.facet_normal.dot(q.facet_normal) < -0.99 ? 1 : 0;
    EXPECT_EQ(opposite, 1) << p.facet_normal.transpose();  // three pairs of parallel sides
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  // Lying on a large side is likelier than standing on the small top or bottom.
  EXPECT_LT(std::abs(poses[0].facet_normal.dot(Eigen::Vector3d::UnitZ())), 0.1);
}
