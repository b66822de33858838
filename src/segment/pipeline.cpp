#include "pose6d/segment/pipeline.hpp"


#include "detail.hpp"
#include "pose6d/core/stopwatch.hpp"

namespace pose6d::segment {
namespace {


void stop(PreprocessResult& out, Reason reason, const std::string& message) {
  out.reason = reason;
  out.message = "preprocess: " + message;
}

}  // namespace

PreprocessParams PreprocessParams::fast() {
  PreprocessParams p;
  p.plane.sample_size = 500;
  p.plane.max_iterations = 200;
  p.plane.refit_sample_size = 20000;
  p.use_radius_filter = false;
  p.dbscan.neighbourhood.max_window_px = 1;
  p.dbscan.min_points = 5;
  p.use_surface_breaks = false;
  p.use_occlusion_merge = false;
  return p;
}

PreprocessParams PreprocessParams::accurate() {
  PreprocessParams p;
  p.plane.sample_size = 5000;
  p.plane.confidence = 0.99999;
  p.plane.min_iterations = 200;
  p.plane.refit_sample_size = 0;
  p.plane.refit_rounds = 3;
  return p;
}

void PreprocessParams::validate() const { validate("PreprocessParams"); }

void PreprocessParams::validate(const std::string& path) const {
  // Every stage's struct, also of the stages this frame may never reach (a bad DBSCAN eps is an
  // error on a frame without a plane too). The chain sets each stage's threads and seed itself.
  if (use_clip) clip.validate(path + ".clip");
  plane.validate(path + ".plane");
  if (use_plane_set) {
    planes.validate(path + ".planes");
    workspace.validate(path + ".workspace");
  }
  removal.validate(path + ".removal");
  if (use_radius_filter) filter.validate(path + ".filter");
  dbscan.validate(path + ".dbscan");
  if (use_surface_breaks) breaks.validate(path + ".breaks");
  if (use_occlusion_merge) occlusion.validate(path + ".occlusion");
  detail::require(min_object_points >= 1, path + ".min_object_points must be >= 1, got 0");
  detail::require(threads >= 1, path + ".threads must be >= 1, got " + std::to_string(threads));
}

void preprocess(const PointCloud& cloud, const PreprocessParams& params, PreprocessResult& out, const SearchFilter& search) {
  params.validate();
  const Stopwatch t_start;
  out.times = StageTimes{};
  out.reason = Reason::ok;
  out.message.clear();
  out.removal.plane.clear();
  out.removal.rest.clear();
  out.searched.clear();
  out.filter.kept.clear();
  out.filter.removed.clear();
  out.dbscan.clusters.clear();
  out.dbscan.noise.clear();
  out.objects.clusters.clear();
  out.objects.noise.clear();
  out.plane = PlaneFitResult{};
  out.planes.planes.clear();
  out.support = SupportChoice{};
  out.workspace.clear();

  PlaneFitParams plane = params.plane;
  plane.threads = params.threads;
  plane.seed = params.seed;
  PlaneRemovalParams removal = params.removal;
  removal.threads = params.threads;
  RadiusFilterParams filter = params.filter;
  filter.threads = params.threads;
  DbscanParams db = params.dbscan;
  db.threads = params.threads;
  SurfaceBreakParams breaks = params.breaks;
  breaks.threads = params.threads;
  OcclusionMergeParams occlusion = params.occlusion;
  occlusion.seed = detail::stream_seed(params.seed, 31, 0);

  Stopwatch t;
  if (params.use_clip) {
    clip_z(cloud, params.clip, out.clip);
    out.times.clip_ms = t.ms();
    if (!out.clip.ok()) {
      stop(out, Reason::too_few_points, out.clip.message);
      out.times.total_ms = t_start.ms();
      return;
    }
  } else {
    out.clip = ZClipResult{};
  }

  t.restart();
  if (params.use_plane_set) {
    PlaneSetParams planes = params.planes;
    planes.fit = plane;
    planes.seed = params.seed;
    planes.threads = params.threads;
    if (params.use_clip) {
      fit_planes(cloud, out.clip.indices, planes, out.planes);
    } else {
      fit_planes(cloud, planes, out.planes);
    }
    out.times.plane_ms = t.ms();
    if (!out.planes.ok()) {
      out.plane.reason = out.planes.reason;
      out.plane.message = out.planes.message;
      stop(out, out.planes.reason, out.planes.message);
      out.times.total_ms = t_start.ms();
      return;
    }
    t.restart();
    out.support = choose_support_plane(cloud, out.planes, params.workspace, params.removal.distance_m);
    if (params.workspace.refit_on_piece) {
      if (params.use_clip) {
        refit_support_plane(cloud, out.clip.indices, params.workspace, params.removal.distance_m, plane.distance_threshold_m,
                            out.support.index, out.planes);
      } else {
        refit_support_plane(cloud, params.workspace, params.removal.distance_m, plane.distance_threshold_m,
                            out.support.index, out.planes);
      }
    }
    out.times.choice_ms = t.ms();
    const FoundPlane& chosen = out.planes.planes[out.support.index];
    out.plane.plane = chosen.plane;
    out.plane.refit_inliers = chosen.inliers.size();
    out.plane.rms_m = chosen.rms_m;
  } else {
    out.plane = params.use_clip ? fit_plane(cloud, out.clip.indices, plane) : fit_plane(cloud, plane);
    out.times.plane_ms = t.ms();
    if (!out.plane.ok()) {
      stop(out, out.plane.reason, out.plane.message);
      out.times.total_ms = t_start.ms();
      return;
    }
  }

  t.restart();
  if (params.use_clip) {
    remove_plane(cloud, out.clip.indices, out.plane.plane, removal, out.removal);
  } else {
    remove_plane(cloud, out.plane.plane, removal, out.removal);
  }
  out.times.removal_ms = t.ms();
  const Indices* standing = &out.removal.rest;
  if (params.use_plane_set && params.workspace.restrict && out.removal.ok()) {
    t.restart();
    workspace_points(cloud, out.removal.rest, out.planes.planes[out.support.index], params.workspace, out.workspace);
    standing = &out.workspace;
    out.times.workspace_ms = t.ms();
  }
  t.restart();
  if (search) {
    // Of the workspace, not of everything above the plane: the clustering and the pose step see
    // only what is in both.
    for (std::uint32_t i : *standing)
      if (search(i)) out.searched.push_back(i);
    standing = &out.searched;
  }
  out.times.removal_ms += t.ms();
  if (!out.removal.ok() || standing->empty()) {
    stop(out, Reason::nothing_found,
         out.removal.ok() ? std::string(params.use_plane_set && params.workspace.restrict
                                            ? "nothing above the plane in its workspace and the search region"
                                            : "nothing above the plane in the search region")
                          : out.removal.message);
    out.times.total_ms = t_start.ms();
    return;
  }

  if (params.use_radius_filter) {
    t.restart();
    radius_filter(cloud, *standing, filter, out.filter);
    out.times.filter_ms = t.ms();
    if (!out.filter.ok()) {
      stop(out, Reason::nothing_found, out.filter.message);
      out.times.total_ms = t_start.ms();
      return;
    }
    standing = &out.filter.kept;
  }

  t.restart();
  dbscan(cloud, *standing, db, out.dbscan);
  out.times.dbscan_ms = t.ms();
  if (!out.dbscan.ok()) {
    stop(out, Reason::nothing_found, out.dbscan.message);
    out.times.total_ms = t_start.ms();
    return;
  }

  const Clusters* current = &out.dbscan;
  out.pieces.clusters.clear();
  out.pieces.noise.clear();
  if (params.use_surface_breaks) {
    t.restart();
    split_surface_breaks(cloud, *current, breaks, out.pieces);
    out.times.breaks_ms = t.ms();
    current = &out.pieces;
  }
  if (params.use_occlusion_merge) {
    t.restart();
    merge_occluded_parts(cloud, *current, occlusion, out.objects);
    out.times.occlusion_ms = t.ms();
  } else {
    out.objects = *current;
  }

  // Small objects become noise (the clusters are largest first).
  std::size_t kept = 0;
  while (kept < out.objects.clusters.size() && out.objects.clusters[kept].size() >= params.min_object_points) ++kept;
  if (kept < out.objects.clusters.size()) {
    for (std::size_t c = kept; c < out.objects.clusters.size(); ++c) {
      out.objects.noise.insert(out.objects.noise.end(), out.objects.clusters[c].begin(), out.objects.clusters[c].end());
    }
    out.objects.clusters.resize(kept);
    std::sort(out.objects.noise.begin(), out.objects.noise.end());
  }
  if (kept == 0) {
    out.objects.reason = Reason::nothing_found;
    out.objects.message = "no object of at least " + std::to_string(params.min_object_points) + " points on the plane";
    stop(out, Reason::nothing_found, out.objects.message);
  } else {
    out.objects.reason = Reason::ok;
    out.objects.message.clear();
  }
  out.times.total_ms = t_start.ms();
}

PreprocessResult preprocess(const PointCloud& cloud, const PreprocessParams& params) {
  PreprocessResult out;
  preprocess(cloud, params, out);
  return out;
}

}  // namespace pose6d::segment
