#pragma once
// The disk cache of the SIFT model side (sift.hpp), beside the point-pair tables of ppf_cache.hpp
// and in the same scheme: one file per textured object, <cache dir>/sift_obj_<id>.p6dsift, holding
// a format version, a checksum of the model it was made from (sift_model_checksum: its mesh with
// its vertex colours, as loaded), a checksum of the parameters and of the OpenCV version whose
// SIFT made it (sift_params_checksum), the keypoints, and a checksum of them. Nothing in it is
// trusted: a file of another version, model, parameters or OpenCV (stale), or one whose content
// does not match its checksum or that ends early (corrupt), is rebuilt and rewritten with a
// warning naming the file and why. Written to a temporary name and renamed, as the tables are.
#include <cstdint>
#include <string>

#include "pose6d/model/object_model.hpp"
#include "pose6d/registration/ppf_cache.hpp"
#include "pose6d/registration/sift.hpp"

namespace pose6d::registration {

// Bump whenever what the file holds, or what it means, changes.
inline constexpr std::uint32_t kSiftCacheVersion = 1;

// The path of an object's SIFT cache file in `dir`.
std::string sift_cache_path(const std::string& dir, int obj_id);

// A checksum (ppf_cache's FNV-1a on words) of what the views are rendered from: the mesh's
// vertices, normals, faces and vertex colours.
std::uint64_t sift_model_checksum(const model::ObjectModel& model);
// A checksum of SiftModelParams, kSiftCacheVersion and the OpenCV version (its SIFT makes the
// descriptors).
std::uint64_t sift_params_checksum(const SiftModelParams& params);

// Writes the keypoints with the checksums. Throws IoError naming the file when it cannot be written.
void write_sift_cache(const std::string& path, const SiftModel& model, std::uint64_t model_sum, std::uint64_t params_sum);
// Reads one; throws FormatError naming the file and the problem ("stale": another version, model,
// parameters or OpenCV; "corrupt": a checksum mismatch, an early end, arrays of different lengths),
// IoError when it cannot be opened.
SiftModel read_sift_cache(const std::string& path, std::uint64_t model_sum, std::uint64_t params_sum);

// The SIFT model of a textured mesh model (make_sift_model), through the cache as
// cached_registration_model does (`report`: built, loaded or rebuilt, with its warning). Throws what
// make_sift_model throws (a model without faces or vertex colours, naming it).
SiftModel cached_sift_model(const model::ObjectModel& model, const SiftModelParams& params, const ModelCache& cache = {},
                            CachedModelReport* report = nullptr);

}  // namespace pose6d::registration
