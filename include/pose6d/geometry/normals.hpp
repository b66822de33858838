#pragma once
// Surface normals of a point cloud by principal component analysis [PCANormals]: the normal at a
// point is the eigenvector of the smallest eigenvalue of its neighbours' covariance, the direction
// in which they spread least. A PCA normal has no sign; each is turned to face a viewpoint (by
// default the camera centre, the origin of the camera frame): n . (viewpoint - p) >= 0.
//
// Two ways to find the neighbours:
//   estimate_normals            the k nearest points in space (a KdTree), optionally within a radius;
//                               any cloud, O(n (log n + k log k)) plus the tree's O(n log n) build.
//   estimate_normals_organised  the pixels of a window around each pixel of an organised cloud
//                               (the image is already an index), skipping neighbours across depth
//                               jumps so that normals do not smear over silhouettes; O(n w^2) for a
//                               w x w window and no tree.
// Both write unit normals into the cloud's nx, ny, nz (resized to the cloud), NaN where the point is
// invalid, has too few neighbours, or its neighbours lie on a line (no plane to fit).
#include <Eigen/Core>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/geometry/kdtree.hpp"

namespace pose6d::geometry {

struct NormalParams {
  int k = 30;              // neighbours per point, the point itself included; 1..1024 (Open3D's KNN default)
  double radius_m = 0.0;   // > 0: only neighbours within this many metres (a hybrid search); 0 = any distance
  int min_neighbours = 3;  // fewer found (the point included) gives NaN; 3..k (3 is the least that spans a plane)
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // camera-frame point the normals face, metres
  // Throws InvalidArgument naming NormalParams, the field and its allowed range.
  void validate() const;
};

// Normals of every valid point of `cloud` from its k nearest valid points.
void estimate_normals(PointCloud& cloud, const NormalParams& params = {});
// The same with a tree the caller already built on this cloud (KdTree(cloud)), which it may then
// keep using for its own queries.
void estimate_normals(PointCloud& cloud, const KdTree& tree, const NormalParams& params = {});

struct OrganisedNormalParams {
  int window_radius_px = 2;  // neighbours: the (2 r + 1) x (2 r + 1) pixels around each pixel; 1..15
  // A neighbour d pixels away (the larger of its row and column offsets) counts only when its depth
  // differs from the pixel's by at most max_depth_jump_rel * z * d: at 0.02 and f = 617 px a surface
  // up to atan(0.02 * 617) = 85 deg from facing the camera keeps its neighbours, while a silhouette
  // (a step of more than 2 % of the depth per pixel) does not join the surfaces on its two sides.
  double max_depth_jump_rel = 0.02;  // (0, 1]
  int min_neighbours = 3;            // fewer counted (the pixel included) gives NaN; 3..(2 r + 1)^2
  Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();  // camera-frame point the normals face, metres
  // Throws InvalidArgument naming OrganisedNormalParams, the field and its allowed range.
  void validate() const;
};

// Normals of an organised cloud (width x height = size, height > 1; InvalidArgument otherwise) from
// each pixel's window on the pixel grid.
void estimate_normals_organised(PointCloud& cloud, const OrganisedNormalParams& params = {});

}  // namespace pose6d::geometry
