#include "pose6d/learn/primitive_samples.hpp"

#include <algorithm>
#include <thread>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/geometry/depth_projection.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/synth_object.hpp"

namespace pose6d::learn {
namespace {

// SplitMix64's finaliser: a split's seed from (seed, split), far apart for neighbouring seeds.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t split_seed(std::uint64_t seed, Split split) {
  return mix(mix(seed) + static_cast<std::uint64_t>(split) + 1);
}

// The preprocessing of one frame's points: [PointNetGrasp] Alg. 2 (radius filter), Alg. 3 (DBSCAN),
// the largest cluster, then FPS and eq. 3.8. Empty points when a step leaves nothing or too little.
// With `cluster`, the largest cluster's points (all of them, camera frame) are copied there.
ObjectPointsResult frame_object(const PointCloud& cloud, const SampleSourceParams& params, std::uint64_t fps_seed,
                                PointCloud* cluster) {
  segment::Indices valid;
  valid.reserve(cloud.size() / 8);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.valid(i)) valid.push_back(static_cast<std::uint32_t>(i));
  }
  ObjectPointsResult none;
  none.reason = segment::Reason::too_few_points;
  if (valid.size() < static_cast<std::size_t>(params.points)) {
    none.message = "the frame has " + std::to_string(valid.size()) + " valid points";
    return none;
  }
  segment::Indices kept = std::move(valid);
  if (params.use_radius_filter) {
    segment::RadiusFilterResult filtered = segment::radius_filter(cloud, kept, params.filter);
    if (!filtered.ok()) {
      none.message = "radius filter: " + filtered.message;
      return none;
    }
    kept = std::move(filtered.kept);
  }
  const segment::Clusters clusters = segment::dbscan(cloud, kept, params.dbscan);
  if (!clusters.ok() || clusters.clusters.empty()) {
    none.message = "DBSCAN: " + clusters.message;
    return none;
  }
  if (cluster != nullptr) {
    const segment::Indices& c = clusters.clusters.front();
    cluster->resize(c.size());
    for (std::size_t k = 0; k < c.size(); ++k) {
      cluster->x[k] = cloud.x[c[k]];
      cluster->y[k] = cloud.y[c[k]];
      cluster->z[k] = cloud.z[c[k]];
    }
  }
  return object_points(cloud, clusters.clusters.front(), params.points, fps_seed);
}

}  // namespace

const char* split_name(Split split) {
  switch (split) {
    case Split::train: return "train";
    case Split::validation: return "validation";
    case Split::test: return "test";
  }
  return "?";
}

synth::SensorParams SampleSourceParams::d435_sensor() {
  synth::SensorParams sensor;
  sensor.kind = synth::SensorKind::d435;
  return sensor;
}

void SampleSourceParams::validate() const {
  require_param(points >= 16, "SampleSourceParams.points", ">= 16", points);
  require_param(variants >= 1, "SampleSourceParams.variants", ">= 1", variants);
  require_param(threads >= 1, "SampleSourceParams.threads", ">= 1", threads);
  sensor.validate();
  if (use_radius_filter) filter.validate("SampleSourceParams.filter");
  dbscan.validate("SampleSourceParams.dbscan");
}

SampleSet make_primitive_samples(const SampleSourceParams& params, Split split, int frames) {
  params.validate();
  require_param(frames >= 1, "make_primitive_samples.frames", ">= 1", frames);
  const Stopwatch clock;
  const std::uint64_t seed = split_seed(params.seed, split);

  synth::PrimitiveSetParams set;
  set.variants = params.variants;
  set.model.surface_points = 0;  // only the meshes are drawn here
  const std::vector<synth::SynthObject> models = synth::make_primitive_objects(seed, set);

  synth::SynthParams frame_params;
  frame_params.layout = synth::LayoutKind::single;
  frame_params.scenes = 1;
  frame_params.images_per_scene = frames;
  frame_params.sensor = params.sensor;
  frame_params.seed = seed;
  frame_params.render.shade = false;
  frame_params.write_masks = false;
  frame_params.single.top_view = params.top_view;

  // Frame i goes to thread i mod T; each frame depends only on its id, so the samples are the same
  // for every thread count.
  std::vector<ObjectPointsResult> results(static_cast<std::size_t>(frames));
  std::vector<int> obj_of(static_cast<std::size_t>(frames), 0);
  std::vector<Eigen::Isometry3d> pose_of(static_cast<std::size_t>(frames), Eigen::Isometry3d::Identity());
  std::vector<Eigen::Isometry3d> world_of = pose_of;
  std::vector<PointCloud> cluster_of(params.keep_cluster ? static_cast<std::size_t>(frames) : 0);
  const int threads = std::min(params.threads, frames);
  auto work = [&](int t) {
    synth::FrameGenerator generator(models, frame_params);
    synth::SynthFrame frame;
    PointCloud cloud;
    for (int i = t; i < frames; i += threads) {
      generator.make(0, i, frame, /*with_gt_info=*/false);
      geometry::depth_to_cloud(frame.depth, frame_params.camera, {}, cloud);
      const auto k = static_cast<std::size_t>(i);
      results[k] = frame_object(cloud, params, mix(seed + static_cast<std::uint64_t>(i)),
                                params.keep_cluster ? &cluster_of[k] : nullptr);
      obj_of[k] = frame.gt.front().obj_id;
      pose_of[k] = frame.gt.front().T_cam_obj;
      world_of[k] = frame.T_world_cam;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();

  SampleSet out;
  out.frames = frames;
  for (int i = 0; i < frames; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!results[k].ok()) {
      ++out.skipped;
      continue;
    }
    PrimitiveSample s;
    s.points = std::move(results[k].points);
    s.obj_id = obj_of[k];
    for (const synth::SynthObject& m : models) {
      if (m.obj_id() == s.obj_id) s.model = m.model;
    }
    s.label = (obj_of[k] - 1) % static_cast<int>(synth::kPrimitiveKinds.size());  // make_primitive_objects' ids
    s.image = i;
    s.T_cam_obj = pose_of[k];
    s.T_world_cam = world_of[k];
    if (params.keep_cluster) s.cluster = std::move(cluster_of[k]);
    out.samples.push_back(std::move(s));
  }
  out.seconds = clock.seconds();
  return out;
}

}  // namespace pose6d::learn
