#include "pose6d/geometry/depth_projection.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pose6d/core/error.hpp"

using namespace pose6d;
using namespace pose6d::geometry;

namespace {

CameraIntrinsics small_camera() {
  CameraIntrinsics c;
  c.fx = 500.0;
  c.fy = 400.0;
  c.cx = 2.0;
  c.cy = 1.0;
  c.width = 4;
  c.height = 3;
  c.depth_scale = 1.0;  // mm per unit
  return c;
}

}  // namespace

TEST(DepthToCloud, PinholeValuesAndInvalidPixelsKeepTheirPlace) {
  DepthImage depth(4, 3, 1, 0);
  depth.at(3, 2) = 1000;  // 1 m at u = 3, v = 2
  depth.at(0, 0) = 2500;
  const PointCloud cloud = depth_to_cloud(depth, small_camera());
  ASSERT_EQ(cloud.size(), 12u);
  EXPECT_EQ(cloud.width, 4u);
  EXPECT_EQ(cloud.height, 3u);
  EXPECT_TRUE(cloud.is_organised());
  EXPECT_EQ(cloud.count_valid(), 2u);
  const std::size_t i = 2 * 4 + 3;
  EXPECT_FLOAT_EQ(cloud.z[i], 1.0f);
  EXPECT_FLOAT_EQ(cloud.x[i], (3 - 2.0f) * 1.0f / 500.0f);
  EXPECT_FLOAT_EQ(cloud.y[i], (2 - 1.0f) * 1.0f / 400.0f);
  EXPECT_FLOAT_EQ(cloud.x[0], (0 - 2.0f) * 2.5f / 500.0f);
  EXPECT_FLOAT_EQ(cloud.y[0], (0 - 1.0f) * 2.5f / 400.0f);
  EXPECT_TRUE(std::isnan(cloud.z[1]));
}

TEST(DepthToCloud, DepthScaleAndRangeClip) {
  DepthImage depth(4, 3, 1, 0);
  depth.at(1, 1) = 5000;  // TUM: 5000 units per metre -> depth_scale 0.2 mm per unit
  depth.at(2, 1) = 20000;
  CameraIntrinsics c = small_camera();
  c.depth_scale = 0.2;
  const PointCloud all = depth_to_cloud(depth, c);
  EXPECT_FLOAT_EQ(all.z[4 + 1], 1.0f);
  EXPECT_FLOAT_EQ(all.z[4 + 2], 4.0f);
  DeprojectParams clip;
  clip.max_depth_m = 2.0;
  const PointCloud near = depth_to_cloud(depth, c, clip);
  EXPECT_EQ(near.count_valid(), 1u);
  EXPECT_TRUE(std::isnan(near.z[4 + 2]));
  clip.min_depth_m = 1.5;
  EXPECT_EQ(depth_to_cloud(depth, c, clip).count_valid(), 0u);
}

TEST(DepthToCloud, ColourIsAttachedPerPixel) {
  DepthImage depth(4, 3, 1, 700);
  ColorImage rgb(4, 3, 3, 0);
  rgb.at(1, 2, 0) = 10;
  rgb.at(1, 2, 1) = 20;
  rgb.at(1, 2, 2) = 30;
  const PointCloud cloud = depth_to_cloud(depth, rgb, small_camera());
  ASSERT_TRUE(cloud.has_color());
  EXPECT_EQ(cloud.rgba[2 * 4 + 1], pack_rgba(10, 20, 30));
  EXPECT_EQ(cloud.rgba[0], pack_rgba(0, 0, 0));
}

TEST(DepthToCloud, MismatchedSizesAndBadIntrinsicsAreNamedErrors) {
  DepthImage depth(5, 3, 1, 100);
  EXPECT_THROW(depth_to_cloud(depth, small_camera()), InvalidArgument);
  DepthImage ok(4, 3, 1, 100);
  ColorImage rgb(4, 2, 3, 0);
  EXPECT_THROW(depth_to_cloud(ok, rgb, small_camera()), InvalidArgument);
  CameraIntrinsics bad = small_camera();
  bad.fx = 0;
  EXPECT_THROW(depth_to_cloud(ok, bad), InvalidArgument);
  // A camera with unknown size (0 x 0, as from a scene_camera.json entry) takes the image's.
  CameraIntrinsics unknown = small_camera();
  unknown.width = unknown.height = 0;
  EXPECT_EQ(depth_to_cloud(depth, unknown).width, 5u);
}

TEST(CloudToDepth, ProjectingTheDeprojectedCloudGivesTheImageBack) {
  CameraIntrinsics c;  // D435 defaults, 640 x 480
  DepthImage depth(640, 480, 1, 0);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u)
      if ((u * 7 + v * 13) % 5 != 0) depth.at(u, v) = static_cast<std::uint16_t>(400 + (u * 31 + v * 17) % 3000);
  const DepthImage back = cloud_to_depth(depth_to_cloud(depth, c), c);
  EXPECT_EQ(back.data, depth.data);
}

TEST(CloudToDepth, NearestPointWinsAndOutsidePointsAreDropped) {
  const CameraIntrinsics c = small_camera();
  PointCloud cloud;
  cloud.x = {0.0f, 0.0f, 10.0f, 0.0f};
  cloud.y = {0.0f, 0.0f, 0.0f, 0.0f};
  cloud.z = {2.0f, 1.5f, 1.0f, -1.0f};  // two at pixel (2, 1), one off-image, one behind
  cloud.width = 4;
  const DepthImage d = cloud_to_depth(cloud, c);
  EXPECT_EQ(d.at(2, 1), 1500);
  int nonzero = 0;
  for (auto value : d.data) nonzero += value != 0;
  EXPECT_EQ(nonzero, 1);
}

TEST(Pinhole, ProjectInvertsDeproject) {
  const CameraIntrinsics c;
  const Eigen::Vector3d p = deproject(c, 100.25, 300.5, 1.7);
  const Eigen::Vector2d uv = project(c, p);
  EXPECT_NEAR(uv.x(), 100.25, 1e-12);
  EXPECT_NEAR(uv.y(), 300.5, 1e-12);
}

TEST(DepthToPoints, PacksExactlyTheValidPointsOfTheOrganisedCloud) {
  CameraIntrinsics c;
  DepthImage depth(640, 480, 1, 0);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u)
      if ((u + 3 * v) % 7 != 0) depth.at(u, v) = static_cast<std::uint16_t>(300 + (u * v) % 4000);
  DeprojectParams params;
  params.max_depth_m = 3.0;
  const PointCloud organised = depth_to_cloud(depth, c, params);
  PointCloud packed;
  std::vector<std::uint32_t> pixel;
  depth_to_points(depth, c, params, packed, &pixel);
  ASSERT_EQ(packed.size(), organised.count_valid());
  ASSERT_EQ(pixel.size(), packed.size());
  EXPECT_FALSE(packed.is_organised());
  std::size_t k = 0;
  for (std::size_t i = 0; i < organised.size(); ++i) {
    if (!organised.valid(i)) continue;
    ASSERT_EQ(pixel[k], i);
    ASSERT_EQ(packed.x[k], organised.x[i]);
    ASSERT_EQ(packed.z[k], organised.z[i]);
    ++k;
  }
  // Reusing the output for a frame with fewer valid points shrinks it.
  depth_to_points(DepthImage(640, 480, 1, 0), c, params, packed);
  EXPECT_EQ(packed.size(), 0u);
}

TEST(DepthToCloud, RangeParametersAreNamed) {
  DeprojectParams p;
  EXPECT_NO_THROW(p.validate());
  p.min_depth_m = -0.1;
  EXPECT_THROW(p.validate(), InvalidArgument);
  p.min_depth_m = 1.0;
  p.max_depth_m = 0.5;
  try {
    depth_to_cloud(DepthImage(640, 480, 1, 1000), CameraIntrinsics::realsense_d435(), p);
    ADD_FAILURE() << "no exception";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("DeprojectParams.max_depth_m must be > min_depth_m"), std::string::npos) << e.what();
  }
  p.max_depth_m = std::nan("");
  EXPECT_THROW(p.validate(), InvalidArgument);
}
