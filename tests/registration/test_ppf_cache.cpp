// The disk cache of the model side: a cached table is the built one exactly; a stale, foreign-version,
// damaged or truncated file is rebuilt with a warning naming it, never used.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "pose6d/core/error.hpp"
#include "pose6d/registration/ppf_cache.hpp"
#include "pose6d/registration/register_frame.hpp"
#include "registration_fixtures.hpp"

namespace {

using namespace pose6d;
using namespace pose6d::registration;
namespace fs = std::filesystem;

// The LM-O cat (obj 6) with a coarser table than the default (fast to build), the same every time.
RegistrationModelParams small_params() {
  RegistrationModelParams p;
  p.ppf.sampling_rel = 0.08;
  p.mesh_samples = 5000;
  return p;
}

void expect_same_model(const RegistrationModel& a, const RegistrationModel& b) {
  EXPECT_EQ(a.obj_id, b.obj_id);
  EXPECT_EQ(a.diameter_m, b.diameter_m);
  EXPECT_EQ(a.icp_points.x, b.icp_points.x);
  EXPECT_EQ(a.icp_points.nz, b.icp_points.nz);
  ASSERT_TRUE(a.ppf && b.ppf);
  EXPECT_EQ(a.ppf->points().x, b.ppf->points().x);
  EXPECT_EQ(a.ppf->points().ny, b.ppf->points().ny);
  EXPECT_EQ(a.ppf->offsets(), b.ppf->offsets());
  ASSERT_EQ(a.ppf->entries().size(), b.ppf->entries().size());
  for (std::size_t i = 0; i < a.ppf->entries().size(); ++i) {
    ASSERT_EQ(a.ppf->entries()[i].point, b.ppf->entries()[i].point) << i;
    ASSERT_EQ(a.ppf->entries()[i].alpha, b.ppf->entries()[i].alpha) << i;
  }
  ASSERT_EQ(a.ppf->to_local().size(), b.ppf->to_local().size());
  for (std::size_t i = 0; i < a.ppf->to_local().size(); ++i)
    ASSERT_TRUE(a.ppf->to_local()[i].matrix() == b.ppf->to_local()[i].matrix()) << i;
  EXPECT_EQ(a.ppf->distance_bins(), b.ppf->distance_bins());
  EXPECT_EQ(a.ppf->alpha_bins(), b.ppf->alpha_bins());
  EXPECT_EQ(a.ppf->distance_step_m(), b.ppf->distance_step_m());
}

// Overwrites `n` bytes of the file at `offset`.
void patch(const std::string& path, std::size_t offset, const void* bytes, std::size_t n) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  f.write(static_cast<const char*>(bytes), static_cast<std::streamsize>(n));
}

TEST(PpfCache, LoadedTableIsTheBuiltOneAndMatchesTheSame) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(6);
  test::TempDir dir;
  const ModelCache cache{dir.file("cache")};
  CachedModelReport first, second;
  const RegistrationModel built = cached_registration_model(m, small_params(), cache, &first);
  EXPECT_EQ(first.outcome, CacheOutcome::built);
  EXPECT_TRUE(first.warning.empty()) << first.warning;
  EXPECT_EQ(first.path, ppf_cache_path(cache.dir, 6));
  ASSERT_TRUE(fs::is_regular_file(first.path));
  const RegistrationModel loaded = cached_registration_model(m, small_params(), cache, &second);
  EXPECT_EQ(second.outcome, CacheOutcome::loaded);
  EXPECT_TRUE(second.warning.empty()) << second.warning;
  expect_same_model(built, loaded);
  EXPECT_EQ(loaded.object, &m);  // a mesh model: verification can draw it

  // The same hypotheses from either table on a rendered frame.
  std::mt19937_64 rng(7);
  const RegistrationScene scene = make_registration_scene(test::rendered_kinect(m, test::random_view(rng), 3), test::lmo_camera());
  const std::vector<ObjectPose> a = register_object(built, scene), b = register_object(loaded, scene);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i].T_cam_obj.matrix() == b[i].T_cam_obj.matrix());
}

TEST(PpfCache, StaleForeignVersionCorruptAndTruncatedFilesAreRebuiltWithAWarning) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(6);
  test::TempDir dir;
  const ModelCache cache{dir.file("cache")};
  const RegistrationModel reference = cached_registration_model(m, small_params(), cache);
  const std::string path = ppf_cache_path(cache.dir, 6);
  const auto size = fs::file_size(path);

  const auto expect_rebuilt = [&](const std::string& why, const RegistrationModelParams& params) {
    CachedModelReport report;
    const RegistrationModel again = cached_registration_model(m, params, cache, &report);
    EXPECT_EQ(report.outcome, CacheOutcome::rebuilt) << why;
    test::expect_contains(report.warning, path);
    test::expect_contains(report.warning, why);
    CachedModelReport next;  // rewritten: the next run loads it
    cached_registration_model(m, params, cache, &next);
    EXPECT_EQ(next.outcome, CacheOutcome::loaded) << why;
    return again;
  };

  // Another format version (the 4 bytes after the 8-byte magic).
  const std::uint32_t version = kPpfCacheVersion + 1;
  patch(path, 8, &version, sizeof version);
  expect_same_model(expect_rebuilt("format version " + std::to_string(version), small_params()), reference);

  // One flipped byte in the middle of the table.
  char byte = 0;
  {
    std::ifstream f(path, std::ios::binary);
    f.seekg(static_cast<std::streamoff>(size / 2));
    f.read(&byte, 1);
  }
  byte = static_cast<char>(byte ^ 0x5a);
  patch(path, size / 2, &byte, 1);
  expect_same_model(expect_rebuilt("checksum does not match", small_params()), reference);

  // Cut short.
  fs::resize_file(path, size - 100);
  expect_rebuilt("corrupt model cache", small_params());

  // Not a cache at all.
  test::write_text(path, "hello");
  expect_rebuilt("corrupt model cache", small_params());

  // Other parameters: the file is stale (and is replaced by one of the new parameters).
  RegistrationModelParams other = small_params();
  other.ppf.angle_step_deg = 15.0;
  const RegistrationModel coarser = expect_rebuilt("other registration parameters", other);
  EXPECT_NE(coarser.ppf->angle_bins(), reference.ppf->angle_bins());

  // Another model under the same id.
  model::ObjectModel moved = m;
  moved.mesh.vertices[0].x() += 0.001f;
  CachedModelReport report;
  cached_registration_model(moved, other, cache, &report);
  EXPECT_EQ(report.outcome, CacheOutcome::rebuilt);
  test::expect_contains(report.warning, "made from another model");
}

TEST(PpfCache, AnUnwritableCacheWarnsAndStillBuilds) {
  POSE6D_REQUIRE_DATA();
  test::TempDir dir;
  test::write_text(dir.file("file"), "x");  // a file where the cache folder should be
  CachedModelReport report;
  const RegistrationModel m = cached_registration_model(test::lmo_models().at(6), small_params(), {dir.file("file")}, &report);
  EXPECT_TRUE(m.ppf);
  test::expect_contains(report.warning, "cannot write the model cache");
}

TEST(PpfCache, PartsThatDisagreeAreRefused) {
  POSE6D_REQUIRE_DATA();
  const RegistrationModel m = cached_registration_model(test::lmo_models().at(6), small_params());
  const PpfModelParts good = ppf_model_parts(*m.ppf);
  EXPECT_EQ(ppf_model_from_parts(good).entries().size(), m.ppf->entries().size());
  PpfModelParts p = good;
  p.offsets.pop_back();
  test::expect_contains(test::message_of<FormatError>([&] { ppf_model_from_parts(p); }), "offsets for");
  p = good;
  p.entries[3].point = static_cast<std::uint32_t>(p.points.size());
  test::expect_contains(test::message_of<FormatError>([&] { ppf_model_from_parts(p); }), "out of range");
  p = good;
  p.to_local.pop_back();
  test::expect_contains(test::message_of<FormatError>([&] { ppf_model_from_parts(p); }), "local frames");
}

TEST(PpfCache, ChecksumsFollowTheModelAndTheParameters) {
  POSE6D_REQUIRE_DATA();
  const model::ObjectModel& m = test::lmo_models().at(6);
  EXPECT_EQ(model_checksum(m), model_checksum(model::ObjectModel(m)));
  EXPECT_NE(model_checksum(m), model_checksum(test::lmo_models().at(5)));
  RegistrationModelParams p;
  const std::uint64_t base = params_checksum(p);
  p.seed = 2;
  EXPECT_NE(params_checksum(p), base);
  p = {};
  p.ppf.normal_split_deg = 31;
  EXPECT_NE(params_checksum(p), base);
}

}  // namespace
