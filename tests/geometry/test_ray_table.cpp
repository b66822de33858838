#include "pose6d/geometry/ray_table.hpp"

#include <gtest/gtest.h>

#include "pose6d/core/error.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::geometry;

TEST(RayTable, HoldsThePinholeRayOfEveryColumnAndRow) {
  CameraIntrinsics c;
  c.fx = 500.0, c.fy = 400.0, c.cx = 2.5, c.cy = 1.0, c.width = 6, c.height = 3;
  const RayTable t = make_ray_table(c);
  ASSERT_EQ(t.width(), 6);
  ASSERT_EQ(t.height(), 3);
  // Values from the pinhole model written out by hand: (u - cx) / fx, (v - cy) / fy.
  const float x[] = {-2.5f / 500, -1.5f / 500, -0.5f / 500, 0.5f / 500, 1.5f / 500, 2.5f / 500};
  const float y[] = {-1.0f / 400, 0.0f, 1.0f / 400};
  for (int u = 0; u < 6; ++u) EXPECT_FLOAT_EQ(t.x_per_z[static_cast<std::size_t>(u)], x[u]);
  for (int v = 0; v < 3; ++v) EXPECT_FLOAT_EQ(t.y_per_z[static_cast<std::size_t>(v)], y[v]);
  // Another size reuses the table's buffers and does not look at the camera's own size.
  RayTable reused = t;
  fill_ray_table(c, 2, 5, reused);
  EXPECT_EQ(reused.width(), 2);
  EXPECT_EQ(reused.height(), 5);
  EXPECT_FLOAT_EQ(reused.y_per_z[4], 3.0f / 400);
}

TEST(RayTable, BadCamerasAndSizesAreClearErrors) {
  CameraIntrinsics c;
  c.width = 0;
  pose6d::test::expect_error<InvalidArgument>([&] { make_ray_table(c); },
                                              {"ray table: the camera must state the image width and height"});
  pose6d::test::expect_error<InvalidArgument>([&] { make_ray_table(CameraIntrinsics{}, -1, 4); },
                                              {"ray table: image size must be >= 0"});
  CameraIntrinsics bad;
  bad.fx = 0.0;
  EXPECT_THROW(make_ray_table(bad), InvalidArgument);
}
