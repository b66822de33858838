// The disk cache of registration's model side (ppf_cache.hpp): a versioned binary file per object,
// checked by three checksums before anything in it is used.
#include "pose6d/registration/ppf_cache.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>

#include "cache_io.hpp"
#include "pose6d/core/error.hpp"
#include "pose6d/core/stopwatch.hpp"
#include "pose6d/model/point_model.hpp"

namespace fs = std::filesystem;

namespace pose6d::registration {

namespace {

constexpr char kMagic[8] = {'P', '6', 'D', 'P', 'P', 'F', '\r', '\n'};  // CR LF: a text-mode copy breaks it

// The header this file's caches carry (cache_io::CacheHeader).
cache_io::CacheHeader ppf_header(std::uint64_t model_sum, std::uint64_t params_sum) {
  return {kMagic, kPpfCacheVersion, model_sum, params_sum, "model", "other registration parameters"};
}

using cache_io::Fnv;
using cache_io::Reader;
using cache_io::Writer;

}  // namespace

PpfModelParts ppf_model_parts(const PpfModel& model) {
  PpfModelParts p;
  p.params = model.params();
  p.diameter_m = model.diameter_m();
  p.distance_step_m = model.distance_step_m();
  p.distance_bins = model.distance_bins();
  p.angle_bins = model.angle_bins();
  p.alpha_bins = model.alpha_bins();
  p.points = model.points();
  p.to_local = model.to_local();
  p.offsets = model.offsets();
  p.entries = model.entries();
  return p;
}

PpfModel ppf_model_from_parts(PpfModelParts parts) {
  const auto bad = [](const std::string& what) { throw FormatError("ppf_model_from_parts", what); };
  try {
    parts.params.validate();
  } catch (const InvalidArgument& e) {
    bad(e.what());
  }
  if (!(parts.diameter_m > 0.0) || !(parts.distance_step_m > 0.0)) bad("diameter and distance step must be > 0");
  if (parts.distance_bins < 1 || parts.angle_bins < 1 || parts.alpha_bins < 1 || parts.alpha_bins > 32) {
    bad("bin counts out of range");
  }
  const std::size_t n = parts.points.size();
  if (n < 3 || parts.points.nx.size() != n || parts.to_local.size() != n) {
    bad(std::to_string(n) + " points with " + std::to_string(parts.points.nx.size()) + " normals and " +
        std::to_string(parts.to_local.size()) + " local frames (at least 3, all equal)");
  }
  const std::size_t keys = static_cast<std::size_t>(parts.distance_bins) * parts.angle_bins * parts.angle_bins * parts.angle_bins;
  if (parts.offsets.size() != keys + 1) {
    bad(std::to_string(parts.offsets.size()) + " offsets for " + std::to_string(keys) + " feature bins (bins + 1)");
  }
  if (parts.offsets.front() != 0 || parts.offsets.back() != parts.entries.size()) bad("offsets do not span the entries");
  for (std::size_t k = 1; k < parts.offsets.size(); ++k) {
    if (parts.offsets[k] < parts.offsets[k - 1]) bad("offsets decrease at bin " + std::to_string(k));
  }
  for (const PpfModel::Entry& e : parts.entries) {
    if (e.point >= n) bad("an entry's point " + std::to_string(e.point) + " is out of range");
  }
  PpfModel m;
  m.params_ = parts.params;
  m.diameter_m_ = parts.diameter_m;
  m.distance_step_m_ = parts.distance_step_m;
  m.distance_bins_ = parts.distance_bins;
  m.angle_bins_ = parts.angle_bins;
  m.alpha_bins_ = parts.alpha_bins;
  m.points_ = std::move(parts.points);
  m.to_local_ = std::move(parts.to_local);
  m.offsets_ = std::move(parts.offsets);
  m.entries_ = std::move(parts.entries);
  return m;
}

std::uint64_t model_checksum(const model::ObjectModel& model) {
  Fnv f;
  f.vec(model.mesh.vertices);
  f.vec(model.mesh.normals);
  f.vec(model.mesh.faces);
  f.cloud(model.surface);
  f.value(model.diameter_m);
  return f.h;
}

std::uint64_t params_checksum(const RegistrationModelParams& params) {
  Fnv f;
  f.value(kPpfCacheVersion);
  f.value(params.ppf.sampling_rel);
  f.value(params.ppf.distance_step_rel);
  f.value(params.ppf.angle_step_deg);
  f.value(params.ppf.alpha_step_deg);
  f.value(params.ppf.normal_split_deg);
  f.value(params.mesh_samples);
  f.value(params.seed);
  return f.h;
}

const char* to_string(CacheOutcome outcome) {
  switch (outcome) {
    case CacheOutcome::not_cached: return "not cached";
    case CacheOutcome::loaded: return "loaded";
    case CacheOutcome::built: return "built";
    case CacheOutcome::rebuilt: return "rebuilt";
  }
  return "?";
}

std::string ppf_cache_path(const std::string& dir, int obj_id) {
  char name[48];
  std::snprintf(name, sizeof name, "ppf_obj_%06d.p6dppf", obj_id);
  return (fs::path(dir) / name).string();
}

void write_ppf_cache(const std::string& path, const RegistrationModel& model, std::uint64_t model_sum,
                     std::uint64_t params_sum) {
  if (!model.ppf) throw InvalidArgument("write_ppf_cache: the registration model has no table");
  const PpfModelParts parts = ppf_model_parts(*model.ppf);
  Writer w;
  w.value(static_cast<std::int32_t>(model.obj_id));
  w.value(model.diameter_m);
  w.cloud(model.icp_points);
  w.value(parts.params);
  w.value(parts.diameter_m);
  w.value(parts.distance_step_m);
  w.value(static_cast<std::int32_t>(parts.distance_bins));
  w.value(static_cast<std::int32_t>(parts.angle_bins));
  w.value(static_cast<std::int32_t>(parts.alpha_bins));
  w.cloud(parts.points);
  std::vector<float> frames;  // each T_m's 4x4 matrix, column-major (Eigen's storage)
  frames.reserve(parts.to_local.size() * 16);
  for (const Eigen::Isometry3f& T : parts.to_local) frames.insert(frames.end(), T.data(), T.data() + 16);
  w.vec(frames);
  w.vec(parts.offsets);
  w.vec(parts.entries);
  cache_io::write_cache_file(path, ppf_header(model_sum, params_sum), w.out);
}

RegistrationModel read_ppf_cache(const std::string& path, std::uint64_t model_sum, std::uint64_t params_sum,
                                 const model::ObjectModel* object) {
  const std::string bytes = cache_io::read_file_bytes(path);
  Reader r{path, bytes};
  cache_io::check_cache_header(r, ppf_header(model_sum, params_sum));

  RegistrationModel m;
  m.obj_id = r.value<std::int32_t>();
  m.diameter_m = r.value<double>();
  m.icp_points = r.cloud();
  PpfModelParts parts;
  parts.params = r.value<PpfModelParams>();
  parts.diameter_m = r.value<double>();
  parts.distance_step_m = r.value<double>();
  parts.distance_bins = r.value<std::int32_t>();
  parts.angle_bins = r.value<std::int32_t>();
  parts.alpha_bins = r.value<std::int32_t>();
  parts.points = r.cloud();
  const std::vector<float> frames = r.vec<float>();
  if (frames.size() % 16 != 0) r.corrupt("a local frame array of " + std::to_string(frames.size()) + " floats");
  parts.to_local.resize(frames.size() / 16);
  for (std::size_t i = 0; i < parts.to_local.size(); ++i) {
    std::memcpy(parts.to_local[i].data(), frames.data() + 16 * i, 16 * sizeof(float));
  }
  parts.offsets = r.vec<std::uint32_t>();
  parts.entries = r.vec<PpfModel::Entry>();
  if (r.at != bytes.size()) r.corrupt("bytes after its end");
  try {
    m.ppf = std::make_shared<const PpfModel>(ppf_model_from_parts(std::move(parts)));
  } catch (const FormatError& e) {
    r.corrupt(e.what());
  }
  if (object && object->obj_id != m.obj_id) {
    throw FormatError(path, "stale model cache (of object " + std::to_string(m.obj_id) + ", not " +
                      std::to_string(object->obj_id) + ")");
  }
  m.object = object && !object->mesh.faces.empty() ? object : nullptr;
  return m;
}

RegistrationModel cached_registration_model(const model::ObjectModel& model, const RegistrationModelParams& params,
                                            const ModelCache& cache, CachedModelReport* report) {
  params.validate();
  CachedModelReport local;
  CachedModelReport& rep = report ? *report : local;
  rep = {};
  Stopwatch watch;
  const auto build = [&] {
    if (!model.mesh.faces.empty()) return make_registration_model(model, params);
    // A point model (a scan without faces): its points with the file's normals, or estimated ones.
    RegistrationModel m =
        make_registration_model(model.obj_id, model::points_with_normals(model), model.diameter_m, params);
    return m;
  };
  if (cache.dir.empty()) {
    RegistrationModel m = build();
    rep.ms = watch.ms();
    return m;
  }
  rep.path = ppf_cache_path(cache.dir, model.obj_id);
  const std::uint64_t model_sum = model_checksum(model);
  const std::uint64_t params_sum = params_checksum(params);
  std::error_code ec;
  if (fs::exists(rep.path, ec)) {
    try {
      RegistrationModel m = read_ppf_cache(rep.path, model_sum, params_sum, &model);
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
  RegistrationModel m = build();
  try {
    fs::create_directories(cache.dir, ec);
    write_ppf_cache(rep.path, m, model_sum, params_sum);
  } catch (const Error& e) {
    rep.warning += std::string(rep.warning.empty() ? "" : "; ") + e.what() + " (the table is used without a cache)";
  }
  rep.ms = watch.ms();
  return m;
}

}  // namespace pose6d::registration
