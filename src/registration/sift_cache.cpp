// The disk cache of the SIFT keypoints of textured models (sift_cache.hpp), in ppf_cache's scheme
// (cache_io.hpp): magic, version, model and parameter checksums, payload checksum, payload.
#include "pose6d/registration/sift_cache.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include <opencv2/core/version.hpp>

#include "cache_io.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"

namespace pose6d::registration {

namespace {
constexpr char kSiftMagic[8] = {'P', '6', 'D', 'S', 'I', 'F', '\r', '\n'};  // CR LF: a text-mode copy breaks it

// The header this file's caches carry (cache_io::CacheHeader).
cache_io::CacheHeader sift_header(std::uint64_t model_sum, std::uint64_t params_sum) {
  return {kSiftMagic, kSiftCacheVersion, model_sum, params_sum, "SIFT", "other SIFT parameters or another OpenCV"};
}
}  // namespace

std::string sift_cache_path(const std::string& dir, int obj_id) {
  char name[48];
  std::snprintf(name, sizeof name, "sift_obj_%06d.p6dsift", obj_id);
  return (std::filesystem::path(dir) / name).string();
}

std::uint64_t sift_model_checksum(const model::ObjectModel& model) {
  cache_io::Fnv f;
  f.vec(model.mesh.vertices);
  f.vec(model.mesh.normals);
  f.vec(model.mesh.faces);
  f.vec(model.mesh.colors);
  f.value(static_cast<std::int32_t>(model.obj_id));
  return f.h;
}

std::uint64_t sift_params_checksum(const SiftModelParams& params) {
  cache_io::Fnv f;
  f.value(kSiftCacheVersion);
  f.value(params.views);
  f.value(params.distance_m);
  f.value(params.width);
  f.value(params.height);
  f.value(params.focal_px);
  f.value(params.ambient);
  f.value(params.sift.max_keypoints);
  f.value(params.sift.contrast_threshold);
  f.value(params.sift.edge_threshold);
  f.value(params.lift.edge_radius_px);
  f.value(params.lift.max_depth_step_m);
  const std::string opencv = CV_VERSION;
  f.bytes(opencv.data(), opencv.size());
  return f.h;
}

void write_sift_cache(const std::string& path, const SiftModel& model, std::uint64_t model_sum, std::uint64_t params_sum) {
  cache_io::Writer w;
  w.value(static_cast<std::int32_t>(model.obj_id));
  w.value(static_cast<std::int32_t>(model.views));
  w.vec(model.features.points);
  w.vec(model.features.pixels);
  w.vec(model.features.views);
  w.vec(model.features.descriptors);
  cache_io::write_cache_file(path, sift_header(model_sum, params_sum), w.out);
}

SiftModel read_sift_cache(const std::string& path, std::uint64_t model_sum, std::uint64_t params_sum) {
  const std::string bytes = cache_io::read_file_bytes(path);
  cache_io::Reader r{path, bytes};
  cache_io::check_cache_header(r, sift_header(model_sum, params_sum));
  SiftModel m;
  m.obj_id = r.value<std::int32_t>();
  m.views = r.value<std::int32_t>();
  m.features.points = r.vec<Eigen::Vector3f>();
  m.features.pixels = r.vec<Eigen::Vector2f>();
  m.features.views = r.vec<int>();
  m.features.descriptors = r.vec<float>();
  const std::size_t n = m.features.points.size();
  if (m.features.pixels.size() != n || m.features.views.size() != n ||
      m.features.descriptors.size() != n * static_cast<std::size_t>(kSiftDescriptorLength)) {
    r.corrupt("keypoint arrays of different lengths");
  }
  if (r.at != bytes.size()) r.corrupt("bytes after its end");
  return m;
}

SiftModel cached_sift_model(const model::ObjectModel& model, const SiftModelParams& params, const ModelCache& cache,
                            CachedModelReport* report) {
  params.validate();
  CachedModelReport local;
  CachedModelReport& rep = report ? *report : local;
  rep = {};
  Stopwatch watch;
  if (cache.dir.empty()) {
    SiftModel m = make_sift_model(model, params);
    rep.ms = watch.ms();
    return m;
  }
  rep.path = sift_cache_path(cache.dir, model.obj_id);
  const std::uint64_t model_sum = sift_model_checksum(model);
  const std::uint64_t params_sum = sift_params_checksum(params);
  std::error_code ec;
  if (std::filesystem::exists(rep.path, ec)) {
    try {
      SiftModel m = read_sift_cache(rep.path, model_sum, params_sum);
      rep.outcome = CacheOutcome::loaded;
      rep.ms = watch.ms();
      return m;
    } catch (const Error& e) {
      rep.outcome = CacheOutcome::rebuilt;
      rep.warning = std::string(e.what()) + "; rebuilt";
    }
  } else {
    rep.outcome = CacheOutcome::built;
  }
  SiftModel m = make_sift_model(model, params);
  try {
    std::filesystem::create_directories(cache.dir, ec);
    write_sift_cache(rep.path, m, model_sum, params_sum);
  } catch (const Error& e) {
    rep.warning += std::string(rep.warning.empty() ? "" : "; ") + e.what() + " (the keypoints are used without a cache)";
  }
  rep.ms = watch.ms();
  return m;
}

}  // namespace pose6d::registration
