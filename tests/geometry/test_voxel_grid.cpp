#include "pose6d/geometry/voxel_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pose6d/core/error.hpp"

using namespace pose6d;
using namespace pose6d::geometry;

TEST(VoxelGrid, CentroidPerOccupiedVoxel) {
  PointCloud c;
  // Two points in voxel (0,0,0) of size 0.1, one in (1,0,0), one in (-1,0,0), one invalid.
  c.x = {0.01f, 0.03f, 0.15f, -0.05f, NAN};
  c.y = {0.02f, 0.04f, 0.05f, 0.05f, 0.0f};
  c.z = {0.05f, 0.07f, 0.05f, 0.05f, 0.0f};
  c.rgba = {pack_rgba(0, 0, 0), pack_rgba(100, 50, 10), pack_rgba(1, 2, 3), pack_rgba(4, 5, 6), 0};
  c.width = 5;
  const PointCloud out = voxel_downsample(c, 0.1);
  ASSERT_EQ(out.size(), 3u);
  // Ordered by voxel key: x = -1 first.
  EXPECT_FLOAT_EQ(out.x[0], -0.05f);
  EXPECT_FLOAT_EQ(out.x[1], 0.02f);
  EXPECT_FLOAT_EQ(out.y[1], 0.03f);
  EXPECT_FLOAT_EQ(out.z[1], 0.06f);
  EXPECT_EQ(out.rgba[1], pack_rgba(50, 25, 5));
  EXPECT_FLOAT_EQ(out.x[2], 0.15f);
  EXPECT_FALSE(out.is_organised());
}

TEST(VoxelGrid, ReducesDensityToAboutOnePointPerVoxelAndIsDeterministic) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  PointCloud c;
  for (int i = 0; i < 100000; ++i) {
    c.x.push_back(u(rng));
    c.y.push_back(u(rng));
    c.z.push_back(0.0f);
  }
  c.width = static_cast<std::uint32_t>(c.size());
  const PointCloud out = voxel_downsample(c, 0.05);
  EXPECT_EQ(out.size(), 400u);  // a 20 x 20 grid on the unit square, every cell occupied
  const PointCloud again = voxel_downsample(c, 0.05);
  EXPECT_EQ(out.x, again.x);
  EXPECT_EQ(out.y, again.y);
}

TEST(VoxelGrid, NormalsAreAveragedAndRenormalised) {
  PointCloud c;
  c.x = {0.0f, 0.001f};
  c.y = {0.0f, 0.0f};
  c.z = {0.0f, 0.0f};
  c.nx = {1.0f, 0.0f};
  c.ny = {0.0f, 1.0f};
  c.nz = {0.0f, 0.0f};
  c.width = 2;
  const PointCloud out = voxel_downsample(c, 0.01);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out.nx[0], std::sqrt(0.5f), 1e-6);
  EXPECT_NEAR(out.ny[0], std::sqrt(0.5f), 1e-6);
}

TEST(VoxelGrid, RejectsBadVoxelSize) {
  PointCloud c;
  EXPECT_THROW(voxel_downsample(c, 0.0), InvalidArgument);
  EXPECT_THROW(voxel_downsample(c, -1.0), InvalidArgument);
  EXPECT_THROW(voxel_downsample(c, NAN), InvalidArgument);
}
