#pragma once
// Models known only by their points (scanned objects shipped as PLY or PCD point clouds without
// faces): their points with unit normals, the file's own when it has them, else estimated.
#include "pose6d/core/mesh.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/geometry/normals.hpp"
#include "pose6d/model/object_model.hpp"

namespace pose6d::model {

// The vertices of `model`'s mesh with unit normals (model frame, metres, unorganised): the mesh's
// vertex normals when it has them, else PCA normals [PCANormals] of the k nearest vertices
// (geometry::estimate_normals, `params`), each turned away from the vertices' centroid: a scanned
// object is seen from outside, so its normals point out of it (right for a convex object, and for
// the outward faces of most others). Points whose normal cannot be estimated (too few neighbours,
// collinear ones) or is not finite are left out. Throws InvalidArgument naming the model ("model
// <id> (<name>)") when fewer than 3 points with normals remain, or for bad params.
PointCloud points_with_normals(const ObjectModel& model, const geometry::NormalParams& params = {});

// A mesh without faces from a point cloud file's valid points (their normals and colours kept
// when the cloud has them), for the model loaders.
TriangleMesh mesh_from_points(const PointCloud& cloud);

}  // namespace pose6d::model
