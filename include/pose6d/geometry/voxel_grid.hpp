#pragma once
// Voxel-grid downsampling: one point per occupied voxel, the centroid of the points in it (colours,
// normals averaged; normals re-normalised; label of the first point). Output is unorganised and in
// increasing voxel-key order, so it is deterministic.
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::geometry {

// Throws InvalidArgument if voxel_size_m is not finite and > 0. Invalid points are ignored.
PointCloud voxel_downsample(const PointCloud& cloud, double voxel_size_m);

}  // namespace pose6d::geometry
