// [PointNetGrasp]'s primitives: Table C.1 sizes, exact geometry, the model frame, declared symmetries.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/model/model_database.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/stable_poses.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;
using pose6d::test::shared_data;

namespace {

using pose6d::kPi;

struct Box3 {
  Eigen::Vector3d lo, hi;
};

Box3 bounds(const TriangleMesh& mesh) {
  Box3 b{Eigen::Vector3d::Constant(INFINITY), Eigen::Vector3d::Constant(-INFINITY)};
  for (const Eigen::Vector3f& v : mesh.vertices) {
    b.lo = b.lo.cwiseMin(v.cast<double>());
    b.hi = b.hi.cwiseMax(v.cast<double>());
  }
  return b;
}


// Largest distance from a transformed vertex to the nearest vertex of the mesh.
double vertex_mismatch(const TriangleMesh& mesh, const Eigen::Isometry3d& S) {
  double worst = 0.0;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const Eigen::Vector3d p = S * v.cast<double>();
    double best = INFINITY;
    for (const Eigen::Vector3f& w : mesh.vertices) best = std::min(best, (p - w.cast<double>()).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

std::vector<PrimitiveShape> samples_of_every_kind(int seeds) {
  std::vector<PrimitiveShape> shapes;
  for (int seed = 0; seed < seeds; ++seed) {
    for (PrimitiveKind k : kPrimitiveKinds) shapes.push_back(sample_primitive(k, static_cast<std::uint64_t>(seed)));
  }
  return shapes;
}

bool in_cm(double metres, double lo_cm, double hi_cm) { return metres >= lo_cm * 0.01 - 1e-9 && metres <= hi_cm * 0.01 + 1e-9; }

}  // namespace

TEST(Primitives, SampledSizesAreWithinTableC1) {
  std::map<PrimitiveKind, std::set<std::string>> rows_seen;
  for (int seed = 0; seed < 60; ++seed) {
    for (PrimitiveKind kind : kPrimitiveKinds) {
      const PrimitiveShape s = sample_primitive(kind, static_cast<std::uint64_t>(seed));
      ASSERT_EQ(s.kind, kind);
      const auto& p = s.parts;
      switch (kind) {
        case PrimitiveKind::cube:
          ASSERT_EQ(p.size(), 1u);
          EXPECT_TRUE(in_cm(p[0].size_m.x(), 5, 10)) << p[0].size_m.x();
          EXPECT_EQ(p[0].size_m.x(), p[0].size_m.y());
          EXPECT_EQ(p[0].size_m.x(), p[0].size_m.z());
          break;
        case PrimitiveKind::cuboid:
          ASSERT_EQ(p.size(), 1u);
          EXPECT_TRUE(in_cm(p[0].size_m.x(), 3, 5) && in_cm(p[0].size_m.y(), 6, 10) && in_cm(p[0].size_m.z(), 4, 8))
              << s.describe();
          break;
        case PrimitiveKind::cylinder:
          ASSERT_EQ(p.size(), 1u);
          EXPECT_TRUE(in_cm(0.5 * p[0].size_m.x(), 2, 4) && in_cm(p[0].size_m.z(), 4, 8)) << s.describe();
          break;
        case PrimitiveKind::i_beam: {
          ASSERT_EQ(p.size(), 3u);  // two flanges, a web
          const Eigen::Vector3d box = s.bbox_size_m();
          EXPECT_TRUE(in_cm(box.x(), 8, 10) && in_cm(box.y(), 8, 10) && in_cm(box.z(), 8, 10)) << s.describe();
          EXPECT_TRUE(in_cm(p[2].size_m.y(), 1, 3)) << "web " << s.describe();
          EXPECT_TRUE(in_cm(p[0].size_m.z(), 1, 3)) << "flange " << s.describe();
          break;
        }
        default: {
          ASSERT_EQ(p.size(), 2u);
          auto cm = [](const Eigen::Vector3d& v) { return (v * 100.0).array().round().matrix().eval(); };
          const Eigen::Vector3d top = cm(p[0].size_m), bottom = cm(p[1].size_m);
          char row[256];
          if (kind == PrimitiveKind::two_cuboids) {
            std::snprintf(row, sizeof row, "(%g,%g,%g)+(%g,%g,%g)", top.x(), top.y(), top.z(), bottom.x(), bottom.y(), bottom.z());
          } else if (kind == PrimitiveKind::two_cylinders) {
            std::snprintf(row, sizeof row, "(%g,%g)+(%g,%g)", top.x() / 2, top.z(), bottom.x() / 2, bottom.z());
          } else {
            std::snprintf(row, sizeof row, "(%g,%g)+(%g,%g,%g)", top.x() / 2, top.z(), bottom.x(), bottom.y(), bottom.z());
          }
          rows_seen[kind].insert(row);
        }
      }
    }
  }
  // Table C.1's rows, and over 60 draws every one of them.
  EXPECT_EQ(rows_seen[PrimitiveKind::two_cuboids],
            (std::set<std::string>{"(3,8,5)+(8,10,8)", "(4,6,8)+(7,9,9)", "(2,7,3)+(10,7,9)"}));
  EXPECT_EQ(rows_seen[PrimitiveKind::two_cylinders], (std::set<std::string>{"(2,7)+(4,8)", "(3,6)+(5,10)"}));
  EXPECT_EQ(rows_seen[PrimitiveKind::cuboid_cylinder], (std::set<std::string>{"(2,7)+(8,10,8)", "(3,6)+(7,9,9)"}));
}

TEST(Primitives, SamplingIsSeededAndRoundedToTenthsOfMillimetres) {
  const PrimitiveShape a = sample_primitive(PrimitiveKind::cuboid, 11);
  const PrimitiveShape b = sample_primitive(PrimitiveKind::cuboid, 11);
  const PrimitiveShape c = sample_primitive(PrimitiveKind::cuboid, 12);
  EXPECT_EQ(a.parts[0].size_m, b.parts[0].size_m);
  EXPECT_NE(a.parts[0].size_m, c.parts[0].size_m);
  for (int i = 0; i < 3; ++i) {
    const double tenths = a.parts[0].size_m[i] * 1e4;
    EXPECT_NEAR(tenths, std::round(tenths), 1e-6);
  }
}

TEST(Primitives, CubeMeshHasExactVolumeBoundingBoxAndOutwardFaces) {
  const double side = 0.08;
  const PrimitiveShape cube = make_cube(side);
  const TriangleMesh mesh = primitive_mesh(cube);
  EXPECT_EQ(mesh.vertices.size(), 24u);  // four per face, each face keeps its normal
  EXPECT_EQ(mesh.faces.size(), 12u);
  EXPECT_EQ(mesh.normals.size(), mesh.vertices.size());
  const float h = static_cast<float>(side / 2);
  const Box3 b = bounds(mesh);
  EXPECT_EQ(b.lo, Eigen::Vector3d::Constant(-h));
  EXPECT_EQ(b.hi, Eigen::Vector3d::Constant(h));
  const double exact = std::pow(2.0 * h, 3);  // of the float corners
  EXPECT_NEAR(mesh_volume_m3(mesh), exact, 1e-15);  // positive: counter-clockwise from outside
  EXPECT_NEAR(cube.volume_m3(), side * side * side, 1e-18);
  // Each face's normal points away from the centre, and its triangles wind that way.
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), bb = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (bb - a).cross(c - a).normalized();
    EXPECT_GT(n.dot((a + bb + c) / 3.0), 0.0);
    EXPECT_NEAR((n - mesh.normals[f[0]].cast<double>()).norm(), 0.0, 1e-6);
  }
  // The grasp point (origin) is the centre of the bounding box, and of mass.
  EXPECT_NEAR(mesh_centre_of_mass(mesh).norm(), 0.0, 1e-9);
}

TEST(Primitives, CylinderMeshIsTheInscribedPrism) {
  const double r = 0.03, hgt = 0.07;
  PrimitiveMeshParams params;
  params.cylinder_segments = 32;
  const TriangleMesh mesh = primitive_mesh(make_cylinder(r, hgt), params);
  // A regular 32-gon prism: area n/2 r^2 sin(2 pi / n).
  const double prism = 16.0 * r * r * std::sin(2.0 * kPi / 32.0) * hgt;
  EXPECT_NEAR(mesh_volume_m3(mesh), prism, prism * 1e-6);
  EXPECT_LT(mesh_volume_m3(mesh), kPi * r * r * hgt);
  const Box3 b = bounds(mesh);
  EXPECT_NEAR(b.hi.z() - b.lo.z(), hgt, 1e-7);
  EXPECT_NEAR(b.hi.x(), r, 1e-7);
  EXPECT_NEAR(b.lo.x(), -r, 1e-7);
  for (const Eigen::Vector3f& v : mesh.vertices) {
    const double radial = std::hypot(v.x(), v.y());
    EXPECT_TRUE(std::abs(radial - r) < 1e-7 || radial < 1e-12) << radial;  // ring or cap centre
  }
}

TEST(Primitives, EveryKindIsCentredOnItsBoundingBoxWithStackedPartsTouching) {
  for (const PrimitiveShape& s : samples_of_every_kind(5)) {
    const TriangleMesh mesh = primitive_mesh(s);
    const Box3 b = bounds(mesh);
    EXPECT_NEAR(((b.lo + b.hi) / 2).norm(), 0.0, 1e-7) << s.describe();
    EXPECT_NEAR((b.hi - b.lo - s.bbox_size_m()).norm(), 0.0, 1e-7) << s.describe();
    EXPECT_NEAR(mesh_volume_m3(mesh), s.volume_m3(), 0.01 * s.volume_m3()) << s.describe();  // cylinders: 0.16 %
    if (s.parts.size() == 2) {
      // Top part standing on the bottom one, centred on the vertical axis.
      const PrimitivePart& top = s.parts[0];
      const PrimitivePart& bottom = s.parts[1];
      EXPECT_NEAR(top.centre_m.z() - top.size_m.z() / 2, bottom.centre_m.z() + bottom.size_m.z() / 2, 1e-12);
      EXPECT_EQ(top.centre_m.head<2>(), Eigen::Vector2d::Zero());
      EXPECT_EQ(bottom.centre_m.head<2>(), Eigen::Vector2d::Zero());
      EXPECT_LE(top.size_m.x(), bottom.size_m.x());
      EXPECT_LE(top.size_m.y(), bottom.size_m.y());
    }
  }
}

TEST(Primitives, DeclaredDiscreteSymmetriesMapEveryVertexOntoAVertex) {
  for (const PrimitiveShape& s : samples_of_every_kind(3)) {
    const TriangleMesh mesh = primitive_mesh(s);
    const model::Symmetries sym = primitive_symmetries(s);
    for (const Eigen::Isometry3d& S : sym.discrete) {
      EXPECT_LT(vertex_mismatch(mesh, S), 1e-6) << s.describe() << "\n" << S.matrix();
    }
  }
}

TEST(Primitives, DeclaredSymmetriesAreAllTheCubeGroupRotationsThatLeaveTheMeshInvariant) {
  // Every rotation mapping the axes onto the axes: invariant exactly when declared (or, for a
  // continuous axis z, when it is a flip combined with a rotation about z).
  std::vector<Eigen::Matrix3d> group;
  for (int p = 0; p < 6; ++p) {
    for (int signs = 0; signs < 8; ++signs) {
      static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int row = 0; row < 3; ++row) R(row, perms[p][row]) = (signs >> row) & 1 ? -1.0 : 1.0;
      if (R.determinant() > 0) group.push_back(R);
    }
  }
  ASSERT_EQ(group.size(), 24u);
  const std::map<PrimitiveKind, std::pair<std::size_t, std::size_t>> expected_counts = {
      {PrimitiveKind::cube, {23, 0}},          {PrimitiveKind::cuboid, {3, 0}},      {PrimitiveKind::cylinder, {1, 1}},
      {PrimitiveKind::i_beam, {3, 0}},         {PrimitiveKind::two_cuboids, {1, 0}}, {PrimitiveKind::two_cylinders, {0, 1}},
      {PrimitiveKind::cuboid_cylinder, {1, 0}}};
  for (const PrimitiveShape& s : samples_of_every_kind(3)) {
    const model::Symmetries sym = primitive_symmetries(s);
    const auto [discrete, continuous] = expected_counts.at(s.kind);
    EXPECT_EQ(sym.discrete.size(), discrete) << s.describe();
    ASSERT_EQ(sym.continuous.size(), continuous) << s.describe();
    const TriangleMesh mesh = primitive_mesh(s);
    for (const Eigen::Matrix3d& R : group) {
      if (R.isIdentity()) continue;
      Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
      S.linear() = R;
      const bool invariant = vertex_mismatch(mesh, S) < 1e-6;
      bool declared = false;
      for (const Eigen::Isometry3d& D : sym.discrete) declared = declared || D.linear().isApprox(R);
      if (continuous == 1) {
        // Rotations about z are covered by the continuous symmetry, flips (z -> -z) by the discrete
        // one combined with them; rotations tilting the axis are no symmetry.
        if (R(2, 2) == 1.0) continue;
        declared = R(2, 2) == -1.0 && !sym.discrete.empty();
      }
      EXPECT_EQ(invariant, declared) << s.describe() << "\n" << R;
    }
  }
}

TEST(Primitives, ContinuousSymmetryKeepsEveryVertexOnTheSurface) {
  PrimitiveMeshParams params;
  params.cylinder_segments = 32;
  const double max_step = 2.0 * kPi / 32.0;
  for (PrimitiveKind kind : {PrimitiveKind::cylinder, PrimitiveKind::two_cylinders}) {
    const PrimitiveShape s = sample_primitive(kind, 4);
    const TriangleMesh mesh = primitive_mesh(s, params);
    const model::Symmetries sym = primitive_symmetries(s);
    ASSERT_EQ(sym.continuous.size(), 1u);
    EXPECT_EQ(sym.continuous[0].axis, Eigen::Vector3d::UnitZ());
    EXPECT_EQ(sym.continuous[0].offset, Eigen::Vector3d::Zero());
    double r_max = 0.0;
    for (const PrimitivePart& p : s.parts) r_max = std::max(r_max, p.size_m.x() / 2);
    const double sagitta = r_max * (1.0 - std::cos(kPi / 32.0));  // the polygon's distance to its circle
    for (double angle : {0.1, 0.77, 1.5, 2.9, -2.2}) {
      Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
      S.linear() = Eigen::AngleAxisd(angle, sym.continuous[0].axis).toRotationMatrix();
      double worst = 0.0;
      for (const Eigen::Vector3f& v : mesh.vertices) worst = std::max(worst, test::distance_to_mesh(mesh, S * v.cast<double>()));
      EXPECT_LE(worst, sagitta + 1e-7) << s.describe() << " angle " << angle;
    }
    // Rotations by a whole number of polygon steps map vertices exactly onto vertices; the
    // rotation by half a step (the worst case) moves the ring vertices off them.
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::AngleAxisd(3 * max_step, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT(vertex_mismatch(mesh, step), 1e-6);
    step.linear() = Eigen::AngleAxisd(0.5 * max_step, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_GT(vertex_mismatch(mesh, step), 1e-4);
    // A rotation about another axis is no symmetry: vertices leave the surface.
    Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
    tilt.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
    double worst = 0.0;
    for (const Eigen::Vector3f& v : mesh.vertices) worst = std::max(worst, test::distance_to_mesh(mesh, tilt * v.cast<double>()));
    EXPECT_GT(worst, 10 * sagitta);
  }
}

TEST(Primitives, TableC2RotationRanges) {
  const double deg = kPi / 180.0;
  const EulerRange cube = table_c2_rotation_range(PrimitiveKind::cube);
  EXPECT_DOUBLE_EQ(cube.phi_min, -45 * deg);
  EXPECT_DOUBLE_EQ(cube.psi_max, 45 * deg);
  const EulerRange cylinder = table_c2_rotation_range(PrimitiveKind::cylinder);
  EXPECT_EQ(cylinder.phi_min, 0.0);
  EXPECT_EQ(cylinder.phi_max, 0.0);
  EXPECT_DOUBLE_EQ(cylinder.theta_max, 45 * deg);
  for (PrimitiveKind k : {PrimitiveKind::cuboid, PrimitiveKind::i_beam, PrimitiveKind::two_cuboids,
                          PrimitiveKind::two_cylinders, PrimitiveKind::cuboid_cylinder}) {
    const EulerRange r = table_c2_rotation_range(k);
    EXPECT_DOUBLE_EQ(r.phi_min, -90 * deg);
    EXPECT_DOUBLE_EQ(r.phi_max, 90 * deg);
    EXPECT_DOUBLE_EQ(r.theta_min, -45 * deg);
    EXPECT_DOUBLE_EQ(r.psi_max, 45 * deg);
  }
}

TEST(Primitives, BadSizesAreNamedInvalidArguments) {
  expect_error<InvalidArgument>([] { make_cube(-0.05); }, {"cube side"});
  expect_error<InvalidArgument>([] { make_cuboid(0.03, std::nan(""), 0.04); }, {"cuboid width"});
  expect_error<InvalidArgument>([] { make_cylinder(0.02, 0.0); }, {"cylinder height"});
  expect_error<InvalidArgument>([] { make_i_beam(0.09, 0.08, 0.09, 0.08, 0.02); }, {"web"});
  expect_error<InvalidArgument>([] { make_i_beam(0.09, 0.08, 0.09, 0.02, 0.05); }, {"flange"});
  expect_error<InvalidArgument>([] { make_two_cuboids(Eigen::Vector3d(0.03, -1, 0.05), Eigen::Vector3d(0.08, 0.1, 0.08)); },
                                {"top cuboid width"});
  PrimitiveMeshParams bad;
  bad.cylinder_segments = 30;
  expect_error<InvalidArgument>([&bad] { primitive_mesh(make_cylinder(0.02, 0.05), bad); }, {"cylinder_segments"});
}

TEST(ModelInfo, DiameterAndBoxAsTheBopToolkitComputesThem) {
  const TriangleMesh cube = primitive_mesh(make_cube(0.06));
  const io::ModelInfo info = model::model_info(model::make_object_model(1, "cube", cube));
  EXPECT_NEAR(info.diameter, 0.06 * std::sqrt(3.0), 1e-8);  // the space diagonal, between vertices
  EXPECT_NEAR((info.min - Eigen::Vector3d::Constant(-0.03)).norm(), 0.0, 1e-8);
  EXPECT_NEAR((info.size - Eigen::Vector3d::Constant(0.06)).norm(), 0.0, 1e-8);
  // The pruned search agrees with the brute-force maximum on a cloud with no structure.
  TriangleMesh cloud;
  std::uint64_t x = 12345;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) {
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      p[k] = static_cast<float>((x >> 40) % 100000) * 1e-6f * (k == 0 ? 3.0f : 1.0f);
    }
    cloud.vertices.push_back(p);
  }
  double brute = 0.0;
  for (std::size_t i = 0; i < cloud.vertices.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      brute = std::max(brute, (cloud.vertices[i].cast<double>() - cloud.vertices[j].cast<double>()).norm());
    }
  }
  EXPECT_DOUBLE_EQ(model::mesh_diameter(cloud), brute);
}

TEST(ModelInfo, LmoDiametersMatchTheBopModelsInfo) {
  POSE6D_REQUIRE_DATA();
  const std::map<int, io::ModelInfo> bop = io::read_models_info(shared_data("lmo/models/models_info.json"));
  model::ModelDatabaseParams params;  // BOP models: mm
  const std::vector<SynthObject> models = make_synth_objects(model::load_model_directory(shared_data("lmo/models"), params));
  ASSERT_EQ(models.size(), 8u);
  for (const SynthObject& o : models) {
    const model::ObjectModel& m = *o.model;
    const io::ModelInfo& ref = bop.at(m.obj_id);
    EXPECT_NEAR(m.diameter_m, ref.diameter, 2e-5) << "obj " << m.obj_id;  // 0.02 mm: the file's rounding
    EXPECT_NEAR((m.bbox_min - ref.min).norm(), 0.0, 2e-5) << "obj " << m.obj_id;
    EXPECT_NEAR((m.bbox_size - ref.size).norm(), 0.0, 2e-5) << "obj " << m.obj_id;
    // The eggbox and the glue keep their declared symmetries.
    EXPECT_EQ(m.symmetries.discrete.size(), ref.symmetries_discrete.size()) << "obj " << m.obj_id;
    EXPECT_FALSE(o.stable_poses.empty()) << "obj " << m.obj_id;
  }
}

TEST(PrimitiveObjects, ModelsBuiltFromTheMeshesInMemory) {
  const std::vector<SynthObject> objects = make_primitive_objects(5);
  ASSERT_EQ(objects.size(), 7u);
  const model::ModelDatabase db = database_of(objects);
  EXPECT_EQ(db.ids(), (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  for (const SynthObject& o : objects) {
    const model::ObjectModel& m = *o.model;
    EXPECT_EQ(&db.at(m.obj_id), &m) << m.name;  // shared, not copied
    ASSERT_TRUE(o.primitive) << m.name;
    EXPECT_EQ(m.name, primitive_name(o.primitive->kind));
    EXPECT_TRUE(m.closed) << m.name;
    EXPECT_EQ(m.eval_points.size(), m.mesh.vertices.size()) << m.name;
    EXPECT_EQ(m.surface.size(), 2048u) << m.name;
    EXPECT_EQ(m.bbox_size, o.primitive->bbox_size_m()) << m.name;  // the shape's exact box
    EXPECT_FALSE(o.stable_poses.empty()) << m.name;
    // The symmetry transforms: the identity, then the declared discrete ones (box-like shapes) or
    // 315 rotations about z per discrete element (shapes of cylinders).
    const model::Symmetries declared = primitive_symmetries(*o.primitive);
    const std::size_t expected = declared.continuous.empty() ? 1 + declared.discrete.size() : 315 * (1 + declared.discrete.size());
    EXPECT_EQ(m.symmetry_transforms.size(), expected) << m.name;
    EXPECT_TRUE(m.symmetric()) << m.name;  // every primitive has a symmetry
  }
  EXPECT_EQ(db.at(1).symmetry_transforms.size(), 24u);   // the cube group
  EXPECT_EQ(db.at(3).symmetry_transforms.size(), 630u);  // the cylinder: about z, and flipped
  expect_error<InvalidArgument>([] {
    PrimitiveSetParams none;
    none.variants = 0;
    make_primitive_objects(1, none);
  }, {"variants"});
}
