// Degenerate inputs to the plane locator: an empty frame, fewer points than RANSAC needs,
// identical or collinear points, NaN and infinite coordinates, a camera with zero focal length, a
// pose T_world_cam that is not a rigid transform. Each gets a Reason with a message (a result the
// caller tests for) or an InvalidArgument naming the input; never a crash, a hang or a silently
// wrong pose. docs/reliability.md lists the messages.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::estimate;
using namespace pose6d::geometry;
using pose6d::test::cloud_of;
using pose6d::test::expect_contains;
using pose6d::test::expect_error;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void expect_finite_objects(const LocateResult& r, const PointCloud& cloud) {
  for (const LocatedObject& o : r.objects) {
    EXPECT_TRUE(o.T_cam_obj.matrix().allFinite());
    EXPECT_TRUE(std::isfinite(o.length) && std::isfinite(o.width) && std::isfinite(o.height));
    for (std::uint32_t i : o.indices) ASSERT_TRUE(cloud.valid(i)) << "object point " << i << " is not valid";
  }
}

}  // namespace

TEST(DegenerateLocate, EmptyOrTooSmallInputsAreResults) {
  PlaneLocator locator;
  // A depth frame without a single measurement.
  const LocateResult empty = locator.locate(DepthImage(640, 480, 1, 0), CameraIntrinsics{});
  EXPECT_EQ(empty.reason, segment::Reason::too_few_points);
  EXPECT_EQ(empty.message, "fit_plane: 0 valid points, a plane needs at least 3");
  EXPECT_TRUE(empty.objects.empty());
  // Clouds of 0, 1 and 2 points, and of points that are all NaN or infinite.
  for (const PointCloud& c : {PointCloud{}, cloud_of({{0, 0, 1}}), cloud_of({{0, 0, 1}, {0.1f, 0, 1}}),
                              cloud_of({{kNaN, 0, 1}, {0, kInf, 1}, {0, 0, -kInf}, {kNaN, kNaN, kNaN}})}) {
    const LocateResult r = locator.locate(c);
    EXPECT_EQ(r.reason, segment::Reason::too_few_points) << c.size();
    expect_contains(r.message, "fit_plane: ");
    expect_contains(r.message, " valid points, a plane needs at least 3");
    EXPECT_TRUE(r.objects.empty());
  }
}

TEST(DegenerateLocate, IdenticalOrCollinearPointsHaveNoPlane) {
  PlaneLocator locator;
  std::vector<Eigen::Vector3f> same(5000, Eigen::Vector3f(0.1f, -0.1f, 0.8f));
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 5000; ++i) line.emplace_back(0.0002f * static_cast<float>(i), 0.0001f * static_cast<float>(i), 0.8f);
  for (const auto& points : {same, line}) {
    const LocateResult r = locator.locate(cloud_of(points));
    EXPECT_EQ(r.reason, segment::Reason::no_plane_found);
    expect_contains(r.message, "fit_plane: the best of 1000 hypotheses holds 0 of 2000 sampled points");
    EXPECT_TRUE(r.objects.empty());
  }
  // An organised frame of one repeated depth value is a plane (the wall z = const): nothing on it.
  const LocateResult wall = locator.locate(DepthImage(640, 480, 1, 900), CameraIntrinsics{});
  EXPECT_EQ(wall.reason, segment::Reason::nothing_found);
  EXPECT_EQ(wall.message, "nothing on the plane: 0 points above it");
}

TEST(DegenerateLocate, NanAndInfiniteCoordinatesNeverReachAPose) {
  // The demo frame as an organised cloud, with every 7th pixel made NaN or infinite in one
  // coordinate: the same box (within the noise of the lost pixels), and no bad point in it.
  const synth::BoxScene scene = synth::make_box_scene();
  PointCloud cloud = depth_to_cloud(scene.depth, CameraIntrinsics{});
  const float bad[] = {kNaN, kInf, -kInf};
  for (std::size_t i = 0; i < cloud.size(); i += 7) {
    std::vector<float>& axis = (i / 7) % 3 == 0 ? cloud.x : (i / 7) % 3 == 1 ? cloud.y : cloud.z;
    axis[i] = bad[(i / 21) % 3];
  }
  for (int decimation : {1, 2}) {
    LocateParams params;
    params.decimation = decimation;
    PlaneLocator locator(params);
    const LocateResult clean = locator.locate(depth_to_cloud(scene.depth, CameraIntrinsics{}), scene.T_world_cam);
    ASSERT_EQ(clean.objects.size(), 1u) << clean.message;
    const LocateResult r = locator.locate(cloud, scene.T_world_cam);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(r.objects.size(), 1u);
    expect_finite_objects(r, cloud);
    EXPECT_LT((r.objects[0].T_cam_obj.translation() - clean.objects[0].T_cam_obj.translation()).norm(), 0.003);
    for (std::uint32_t i : r.plane_indices) ASSERT_TRUE(cloud.valid(i));
    // The same points unorganised (no pixel grid).
    const LocateResult flat = locator.locate(cloud_of([&] {
      std::vector<Eigen::Vector3f> p;
      for (std::size_t i = 0; i < cloud.size(); ++i) p.emplace_back(cloud.x[i], cloud.y[i], cloud.z[i]);
      return p;
    }()));
    ASSERT_TRUE(flat.ok()) << flat.message;
    for (const LocatedObject& o : flat.objects) EXPECT_TRUE(o.T_cam_obj.matrix().allFinite());
  }
}

TEST(DegenerateLocate, ZeroFocalLengthIsANamedError) {
  const synth::BoxScene scene = synth::make_box_scene();
  for (int decimation : {1, 2}) {
    LocateParams params;
    params.decimation = decimation;
    PlaneLocator locator(params);
    CameraIntrinsics camera;
    camera.fx = 0.0;
    expect_error<InvalidArgument>([&] { locator.locate(scene.depth, camera); },
                                  {"camera intrinsics: fx must be finite and > 0, got 0.000000"});
    camera = CameraIntrinsics{};
    camera.fy = -1.0;
    expect_error<InvalidArgument>([&] { locator.locate(scene.depth, camera); },
                                  {"camera intrinsics: fy must be finite and > 0, got -1.000000"});
  }
}

// PlaneLocator::locate multiplies T_world_obj = T_world_cam * T_cam_obj: a T_world_cam whose R is
// not a rotation would give a T_world_obj that is not rigid (a silently wrong world pose), so it is
// refused. (The CLI's io::read_pose_json checks the rotation too.)
TEST(DegenerateLocate, NonRigidWorldFromCameraIsANamedError) {
  const synth::BoxScene scene = synth::make_box_scene();
  Eigen::Isometry3d skewed = scene.T_world_cam;
  skewed.linear() *= 1.05;
  PlaneLocator locator;
  expect_error<InvalidArgument>([&] { locator.locate(scene.depth, CameraIntrinsics{}, skewed); }, {"T_world_cam"});
}
