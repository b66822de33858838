#pragma once
// The segment stage (DESIGN.md: clip -> plane -> remove -> filter -> cluster), all of it:
//   clip.hpp          z-range clip ([PointNetGrasp]), pixel roi
//   plane.hpp         RANSAC plane on a subset ([PlaneIso] Alg. 1) + least-squares refit, removal
//   filter.hpp        radius outlier filter ([PointNetGrasp] Alg. 2)
//   cluster.hpp       DBSCAN ([PointNetGrasp] Alg. 3), split at surface breaks, occlusion merge
//   sampling.hpp      farthest point sampling, unit-sphere normalisation ([PointNetGrasp] eq. 3.8)
//   neighbourhood.hpp organised window / hash grid searches, focal length, virtual pixel grid
//   pipeline.hpp      the chain of one frame with per-stage timings, organised decimation
#include "pose6d/segment/clip.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/filter.hpp"
#include "pose6d/segment/neighbourhood.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "pose6d/segment/plane.hpp"
#include "pose6d/segment/plane_set.hpp"
#include "pose6d/segment/sampling.hpp"
#include "pose6d/segment/types.hpp"
