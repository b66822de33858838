// Tabletop arrangements, cameras, and [PointNetGrasp]'s single-object poses.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/scene_layout.hpp"
#include "synth_fixtures.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;

namespace {

using pose6d::kPi;

// Is p (model frame) inside the solid of the shape? Exact: the parts are boxes and true cylinders
// (the meshes are inscribed in them, so this over-approximates the mesh by at most 0.12 % of a
// radius).
bool inside(const PrimitiveShape& shape, const Eigen::Vector3d& p, double shrink) {
  for (const PrimitivePart& part : shape.parts) {
    const Eigen::Vector3d d = p - part.centre_m;
    const Eigen::Vector3d half = 0.5 * part.size_m - Eigen::Vector3d::Constant(shrink);
    if (part.type == PrimitivePart::Type::box) {
      if (std::abs(d.x()) < half.x() && std::abs(d.y()) < half.y() && std::abs(d.z()) < half.z()) return true;
    } else if (std::hypot(d.x(), d.y()) < half.x() && std::abs(d.z()) < half.z()) {
      return true;
    }
  }
  return false;
}

// Points filling the solid: a grid over each part.
std::vector<Eigen::Vector3d> fill(const PrimitiveShape& shape, int n) {
  std::vector<Eigen::Vector3d> pts;
  for (const PrimitivePart& part : shape.parts) {
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= n; ++j) {
        for (int k = 0; k <= n; ++k) {
          const Eigen::Vector3d t(i / static_cast<double>(n) - 0.5, j / static_cast<double>(n) - 0.5, k / static_cast<double>(n) - 0.5);
          const Eigen::Vector3d p = part.centre_m + part.size_m.cwiseProduct(t);
          if (part.type == PrimitivePart::Type::box || std::hypot(t.x(), t.y()) <= 0.5) pts.push_back(p);
        }
      }
    }
  }
  return pts;
}

}  // namespace

TEST(Tabletop, ObjectsRestOnTheTableOnAFacetWithoutInterpenetrating) {
  const std::vector<SynthObject>& models = test::primitive_models(3);
  TabletopParams params;
  params.objects = 7;
  params.area_half_extent_m = 0.14;  // crowded: 7 objects of 9-17 cm
  params.min_gap_m = 0.0;            // touching allowed, overlapping not
  int placed = 0;
  for (int scene = 0; scene < 25; ++scene) {
    const TabletopScene s = make_tabletop_scene(models, params, 42, scene);
    EXPECT_EQ(static_cast<int>(s.objects.size()) + s.left_out, params.objects);
    placed += static_cast<int>(s.objects.size());
    for (const PlacedObject& o : s.objects) {
      const SynthObject& m = models[o.model];
      EXPECT_EQ(o.obj_id, m.obj_id());
      EXPECT_TRUE(is_rotation(o.T_world_obj.linear(), 1e-9));
      // Lowest vertex on the table, and at least three vertices, not on one line, touching it.
      double lowest = INFINITY;
      std::vector<Eigen::Vector3d> contact;
      for (const Eigen::Vector3f& v : m.model->mesh.vertices) lowest = std::min(lowest, (o.T_world_obj * v.cast<double>()).z());
      for (const Eigen::Vector3f& v : m.model->mesh.vertices) {
        const Eigen::Vector3d w = o.T_world_obj * v.cast<double>();
        if (w.z() < lowest + 1e-4) contact.push_back(w);
      }
      EXPECT_NEAR(lowest, 0.0, 1e-4) << m.model->name;
      double area = 0.0;
      for (std::size_t i = 2; i < contact.size(); ++i) {
        area = std::max(area, (contact[1] - contact[0]).cross(contact[i] - contact[0]).norm());
      }
      EXPECT_GT(area, 1e-6) << m.model->name << ": resting on an edge or a point";
      // The centre of mass above the contact area: no part of the object below the table.
      EXPECT_GT((o.T_world_obj * mesh_centre_of_mass(m.model->mesh)).z(), 0.005);
    }
    // No point inside one solid lies inside another (shrunk by 0.2 mm for the meshes' rounding).
    for (std::size_t a = 0; a < s.objects.size(); ++a) {
      const PrimitiveShape& shape_a = *models[s.objects[a].model].primitive;
      const std::vector<Eigen::Vector3d> pts = fill(shape_a, 8);
      for (std::size_t b = 0; b < s.objects.size(); ++b) {
        if (a == b) continue;
        const PrimitiveShape& shape_b = *models[s.objects[b].model].primitive;
        const Eigen::Isometry3d T_b_a = s.objects[b].T_world_obj.inverse() * s.objects[a].T_world_obj;
        int overlapping = 0;
        for (const Eigen::Vector3d& p : pts) overlapping += inside(shape_b, T_b_a * p, 2e-4) ? 1 : 0;
        EXPECT_EQ(overlapping, 0) << "scene " << scene << ": " << shape_a.describe() << " in " << shape_b.describe();
      }
    }
  }
  EXPECT_GT(placed, 25 * 5);  // crowded, but most objects find a place
}

TEST(Tabletop, ArrangementsAreSeededAndUseDistinctModelsFirst) {
  const std::vector<SynthObject>& models = test::primitive_models(3);
  TabletopParams params;
  const TabletopScene a = make_tabletop_scene(models, params, 5, 0);
  const TabletopScene b = make_tabletop_scene(models, params, 5, 0);
  const TabletopScene c = make_tabletop_scene(models, params, 6, 0);
  const TabletopScene d = make_tabletop_scene(models, params, 5, 1);
  ASSERT_EQ(a.objects.size(), 5u);
  ASSERT_EQ(b.objects.size(), 5u);
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].obj_id, b.objects[i].obj_id);
    EXPECT_TRUE(a.objects[i].T_world_obj.isApprox(b.objects[i].T_world_obj, 0.0));
  }
  EXPECT_FALSE(a.objects[0].T_world_obj.isApprox(c.objects[0].T_world_obj, 1e-6));
  EXPECT_FALSE(a.objects[0].T_world_obj.isApprox(d.objects[0].T_world_obj, 1e-6));
  std::set<int> ids;
  for (const PlacedObject& o : a.objects) ids.insert(o.obj_id);
  EXPECT_EQ(ids.size(), 5u);
}

TEST(Tabletop, CameraLooksAtTheObjectsFromTheSampledDistanceAndPitch) {
  const std::vector<SynthObject>& models = test::primitive_models(3);
  TabletopParams params;
  const TabletopScene scene = make_tabletop_scene(models, params, 9, 0);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const PlacedObject& o : scene.objects) mean += o.T_world_obj.translation();
  mean /= static_cast<double>(scene.objects.size());
  double pitch_lo = INFINITY, pitch_hi = -INFINITY;
  for (int im = 0; im < 200; ++im) {
    const Eigen::Isometry3d T = sample_tabletop_camera(scene, params, 9, 0, im);
    ASSERT_TRUE(is_rotation(T.linear(), 1e-9));
    const Eigen::Vector3d forward = T.linear().col(2);
    const Eigen::Vector3d right = T.linear().col(0);
    const Eigen::Vector3d down = T.linear().col(1);
    EXPECT_NEAR(right.z(), 0.0, 1e-12);  // no roll: image rows parallel to the table
    EXPECT_LT(down.z(), 0.0);            // image "down" points down in the world
    const double pitch = std::asin(-forward.z());
    EXPECT_GE(pitch, params.pitch_min_rad - 1e-12);
    EXPECT_LE(pitch, params.pitch_max_rad + 1e-12);
    pitch_lo = std::min(pitch_lo, pitch);
    pitch_hi = std::max(pitch_hi, pitch);
    // The optical axis meets the table within look_at_jitter of the objects' mean, at the sampled distance.
    const double s = -T.translation().z() / forward.z();
    const Eigen::Vector3d hit = T.translation() + s * forward;
    EXPECT_NEAR(hit.z(), 0.0, 1e-12);
    EXPECT_LE((hit - Eigen::Vector3d(mean.x(), mean.y(), 0.0)).norm(), params.look_at_jitter_m + 1e-9);
    EXPECT_GE(s, params.distance_min_m - 1e-9);
    EXPECT_LE(s, params.distance_max_m + 1e-9);
    EXPECT_NEAR(T.translation().z(), s * std::sin(pitch), 1e-9);  // height = distance sin(pitch)
    // The table in the camera frame: world points on z = 0 satisfy the plane equation.
    const SupportPlane plane = table_in_camera(T);
    const Eigen::Vector3d p_cam = T.inverse() * Eigen::Vector3d(0.3, -0.2, 0.0);
    EXPECT_NEAR(plane.normal.dot(p_cam) + plane.offset_m, 0.0, 1e-12);
  }
  EXPECT_LT(pitch_lo, params.pitch_min_rad + 0.1);  // the whole range is used
  EXPECT_GT(pitch_hi, params.pitch_max_rad - 0.1);
  // Different images, different cameras; same arguments, same camera.
  EXPECT_FALSE(sample_tabletop_camera(scene, params, 9, 0, 0).isApprox(sample_tabletop_camera(scene, params, 9, 0, 1)));
  EXPECT_TRUE(sample_tabletop_camera(scene, params, 9, 0, 3).isApprox(sample_tabletop_camera(scene, params, 9, 0, 3), 0.0));
}

TEST(SingleLayout, PosesFollowPointNetGraspRangesAndTableC2) {
  const std::vector<SynthObject>& models = test::primitive_models(3);
  const CameraIntrinsics camera;
  SingleParams params;
  for (const SynthObject& m : models) {
    const EulerRange r = table_c2_rotation_range(m.primitive->kind);
    for (int im = 0; im < 60; ++im) {
      const Eigen::Isometry3d T = sample_single_pose(m, camera, params, 1, 0, im);
      const Eigen::Vector3d t = T.translation();
      EXPECT_TRUE(t.x() >= -0.5 && t.x() <= 0.5 && t.y() >= -0.5 && t.y() <= 0.5 && t.z() >= 0.6 && t.z() <= 1.0) << t.transpose();
      const double u = camera.fx * t.x() / t.z() + camera.cx, v = camera.fy * t.y() / t.z() + camera.cy;
      EXPECT_TRUE(u >= 0 && u <= camera.width - 1 && v >= 0 && v <= camera.height - 1);
      const EulerXYZ e = euler_xyz_from_rotation(T.linear());
      EXPECT_GE(e.phi, r.phi_min - 1e-9);
      EXPECT_LE(e.phi, r.phi_max + 1e-9);
      EXPECT_GE(e.theta, r.theta_min - 1e-9);
      EXPECT_LE(e.theta, r.theta_max + 1e-9);
      EXPECT_GE(e.psi, r.psi_min - 1e-9);
      EXPECT_LE(e.psi, r.psi_max + 1e-9);
    }
  }
  // Without the in-view requirement the whole X-Y range of [PointNetGrasp] is used.
  params.require_in_view = false;
  double x_max = 0.0;
  for (int im = 0; im < 200; ++im) x_max = std::max(x_max, sample_single_pose(models[0], camera, params, 1, 0, im).translation().x());
  EXPECT_GT(x_max, 0.45);
}

TEST(SingleLayout, TheTopViewLooksDownAtTheObjectWithTableC2AnglesInTheWorld) {
  const std::vector<SynthObject>& models = test::primitive_models(3);
  SingleParams params;
  params.top_view = true;
  const Eigen::Matrix3d Rx_pi = Eigen::Vector3d(1, -1, -1).asDiagonal();
  EXPECT_TRUE(single_top_view_world_from_camera().linear().isApprox(Rx_pi, 1e-15));
  for (const SynthObject& m : models) {
    const EulerRange r = table_c2_rotation_range(m.primitive->kind);
    for (int im = 0; im < 30; ++im) {
      const Eigen::Isometry3d T = sample_single_pose(m, CameraIntrinsics{}, params, 1, 0, im);
      // The same draw as without the top view, turned by Rx(pi): the position is kept.
      SingleParams below = params;
      below.top_view = false;
      const Eigen::Isometry3d U = sample_single_pose(m, CameraIntrinsics{}, below, 1, 0, im);
      EXPECT_TRUE(T.translation().isApprox(U.translation(), 1e-15));
      EXPECT_TRUE(T.linear().isApprox(Rx_pi * U.linear(), 1e-12));
      const EulerXYZ e = euler_xyz_from_rotation(Rx_pi * T.linear());
      EXPECT_GE(e.phi, r.phi_min - 1e-9);
      EXPECT_LE(e.phi, r.phi_max + 1e-9);
      EXPECT_LE(std::abs(e.theta), 0.7854 + 1e-4);
      // Up to 45 degrees of tilt about y, the object's up points towards the camera (negative z).
      if (std::abs(e.phi) <= 0.7854 + 1e-9) {
        EXPECT_LT(T.linear()(2, 2), -0.49);
      }
    }
  }
}

TEST(SingleLayout, AModelThatIsNoPrimitiveGetsAnyRotation) {
  SynthObject m = test::primitive_models(3)[0];
  m.primitive.reset();
  double max_angle = 0.0;
  for (int im = 0; im < 100; ++im) {
    const Eigen::Isometry3d T = sample_single_pose(m, CameraIntrinsics{}, SingleParams{}, 2, 0, im);
    max_angle = std::max(max_angle, Eigen::AngleAxisd(T.linear()).angle());
  }
  EXPECT_GT(max_angle, 2.5);  // far beyond Table C.2's ranges
}

TEST(Layout, BadParametersAreNamedInvalidArguments) {
  const std::vector<SynthObject>& models = test::primitive_models(3);
  TabletopParams p;
  p.objects = 0;
  expect_error<InvalidArgument>([&] { make_tabletop_scene(models, p, 0, 0); }, {"objects"});
  p = TabletopParams{};
  p.pitch_max_rad = kPi / 2;
  expect_error<InvalidArgument>([&] { make_tabletop_scene(models, p, 0, 0); }, {"pitch"});
  p = TabletopParams{};
  p.distance_min_m = 2.0;
  expect_error<InvalidArgument>([&] { make_tabletop_scene(models, p, 0, 0); }, {"distance_min_m"});
  expect_error<InvalidArgument>([] { make_tabletop_scene({}, TabletopParams{}, 0, 0); }, {"no models"});
  SingleParams s;
  s.z_min_m = -1;
  expect_error<InvalidArgument>([&] { sample_single_pose(models[0], CameraIntrinsics{}, s, 0, 0, 0); }, {"z_min_m"});
  s = SingleParams{};
  s.x_min_m = 5.0;  // nothing in view from there
  s.x_max_m = 6.0;
  s.max_tries = 10;
  expect_error<InvalidArgument>([&] { sample_single_pose(models[0], CameraIntrinsics{}, s, 0, 0, 0); }, {"in view"});
}
