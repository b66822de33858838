#pragma once
// The preprocessing chain of one frame ([PlaneIso] Alg. 3 lines 1-6, [PointNetGrasp] section 3.3):
// z-clip -> RANSAC plane -> plane removal -> radius outlier filter -> DBSCAN -> split at surface
// breaks -> join occluded parts, with per-stage timings. A locator calls it once per frame and keeps
// the PreprocessResult between frames so that every buffer is reused.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/segment/clip.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/filter.hpp"
#include "pose6d/segment/plane.hpp"
#include "pose6d/segment/plane_set.hpp"
#include "pose6d/segment/types.hpp"

namespace pose6d::segment {

struct PreprocessParams {
  // The z-clip. Off for callers that clipped already (the plane locator clips at deprojection):
  // the plane is then fitted on the whole cloud, invalid points skipped by every stage.
  bool use_clip = true;
  ZClipParams clip;
  PlaneFitParams plane;
  // Several planes and the support among them (plane_set.hpp), then only the support's workspace,
  // instead of the one dominant plane and everything above it. Off here (the full-resolution chain
  // of the mOSD tests: one table filling the view); the plane locator turns it on. planes.fit,
  // planes.seed and planes.threads are replaced by `plane`, `seed` and `threads`.
  bool use_plane_set = false;
  PlaneSetParams planes;
  WorkspaceParams workspace;
  PlaneRemovalParams removal;
  bool use_radius_filter = true;
  RadiusFilterParams filter;
  DbscanParams dbscan;
  bool use_surface_breaks = true;
  SurfaceBreakParams breaks;
  bool use_occlusion_merge = true;
  OcclusionMergeParams occlusion;
  // Objects (final clusters) with fewer points are reported as noise.
  std::size_t min_object_points = 200;
  // Overrides every stage's `threads` and seeds (plane and occlusion merge) when >= 1 / always.
  int threads = 1;
  std::uint64_t seed = 0;

  // The defaults: everything on, for real scenes with stacked, touching and occluded objects
  // (mOSD: 29 of 31 objects recovered with IoU >= 0.8).
  static PreprocessParams standard() { return PreprocessParams{}; }
  // For one object on a plane at frame rate: a smaller RANSAC subset and refit sample, no radius
  // filter, DBSCAN on the 3 x 3 window, no surface-break split or occlusion merge.
  static PreprocessParams fast();
  // More RANSAC hypotheses and every point in the refit; otherwise the defaults.
  static PreprocessParams accurate();

  // Throws InvalidArgument naming the field ("PreprocessParams.dbscan.eps_m must be ..."; `path`
  // replaces "PreprocessParams" for a struct that holds this one): each stage's struct validates its
  // own fields, a stage that is switched off is not checked.
  void validate() const;
  void validate(const std::string& path) const;
};

// Milliseconds spent in each stage of the last call (0 for a stage that did not run).
struct StageTimes {
  // plane_ms: every plane of the set with use_plane_set; choice_ms: choose_support_plane;
  // workspace_ms: workspace_points.
  double clip_ms = 0, plane_ms = 0, choice_ms = 0, removal_ms = 0, workspace_ms = 0, filter_ms = 0, dbscan_ms = 0, breaks_ms = 0, occlusion_ms = 0;
  double total_ms = 0;
};

struct PreprocessResult {
  ZClipResult clip;
  PlaneFitResult plane;        // with use_plane_set: the chosen plane (refit_inliers = its inliers)
  PlaneSet planes;             // with use_plane_set: every plane found
  SupportChoice support;       // with use_plane_set: which of them is the support
  PlaneRemovalResult removal;  // removal.plane: the support plane's points
  Indices workspace;           // with use_plane_set: removal.rest inside the support's workspace
  Indices searched;            // the workspace (removal.rest without one) inside the search region (only with a SearchFilter)
  RadiusFilterResult filter;
  Clusters dbscan;             // DBSCAN's clusters, before splitting and joining
  Clusters pieces;             // after the surface-break split (empty when it is off)
  Clusters objects;            // the final clusters, largest first (>= min_object_points each)
  StageTimes times;
  // ok, or why the chain stopped: too_few_points / nothing_found (clip, filter, clusters),
  // no_plane_found (plane). The stages that ran keep their results.
  Reason reason = Reason::ok;
  std::string message;
  bool ok() const { return reason == Reason::ok; }
};

// Restricts where objects are looked for: called with each point that stands on the plane, true
// keeps it (the plane itself is still fitted on the whole cloud).
using SearchFilter = std::function<bool(std::uint32_t index)>;

// Runs the chain on `cloud` (organised or not). Throws InvalidArgument for bad parameters (each
// stage's own checks, naming the stage and the parameter).
void preprocess(const PointCloud& cloud, const PreprocessParams& params, PreprocessResult& out,
                const SearchFilter& search = nullptr);
PreprocessResult preprocess(const PointCloud& cloud, const PreprocessParams& params = {});

}  // namespace pose6d::segment
