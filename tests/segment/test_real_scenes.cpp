// The segment chain on real scenes (../shared/data), guarded at the figures docs/benchmarks.md
// reports ("Real scenes"), not at the targets they beat (plane IoU 0.95, 90 % of the objects, milk
// IoU 0.9), so that a regression fails here long before it reaches a target:
// - mOSD (six table-top scenes with per-point labels): the plane's points match the table labels
//   with IoU >= 0.968 in every scene (each scene guarded 0.005 below its own measured IoU), and 29 of
//   the 31 labelled objects (each object's parts merged) come out as one cluster with IoU >= 0.8
//   (guarded per scene and in all: counts, no margin);
// - PCL's milk scene: the cluster holding the milk carton matches milk.pcd with IoU 0.982 (guard 0.975).
// The chain is deterministic for a seed (Determinism.* tests): the margins leave room for changes
// of floating-point order, not for a worse segmentation. These read whole scenes: suite names end in
// Slow, so the sanitizer stage leaves them to the normal build (scripts/sanitize.sh).
// Label semantics (data README): 0 = NaN, 1-9 = table, 10 k .. 10 k + 9 = parts of object k - 1.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <unordered_set>
#include <vector>

#include "pose6d/io/pcd.hpp"
#include "pose6d/segment/pipeline.hpp"
#include "scenes.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::segment;

namespace {

struct SceneScore {
  double plane_iou = 0;
  std::size_t objects = 0, recovered = 0;
  std::vector<double> object_iou;
  double ms = 0;
};

SceneScore score_mosd(const PointCloud& cloud, const PreprocessResult& r) {
  SceneScore s;
  Indices table;
  std::map<std::uint32_t, Indices> objects;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint32_t l = cloud.label[i];
    if (l >= 1 && l <= 9) table.push_back(static_cast<std::uint32_t>(i));
    if (l >= 10) objects[l / 10].push_back(static_cast<std::uint32_t>(i));
  }
  s.plane_iou = test::iou(r.removal.plane, table);
  s.objects = objects.size();
  for (const auto& [k, pts] : objects) {
    double best = 0;
    for (const Indices& c : r.objects.clusters) best = std::max(best, test::iou(c, pts));
    s.object_iou.push_back(best);
    s.recovered += best >= 0.8 ? 1u : 0u;
  }
  s.ms = r.times.total_ms;
  return s;
}

}  // namespace

TEST(RealScenesSlow, MosdPlaneAndObjects) {
  POSE6D_REQUIRE_DATA();
  // Measured per scene (this code, standard preset): plane IoU and objects recovered of those labelled.
  struct Measured {
    const char* name;
    double plane_iou;
    std::size_t recovered, objects;
  };
  const Measured scenes[] = {{"test0", 0.9959, 2, 2},  {"test16", 0.9955, 3, 3},  {"test24", 0.9976, 2, 2},
                             {"test31", 0.9930, 3, 3}, {"test43", 0.9865, 6, 7}, {"test55", 0.9681, 13, 14}};
  std::size_t objects = 0, recovered = 0;
  for (const Measured& m : scenes) {
    const char* name = m.name;
    const PointCloud cloud = io::read_pcd(test::shared_data(std::string("mosd/test/") + name + ".pcd"));
    ASSERT_TRUE(cloud.has_labels());
    const PreprocessResult r = preprocess(cloud);
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    const SceneScore s = score_mosd(cloud, r);
    std::printf("[ mOSD     ] %-6s %s  plane IoU %.4f  objects %zu/%zu with IoU >= 0.8  (IoUs", name,
                cloud.is_organised() ? "organised  " : "unorganised", s.plane_iou, s.recovered, s.objects);
    for (double v : s.object_iou) std::printf(" %.2f", v);
    std::printf(")  %.1f ms\n", s.ms);
    EXPECT_GE(s.plane_iou, m.plane_iou - 0.005) << name;  // guard: 0.005 below the measured IoU
    EXPECT_EQ(s.objects, m.objects) << name;
    EXPECT_GE(s.recovered, m.recovered) << name;  // a count: no margin
    objects += s.objects;
    recovered += s.recovered;
  }
  const double fraction = static_cast<double>(recovered) / static_cast<double>(objects);
  std::printf("[ mOSD     ] all    %zu of %zu objects recovered (%.1f %%)\n", recovered, objects, 100.0 * fraction);
  EXPECT_EQ(objects, 31u);
  EXPECT_GE(recovered, 29u);  // measured: 29 of 31 (94 %)
}

TEST(RealScenesSlow, MosdUnorganisedSceneIsFoundToo) {
  // test43 is stored without its NaNs (170986 x 1): the plane, the grid DBSCAN and the split on the
  // virtual grid must still find its seven objects (the bowl's two parts count as one object).
  POSE6D_REQUIRE_DATA();
  const PointCloud cloud = io::read_pcd(test::shared_data("mosd/test/test43.pcd"));
  ASSERT_FALSE(cloud.is_organised());
  const PreprocessResult r = preprocess(cloud);
  ASSERT_TRUE(r.ok()) << r.message;
  const SceneScore s = score_mosd(cloud, r);
  EXPECT_GE(s.recovered, 6u);
}

TEST(RealScenesSlow, PclMilkCarton) {
  POSE6D_REQUIRE_DATA();
  const PointCloud scene = io::read_pcd(test::shared_data("pcl/milk_cartoon_all_small_clorox.pcd"));
  const PointCloud milk = io::read_pcd(test::shared_data("pcl/milk.pcd"));
  // milk.pcd's points are bit-identical to scene points: find them by their bits.
  const auto key = [](float x, float y, float z) {
    std::string k(12, '\0');
    std::memcpy(&k[0], &x, 4);
    std::memcpy(&k[4], &y, 4);
    std::memcpy(&k[8], &z, 4);
    return k;
  };
  std::unordered_set<std::string> keys;
  for (std::size_t i = 0; i < milk.size(); ++i) keys.insert(key(milk.x[i], milk.y[i], milk.z[i]));
  Indices truth;
  for (std::size_t i = 0; i < scene.size(); ++i)
    if (scene.valid(i) && keys.count(key(scene.x[i], scene.y[i], scene.z[i]))) truth.push_back(static_cast<std::uint32_t>(i));
  ASSERT_EQ(truth.size(), milk.size());

  const PreprocessResult r = preprocess(scene);
  ASSERT_TRUE(r.ok()) << r.message;
  // The cluster holding most of the carton.
  std::size_t best = 0, most = 0;
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    std::size_t in = 0;
    for (std::uint32_t i : r.objects.clusters[k]) in += std::binary_search(truth.begin(), truth.end(), i) ? 1u : 0u;
    if (in > most) {
      most = in;
      best = k;
    }
  }
  ASSERT_GT(most, 0u);
  const double v = test::iou(r.objects.clusters[best], truth);
  std::printf("[ PCL milk ] milk carton IoU %.4f (cluster %zu of %zu, %zu points; milk.pcd %zu)  %.1f ms\n", v, best,
              r.objects.size(), r.objects.clusters[best].size(), truth.size(), r.times.total_ms);
  EXPECT_GE(v, 0.975);  // measured: 0.982
}
