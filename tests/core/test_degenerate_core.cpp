// Degenerate values of the core types, fed to every stage that consumes them: a camera
// with zero focal length, a pose whose R is not orthonormal, a model with zero faces, point sets
// that are identical, collinear or not finite in the geometry stage. Each gets an InvalidArgument
// naming the input, or a documented result; docs/reliability.md lists the messages.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/core/transform.hpp"
#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/evaluate/vsd.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/geometry/kdtree.hpp"
#include "pose6d/geometry/voxel_grid.hpp"
#include "pose6d/refine/pose_filter.hpp"
#include "pose6d/synth/gt_info.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/sensor.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::refine;
using namespace pose6d::geometry;
using pose6d::test::expect_error;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A pose 0.6 m in front of the camera.
Eigen::Isometry3d in_front() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.01, -0.02, 0.6);
  return T;
}

TriangleMesh cube_mesh() { return synth::primitive_mesh(synth::make_cube(0.05)); }

}  // namespace

TEST(DegenerateCore, ZeroFocalLengthIsANamedErrorEverywhereACameraProjects) {
  for (const auto& [field, value] : std::vector<std::pair<std::string, double>>{
           {"fx", 0.0}, {"fy", 0.0}, {"fx", -617.3}, {"fy", kNaN}, {"fx", std::numeric_limits<double>::infinity()}}) {
    SCOPED_TRACE(field + " = " + std::to_string(value));
    CameraIntrinsics camera;
    (field == "fx" ? camera.fx : camera.fy) = value;
    const std::string message = "camera intrinsics: " + field + " must be finite and > 0, got " + std::to_string(value);
    expect_error<InvalidArgument>([&] { camera.validate(); }, {message});
    const DepthImage depth(640, 480, 1, 1000);
    expect_error<InvalidArgument>([&] { depth_to_cloud(depth, camera); }, {message});
    PointCloud points;
    expect_error<InvalidArgument>([&] { depth_to_points(depth, camera, {}, points); }, {message});
    expect_error<InvalidArgument>([&] { cloud_to_depth(PointCloud{}, camera); }, {message});
    const TriangleMesh mesh = cube_mesh();
    synth::Renderer renderer;
    Image<float> rendered;
    expect_error<InvalidArgument>([&] { renderer.render_depth(camera, {&mesh, in_front(), std::nullopt}, rendered); },
                                  {message});
    synth::SensorParams d435;
    d435.kind = synth::SensorKind::d435;
    const Image<float> exact(640, 480, 1, 1.0f);
    expect_error<InvalidArgument>([&] { synth::simulate_sensor(exact, camera, d435, 1); }, {message});
    synth::GtInfoCalculator gt_info;
    std::vector<io::GtInfo> info;
    expect_error<InvalidArgument>([&] { gt_info.compute(camera, {{&mesh, in_front(), std::nullopt}}, depth, info); },
                                  {message});
  }
}

TEST(DegenerateCore, NonOrthonormalRotationIsRefusedWhereARotationIsRequired) {
  const Eigen::Matrix3d scaled = 1.01 * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d sheared = Eigen::Matrix3d::Identity();
  sheared(0, 1) = 0.05;
  const Eigen::Matrix3d reflection = Eigen::Vector3d(1, 1, -1).asDiagonal();
  const Eigen::Matrix3d not_finite = Eigen::Matrix3d::Constant(kNaN);
  for (const Eigen::Matrix3d& R : {scaled, sheared, reflection, not_finite}) {
    EXPECT_FALSE(is_rotation(R));
    expect_error<InvalidArgument>([&] { make_isometry(R, Eigen::Vector3d::Zero()); },
                                  {"make_isometry: R is not a rotation (orthonormal, det +1)"});
    expect_error<InvalidArgument>([&] { euler_xyz_from_rotation(R); },
                                  {"euler_xyz_from_rotation: matrix is not a rotation (orthonormal, det +1)"});
    expect_error<InvalidArgument>([&] { quaternion_from_rotation(R); },
                                  {"quaternion_from_rotation: matrix is not a rotation (orthonormal, det +1)"});
    Eigen::Isometry3d T = in_front();
    T.linear() = R;
    MovingAveragePoseFilter filter;
    expect_error<InvalidArgument>([&] { filter.add(T); },
                                  {"MovingAveragePoseFilter::add: pose must have a rotation and a finite translation"});
    const TriangleMesh mesh = cube_mesh();
    synth::Renderer renderer;
    Image<float> depth;
    expect_error<InvalidArgument>([&] { renderer.render_depth(CameraIntrinsics{}, {&mesh, T, std::nullopt}, depth); },
                                  {"Renderer: object 0: T_cam_obj's"});
  }
  // The repair is explicit: nearest_rotation (and it refuses what cannot be repaired).
  EXPECT_TRUE(is_rotation(nearest_rotation(sheared)));
  EXPECT_TRUE(is_rotation(nearest_rotation(scaled)));
  expect_error<InvalidArgument>([&] { nearest_rotation(not_finite); },
                                {"nearest_rotation: matrix has non-finite entries"});
  expect_error<InvalidArgument>([&] { rotation_from_quaternion(Eigen::Vector4d::Zero()); },
                                {"rotation_from_quaternion: quaternion must have finite, non-zero norm"});
  expect_error<InvalidArgument>([&] { average_poses(std::deque<Eigen::Isometry3d>{}); }, {"average_poses: no poses"});

  // The pose errors use an estimate's R as it is, as the BOP toolkit does (documented in
  // pose_error.hpp: BOP results are not orthonormal to their last digits): ADD of 2 R against R is
  // the mean distance of the model points from the origin, exactly.
  const std::vector<Eigen::Vector3d> points{{0.1, 0, 0}, {0, 0.2, 0}, {0, 0, -0.3}};
  const model::ObjectModel point_model = model::make_point_model(points, 0.5);
  Eigen::Isometry3d doubled = in_front();
  doubled.linear() *= 2.0;
  EXPECT_NEAR(evaluate::add_error(doubled, in_front(), point_model), 0.2, 1e-12);
  // The rotation distance of such a pair is a finite angle in [0, pi] (from R_a^T R_b as given).
  const double angle = rotation_distance(doubled, in_front());
  EXPECT_TRUE(angle >= 0.0 && angle <= M_PI) << angle;
}

TEST(DegenerateCore, ModelWithZeroFacesDrawsNothingAndIsRefusedAsADatasetModel) {
  TriangleMesh no_faces = cube_mesh();
  no_faces.faces.clear();
  no_faces.normals.clear();
  expect_error<InvalidArgument>([&] { model::make_object_model(1, "flat", no_faces); },
                                {"model 1 (flat): mesh has no faces"});
  const TriangleMesh nothing;
  expect_error<InvalidArgument>([&] { model::make_object_model(2, "empty", nothing); },
                                {"model 2 (empty): mesh has no faces"});

  // The renderer draws nothing for it (and for a mesh without vertices), beside a real object.
  const CameraIntrinsics camera;
  const TriangleMesh cube = cube_mesh();
  synth::Renderer renderer;
  synth::RenderedFrame frame;
  for (const TriangleMesh* mesh : {static_cast<const TriangleMesh*>(&no_faces), &nothing}) {
    renderer.render(camera, {{mesh, in_front(), std::nullopt}, {&cube, in_front(), std::nullopt}}, std::nullopt, frame);
    int object0 = 0, object1 = 0;
    for (std::uint16_t id : frame.instance.data) {
      object0 += id == 1 ? 1 : 0;
      object1 += id == 2 ? 1 : 0;
    }
    EXPECT_EQ(object0, 0);
    EXPECT_GT(object1, 1000);
    Image<float> depth;
    renderer.render_depth(camera, {mesh, in_front(), std::nullopt}, depth);
    for (float z : depth.data) ASSERT_EQ(z, 0.0f);

    // gt_info: an empty silhouette, BOP's -1 boxes and visibility 0 (calc_gt_info's values).
    synth::GtInfoCalculator gt_info;
    std::vector<io::GtInfo> info;
    const DepthImage measured(camera.width, camera.height, 1, 600);
    gt_info.compute(camera, {{mesh, in_front(), std::nullopt}, {&cube, in_front(), std::nullopt}}, measured, info);
    ASSERT_EQ(info.size(), 2u);
    EXPECT_EQ(info[0].px_count_all, 0);
    EXPECT_EQ(info[0].px_count_visib, 0);
    EXPECT_EQ(info[0].visib_fract, 0.0);
    EXPECT_EQ(info[0].bbox_obj, (std::array<int, 4>{-1, -1, -1, -1}));
    EXPECT_GT(info[1].px_count_all, 1000);

    // VSD: the union of the two (empty) silhouettes is empty: error 1 at every tau (the toolkit's).
    Image<float> test_depth(camera.width, camera.height, 1, 0.6f);
    const std::vector<double> vsd =
        evaluate::vsd_errors(in_front(), in_front(), test_depth, camera, *mesh, 0.1, renderer, evaluate::VsdParams{});
    ASSERT_EQ(vsd.size(), 10u);
    for (double e : vsd) EXPECT_EQ(e, 1.0);
  }
  // The pose errors need points: a model without any is refused.
  expect_error<InvalidArgument>([] { model::make_point_model({}, 0.1); },
                                {"make_point_model: the model has no points"});
}

TEST(DegenerateCore, GeometryOfIdenticalCollinearAndNonFinitePoints) {
  // 1000 identical points: the k-d tree answers (distance 0, all of them within any radius).
  const std::vector<Eigen::Vector3f> same(1000, Eigen::Vector3f(0.1f, 0.2f, 0.3f));
  const KdTree tree(same);
  EXPECT_EQ(tree.nearest(Eigen::Vector3f(0.1f, 0.2f, 0.3f)).distance, 0.0f);
  EXPECT_EQ(tree.within(Eigen::Vector3f(0.1f, 0.2f, 0.3f), 0.001f).size(), 1000u);
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 1000; ++i) line.emplace_back(0.001f * static_cast<float>(i), 0.0f, 0.0f);
  const KdTree line_tree(line);
  EXPECT_EQ(line_tree.nearest(Eigen::Vector3f(0.5004f, 1.0f, 0.0f)).index, 500u);
  EXPECT_EQ(line_tree.within(Eigen::Vector3f(0.5f, 0.0f, 0.0f), 0.0105f).size(), 21u);
  // A cloud's tree indexes its valid points only; an empty tree says so.
  PointCloud c;
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  c.x = {0.0f, nan, inf, 1.0f};
  c.y = {0.0f, 0.0f, 0.0f, 0.0f};
  c.z = {1.0f, 1.0f, 1.0f, -inf};
  c.width = 4;
  EXPECT_EQ(KdTree(c).size(), 1u);
  EXPECT_EQ(KdTree(c).nearest(Eigen::Vector3f(5, 5, 5)).index, 0u);
  const KdTree empty{std::vector<Eigen::Vector3f>{}};
  expect_error<InvalidArgument>([&] { empty.nearest(Eigen::Vector3f::Zero()); },
                                {"KdTree::nearest: the tree holds no points"});
  EXPECT_TRUE(empty.within(Eigen::Vector3f::Zero(), 1.0f).empty());
  // The voxel grid drops non-finite points, and points beyond its +-10 km key range.
  c.x.push_back(1e30f);
  c.y.push_back(0.0f);
  c.z.push_back(1.0f);
  c.width = 5;
  const PointCloud v = voxel_downsample(c, 0.01);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v.x[0], 0.0f);
  // cloud_to_depth skips points that do not project into the image (NaN, infinite, behind).
  const DepthImage d = cloud_to_depth(c, CameraIntrinsics{});
  int set = 0;
  for (std::uint16_t raw : d.data) set += raw != 0 ? 1 : 0;
  EXPECT_EQ(set, 1);
}
