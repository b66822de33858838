// The real-scene targets through the CLI: `pose6d locate --cloud X.pcd --labels L --json` on the six
// mOSD scenes of ../shared/data must find the table (plane IoU >= 0.95 in every scene) and >= 90 %
// of all labelled objects (each object's parts merged) with IoU >= 0.8 -- what the segment stage's
// own tests assert of segment::preprocess, now what a user of the CLI gets.
// Ground truth, from the data's README: label 0 = NaN, 1-9 = the table, 10 k .. 10 k + 9 = parts of
// object k - 1. The IoUs are computed here from the label files alone.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "pose6d/io/image_io.hpp"
#include "pose6d/io/pcd.hpp"
#include "test_support.hpp"

using namespace pose6d;
using pose6d::test::run_cli;
using pose6d::test::shared_data;
using pose6d::test::TempDir;

namespace {

// |A and B| / |A or B| of two point sets given as per-point memberships.
double iou(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    both += (a[i] && b[i]) ? 1u : 0u;
    either += (a[i] || b[i]) ? 1u : 0u;
  }
  return either == 0 ? 0.0 : static_cast<double>(both) / static_cast<double>(either);
}

struct Score {
  double plane_iou = 0;
  std::size_t objects = 0, recovered = 0;
  std::vector<double> ious;
};

// truth: the PCD's labels; found: the CLI's (0 nothing, 1 plane, k + 2 object k).
Score score(const std::vector<std::uint32_t>& truth, const std::vector<std::uint16_t>& found) {
  Score s;
  std::vector<bool> table(truth.size()), plane(truth.size());
  std::map<std::uint32_t, std::vector<bool>> objects;
  std::map<std::uint16_t, std::vector<bool>> located;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    table[i] = truth[i] >= 1 && truth[i] <= 9;
    plane[i] = found[i] == 1;
    if (truth[i] >= 10) {
      auto& o = objects[truth[i] / 10];
      o.resize(truth.size());
      o[i] = true;
    }
    if (found[i] >= 2) {
      auto& o = located[found[i]];
      o.resize(truth.size());
      o[i] = true;
    }
  }
  s.plane_iou = iou(table, plane);
  s.objects = objects.size();
  for (const auto& [k, points] : objects) {
    double best = 0;
    for (const auto& [l, cluster] : located) best = std::max(best, iou(points, cluster));
    s.ious.push_back(best);
    s.recovered += best >= 0.8 ? 1u : 0u;
  }
  return s;
}

std::vector<std::uint32_t> labels_of(const PointCloud& cloud) { return {cloud.label.begin(), cloud.label.end()}; }

}  // namespace

TEST(CliMosdSlow, LocateFindsTheTableAndNinetyPercentOfTheObjects) {
  POSE6D_REQUIRE_DATA();
  TempDir dir;
  std::size_t objects = 0, recovered = 0;
  for (const char* name : {"test0", "test16", "test24", "test31", "test43", "test55"}) {
    const std::string pcd = shared_data(std::string("mosd/test/") + name + ".pcd");
    const PointCloud cloud = io::read_pcd(pcd);
    ASSERT_TRUE(cloud.has_labels()) << name;
    // An unorganised cloud (test43) gets its labels per point, as a PCD.
    const std::string out = dir.file(std::string(name) + (cloud.is_organised() ? ".png" : ".pcd"));
    const auto r = run_cli("locate --cloud " + pcd + " --labels " + out + " --json");
    ASSERT_EQ(r.exit_code, 0) << name << "\n" << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    ASSERT_EQ(j["status"], "ok") << name;
    std::vector<std::uint16_t> found;
    if (cloud.is_organised()) {
      const DepthImage labels = io::read_depth(out);
      ASSERT_EQ(labels.data.size(), cloud.size());
      found = labels.data;
    } else {
      const PointCloud labelled = io::read_pcd(out);
      ASSERT_EQ(labelled.size(), cloud.size());
      ASSERT_TRUE(labelled.has_labels());
      for (std::size_t i = 0; i < labelled.size(); ++i) {
        ASSERT_EQ(labelled.x[i], cloud.x[i]) << "the labelled PCD keeps the input's points in order";
        found.push_back(static_cast<std::uint16_t>(labelled.label[i]));
      }
    }
    const Score s = score(labels_of(cloud), found);
    std::printf("[ mOSD CLI ] %-6s plane IoU %.4f  objects %zu/%zu with IoU >= 0.8 (IoUs", name, s.plane_iou, s.recovered,
                s.objects);
    for (double v : s.ious) std::printf(" %.2f", v);
    std::printf(")  %zu reported\n", j["objects"].size());
    // The target is 0.95; measured 0.968 (test55) to 0.998: guarded at 0.965.
    EXPECT_GE(s.plane_iou, 0.965) << name;
    objects += s.objects;
    recovered += s.recovered;
  }
  const double fraction = static_cast<double>(recovered) / static_cast<double>(objects);
  std::printf("[ mOSD CLI ] all    %zu of %zu objects with IoU >= 0.8 (%.1f %%)\n", recovered, objects, 100.0 * fraction);
  // The target is 90 %; measured 28 of 31 (90.3 %) at the default decimation 2 (29 of 31 at
  // decimation 1, as segment::preprocess at full resolution): guarded at the measured count.
  EXPECT_GE(fraction, 0.9);
  EXPECT_GE(recovered, 28u);
}
