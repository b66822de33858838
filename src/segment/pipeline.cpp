#include "pose6d/segment/pipeline.hpp"

#include <chrono>

#include "detail.hpp"

namespace pose6d::segment {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void stop(PreprocessResult& out, Reason reason, const std::string& message) {
  out.reason = reason;
  out.message = "preprocess: " + message;
}

// Every stage checks its parameters before it looks at its input: running each on nothing checks
// them all up front, so that a bad parameter of a late stage is reported even when the chain would
// stop early on this frame.
void validate(const PointCloud& cloud, const PreprocessParams& params) {
  const Indices none;
  ZClipResult clip;
  if (params.use_clip) clip_z(cloud, none, params.clip, clip);
  fit_plane(cloud, none, params.plane);
  PlaneRemovalResult removal;
  remove_plane(cloud, none, Plane{}, params.removal, removal);
  if (params.use_radius_filter) {
    RadiusFilterResult filter;
    radius_filter(cloud, none, params.filter, filter);
  }
  Clusters clusters;
  dbscan(cloud, none, params.dbscan, clusters);
  if (params.use_surface_breaks) split_surface_breaks(cloud, Clusters{}, params.breaks, clusters);
  if (params.use_occlusion_merge) merge_occluded_parts(cloud, Clusters{}, params.occlusion, clusters);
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

void PreprocessParams::validate() const {
  detail::require_threads(threads, "PreprocessParams.threads");
}

void preprocess(const PointCloud& cloud, const PreprocessParams& params, PreprocessResult& out, const SearchFilter& search) {
  params.validate();
  validate(cloud, params);
  const auto t_start = Clock::now();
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

  auto t = Clock::now();
  if (params.use_clip) {
    clip_z(cloud, params.clip, out.clip);
    out.times.clip_ms = ms_since(t);
    if (!out.clip.ok()) {
      stop(out, Reason::too_few_points, out.clip.message);
      out.times.total_ms = ms_since(t_start);
      return;
    }
  } else {
    out.clip = ZClipResult{};
  }

  t = Clock::now();
  out.plane = params.use_clip ? fit_plane(cloud, out.clip.indices, plane) : fit_plane(cloud, plane);
  out.times.plane_ms = ms_since(t);
  if (!out.plane.ok()) {
    stop(out, out.plane.reason, out.plane.message);
    out.times.total_ms = ms_since(t_start);
    return;
  }

  t = Clock::now();
  if (params.use_clip) {
    remove_plane(cloud, out.clip.indices, out.plane.plane, removal, out.removal);
  } else {
    remove_plane(cloud, out.plane.plane, removal, out.removal);
  }
  const Indices* standing = &out.removal.rest;
  if (search) {
    for (std::uint32_t i : out.removal.rest)
      if (search(i)) out.searched.push_back(i);
    standing = &out.searched;
  }
  out.times.removal_ms = ms_since(t);
  if (!out.removal.ok() || standing->empty()) {
    stop(out, Reason::nothing_found,
         out.removal.ok() ? std::string("nothing above the plane in the search region") : out.removal.message);
    out.times.total_ms = ms_since(t_start);
    return;
  }

  if (params.use_radius_filter) {
    t = Clock::now();
    radius_filter(cloud, *standing, filter, out.filter);
    out.times.filter_ms = ms_since(t);
    if (!out.filter.ok()) {
      stop(out, Reason::nothing_found, out.filter.message);
      out.times.total_ms = ms_since(t_start);
      return;
    }
    standing = &out.filter.kept;
  }

  t = Clock::now();
  dbscan(cloud, *standing, db, out.dbscan);
  out.times.dbscan_ms = ms_since(t);
  if (!out.dbscan.ok()) {
    stop(out, Reason::nothing_found, out.dbscan.message);
    out.times.total_ms = ms_since(t_start);
    return;
  }

  const Clusters* current = &out.dbscan;
  out.pieces.clusters.clear();
  out.pieces.noise.clear();
  if (params.use_surface_breaks) {
    t = Clock::now();
    split_surface_breaks(cloud, *current, breaks, out.pieces);
    out.times.breaks_ms = ms_since(t);
    current = &out.pieces;
  }
  if (params.use_occlusion_merge) {
    t = Clock::now();
    merge_occluded_parts(cloud, *current, occlusion, out.objects);
    out.times.occlusion_ms = ms_since(t);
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
  out.times.total_ms = ms_since(t_start);
}

PreprocessResult preprocess(const PointCloud& cloud, const PreprocessParams& params) {
  PreprocessResult out;
  preprocess(cloud, params, out);
  return out;
}

}  // namespace pose6d::segment
