#pragma once
// A disk cache of registration's model side: the point-pair table (PpfModel) and the points ICP
// fits, per object, so that a run loads in milliseconds what takes a second to build.
//
// One file per object, <cache dir>/ppf_obj_<id>.p6dppf, holding a format version, a checksum of the
// model it was made from (model_checksum: its mesh, points, normals and diameter as loaded, which
// is the source file's content at the loader's scale), a checksum of the parameters that shape the
// table (RegistrationModelParams), the parts, and a checksum of the parts. Nothing in it is
// trusted: a file of another version, another model or other parameters (stale), or one whose
// parts do not match their checksum or that ends early (corrupt), is rebuilt and rewritten, with
// a warning saying which and naming the file. Files are written to a temporary name and renamed,
// so a reader never sees half a file (concurrent shards may share a cache).
//
// The table is written and read only through PpfModel's accessors and ppf_model_from_parts, so a
// change of the table's layout touches this file and kPpfCacheVersion only.
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/point_cloud.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/registration/ppf.hpp"
#include "pose6d/registration/register_object.hpp"

namespace pose6d::registration {

// Bump whenever what the file holds, or what the table means, changes.
inline constexpr std::uint32_t kPpfCacheVersion = 1;

// Everything a PpfModel holds, as its accessors return it.
struct PpfModelParts {
  PpfModelParams params;
  double diameter_m = 0.0;
  double distance_step_m = 0.0;
  int distance_bins = 0, angle_bins = 0, alpha_bins = 0;
  PointCloud points;  // the sampled points with normals
  std::vector<Eigen::Isometry3f> to_local;
  std::vector<std::uint32_t> offsets;
  std::vector<PpfModel::Entry> entries;
};

// The parts of a table (copies of its accessors' values).
PpfModelParts ppf_model_parts(const PpfModel& model);
// A table from its parts, checked for consistency (throws FormatError naming what disagrees: a
// point count that is not the to_local count, offsets that are not bins + 1 long, not
// non-decreasing or not ending at the entry count, an entry's point out of range, bad params).
PpfModel ppf_model_from_parts(PpfModelParts parts);

// A checksum (64-bit, FNV-1a on words: ppf_cache.cpp) of what a model's registration side is made from: mesh vertices,
// normals and faces, surface samples with normals, and the diameter.
std::uint64_t model_checksum(const model::ObjectModel& model);
// A checksum of the parameters that shape the table and ICP points (kPpfCacheVersion included).
std::uint64_t params_checksum(const RegistrationModelParams& params);

// Where a cache goes and what happened to it.
struct ModelCache {
  std::string dir;  // the cache folder; "" = no cache (build every time)
};

enum class CacheOutcome {
  not_cached,  // no cache folder: built
  loaded,      // read from the cache
  built,       // no file yet: built and written
  rebuilt,     // the file was stale, of another version or corrupt: built and rewritten (warning says why)
};
const char* to_string(CacheOutcome outcome);

struct CachedModelReport {
  CacheOutcome outcome = CacheOutcome::not_cached;
  std::string path;     // the cache file ("" without a cache)
  std::string warning;  // why a file was not used, or why it could not be written; "" = none
  double ms = 0.0;      // building or loading, milliseconds
};

// The path of an object's cache file in `dir`.
std::string ppf_cache_path(const std::string& dir, int obj_id);

// Writes the registration model (table and ICP points) with its checksums. Throws IoError naming the
// file when it cannot be written.
void write_ppf_cache(const std::string& path, const RegistrationModel& model, std::uint64_t model_sum,
                     std::uint64_t params_sum);
// Reads one; throws FormatError naming the file and the problem (another version, another model
// or parameters: "stale", a checksum mismatch or an early end: "corrupt"), IoError when it cannot
// be opened. `object` becomes RegistrationModel::object (null for a point model).
RegistrationModel read_ppf_cache(const std::string& path, std::uint64_t model_sum, std::uint64_t params_sum,
                                 const model::ObjectModel* object);

// The registration model of `model`: a mesh model by make_registration_model's mesh overload, a
// point model (no faces) by the point overload on model::points_with_normals (the file's normals,
// or estimated from the points). With a
// cache folder, read from it when its file is current, else built and written (the report says
// which, and warns for a file not used or not written: the build is still returned). Throws what
// make_registration_model and points_with_normals throw (naming the model).
RegistrationModel cached_registration_model(const model::ObjectModel& model, const RegistrationModelParams& params,
                                            const ModelCache& cache = {}, CachedModelReport* report = nullptr);

}  // namespace pose6d::registration
