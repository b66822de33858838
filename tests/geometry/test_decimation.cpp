#include "pose6d/geometry/decimation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pose6d/core/error.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/synth/box_scene.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::geometry;

namespace {

// Bitwise equality that treats NaN as equal to NaN (both invalid).
void expect_same_point(const PointCloud& a, std::size_t i, const PointCloud& b, std::size_t k) {
  if (std::isnan(a.z[i])) {
    EXPECT_TRUE(std::isnan(b.z[k]));
    return;
  }
  EXPECT_EQ(a.x[i], b.x[k]);
  EXPECT_EQ(a.y[i], b.y[k]);
  EXPECT_EQ(a.z[i], b.z[k]);
}

}  // namespace

TEST(DecimatedCamera, DividesFocalLengthsAndPrincipalPointAndRoundsSizesUp) {
  const CameraIntrinsics c = CameraIntrinsics::realsense_d435();
  const CameraIntrinsics d = decimated_camera(c, 3, 640, 480);
  EXPECT_DOUBLE_EQ(d.fx, 617.3 / 3);
  EXPECT_DOUBLE_EQ(d.fy, 617.3 / 3);
  EXPECT_DOUBLE_EQ(d.cx, 323.0 / 3);
  EXPECT_DOUBLE_EQ(d.cy, 237.1 / 3);
  EXPECT_EQ(d.width, 214);  // ceil(640 / 3)
  EXPECT_EQ(d.height, 160);
  EXPECT_EQ(d.depth_scale, c.depth_scale);
  pose6d::test::expect_error<InvalidArgument>([&] { decimated_camera(c, 0, 640, 480); },
                                              {"decimated_camera: step must be >= 1, got 0"});
}

TEST(DecimateDepth, DeprojectsToEveryStepthPointOfTheFullFrameExactly) {
  const synth::BoxScene scene = synth::make_box_scene();
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  const PointCloud full = depth_to_cloud(scene.depth, camera);
  for (int step : {1, 2, 3, 4, 5}) {
    DepthImage small;
    CameraIntrinsics small_camera;
    decimate_depth(scene.depth, camera, step, small, small_camera);
    const int w = (640 + step - 1) / step, h = (480 + step - 1) / step;
    ASSERT_EQ(small.width, w);
    ASSERT_EQ(small.height, h);
    ASSERT_EQ(small_camera.width, w);
    ASSERT_EQ(small_camera.height, h);
    const PointCloud points = depth_to_cloud(small, small_camera);
    ASSERT_EQ(points.size(), static_cast<std::size_t>(w) * h);
    std::size_t valid = 0;
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const std::size_t k = static_cast<std::size_t>(v) * w + u;
        const std::size_t i = static_cast<std::size_t>(step * v) * 640 + static_cast<std::size_t>(step * u);
        EXPECT_EQ(small.data[k], scene.depth.data[i]);
        expect_same_point(full, i, points, k);
        valid += points.valid(k) ? 1u : 0u;
      }
    EXPECT_GT(valid, 1000u / static_cast<std::size_t>(step * step));  // the scene is in view
  }
}

TEST(DecimateDepth, BadInputIsAClearError) {
  DepthImage small;
  CameraIntrinsics small_camera;
  const DepthImage depth(640, 480, 1, 1000);
  pose6d::test::expect_error<InvalidArgument>(
      [&] { decimate_depth(depth, CameraIntrinsics{}, 0, small, small_camera); },
      {"decimate_depth: step must be >= 1, got 0"});
  pose6d::test::expect_error<InvalidArgument>(
      [&] { decimate_depth(DepthImage{}, CameraIntrinsics{}, 2, small, small_camera); },
      {"decimate_depth: depth image must be non-empty and single-channel"});
  pose6d::test::expect_error<InvalidArgument>(
      [&] { decimate_depth(DepthImage(320, 240, 1, 1000), CameraIntrinsics{}, 2, small, small_camera); },
      {"decimate_depth: depth image is 320x240 but the camera is 640x480"});
}

TEST(DecimateOrganised, KeepsEveryStepthPointOrganised) {
  const synth::BoxScene scene = synth::make_box_scene();
  const CameraIntrinsics camera = CameraIntrinsics::realsense_d435();
  PointCloud cloud = depth_to_cloud(scene.depth, camera);
  cloud.label.assign(cloud.size(), 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) cloud.label[i] = static_cast<std::uint32_t>(i);
  PointCloud half;
  decimate_organised(cloud, 2, half);
  EXPECT_EQ(half.width, 320u);
  EXPECT_EQ(half.height, 240u);
  ASSERT_EQ(half.size(), 320u * 240u);
  ASSERT_EQ(half.label.size(), half.size());
  EXPECT_FALSE(half.has_color());
  // The decimated cloud is the decimated depth frame deprojected with the decimated camera.
  DepthImage small;
  CameraIntrinsics small_camera;
  decimate_depth(scene.depth, camera, 2, small, small_camera);
  const PointCloud from_depth = depth_to_cloud(small, small_camera);
  for (std::uint32_t v = 0; v < 240; ++v)
    for (std::uint32_t u = 0; u < 320; ++u) {
      const std::size_t i = static_cast<std::size_t>(2 * v) * 640 + 2 * u, k = static_cast<std::size_t>(v) * 320 + u;
      expect_same_point(cloud, i, half, k);
      expect_same_point(from_depth, k, half, k);
      EXPECT_EQ(half.label[k], i);
    }
  PointCloud odd;
  decimate_organised(cloud, 3, odd);
  EXPECT_EQ(odd.width, 214u);
  EXPECT_EQ(odd.height, 160u);
  pose6d::test::expect_error<InvalidArgument>([&] { decimate_organised(cloud, 0, odd); },
                                              {"decimate_organised: step must be >= 1, got 0"});
  const PointCloud flat = pose6d::test::cloud_of({Eigen::Vector3f(0, 0, 1)});
  pose6d::test::expect_error<InvalidArgument>([&] { decimate_organised(flat, 2, odd); },
                                              {"decimate_organised: the cloud must be organised"});
  PointCloud ragged = cloud;
  ragged.label.pop_back();
  pose6d::test::expect_error<InvalidArgument>([&] { decimate_organised(ragged, 2, odd); },
                                              {"decimate_organised: cloud: x, y, z (and rgba, label when present)"});
}
