// Every parameter struct of the segment stage checks itself: validate() throws InvalidArgument with
// "<struct>.<field> must be <allowed range>, got <value>", a nested struct is named by its field
// path from the parent, and the stage functions report exactly what validate() reports. The
// expected messages are written out here by hand, not built by the code under test.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/segment/segment.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::segment;

namespace {

constexpr double kNaNd = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfd = std::numeric_limits<double>::infinity();
using pose6d::kPi;

// One bad value of one field and the whole message validate() must give for it.
template <class P>
struct BadCase {
  std::function<void(P&)> spoil;
  std::string message;
};

// Each case, applied to the defaults, must throw exactly its message; the defaults themselves are
// valid.
template <class P>
void expect_messages(const std::vector<BadCase<P>>& cases) {
  EXPECT_NO_THROW(P{}.validate());
  for (const BadCase<P>& c : cases) {
    P p;
    c.spoil(p);
    EXPECT_EQ(test::message_of<InvalidArgument>([&] { p.validate(); }), c.message);
  }
}

// Each edit, applied to the defaults, leaves a valid struct (the edges of the allowed ranges).
template <class P>
void expect_accepted(const std::vector<std::function<void(P&)>>& edits) {
  for (std::size_t k = 0; k < edits.size(); ++k) {
    P p;
    edits[k](p);
    EXPECT_NO_THROW(p.validate()) << "edit " << k;
  }
}

// A small organised cloud (a 4 x 4 patch of a plane at z = 1) for the stage functions.
PointCloud patch() {
  PointCloud c;
  c.width = 4;
  c.height = 4;
  for (int v = 0; v < 4; ++v) {
    for (int u = 0; u < 4; ++u) {
      c.x.push_back(0.01f * static_cast<float>(u));
      c.y.push_back(0.01f * static_cast<float>(v));
      c.z.push_back(1.0f);
    }
  }
  return c;
}

Indices indices_of_all(const PointCloud& c) {
  Indices idx(c.size());
  for (std::uint32_t i = 0; i < idx.size(); ++i) idx[i] = i;
  return idx;
}

}  // namespace

TEST(SegmentParams, NeighbourhoodParamsNamesEachField) {
  expect_messages<NeighbourhoodParams>({
      {[](auto& p) { p.max_window_px = 0; }, "NeighbourhoodParams.max_window_px must be in [1, 15], got 0"},
      {[](auto& p) { p.max_window_px = 16; }, "NeighbourhoodParams.max_window_px must be in [1, 15], got 16"},
      {[](auto& p) { p.focal_px = -1.0; },
       "NeighbourhoodParams.focal_px must be finite and >= 0 (0 = estimate), got -1"},
      {[](auto& p) { p.focal_px = kNaNd; },
       "NeighbourhoodParams.focal_px must be finite and >= 0 (0 = estimate), got nan"},
      {[](auto& p) { p.focal_px = kInfd; },
       "NeighbourhoodParams.focal_px must be finite and >= 0 (0 = estimate), got inf"},
  });
  expect_accepted<NeighbourhoodParams>({
      [](auto& p) { p.max_window_px = 1; },
      [](auto& p) { p.max_window_px = 15; },
      [](auto& p) { p.focal_px = 617.3; },
      [](auto& p) { p.use_organisation = false; },
  });
  // A parent names it by its own field path.
  NeighbourhoodParams p;
  p.max_window_px = -3;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { p.validate("Parent.window"); }),
            "Parent.window.max_window_px must be in [1, 15], got -3");
}

TEST(SegmentParams, ZClipParamsNamesEachField) {
  expect_messages<ZClipParams>({
      {[](auto& p) { p.min_z_m = kNaNd; }, "ZClipParams.min_z_m must be a number (not NaN), got nan"},
      {[](auto& p) { p.max_z_m = kNaNd; }, "ZClipParams.max_z_m must be a number (not NaN), got nan"},
      {[](auto& p) {
         p.min_z_m = 2.0;
         p.max_z_m = 1.5;
       },
       "ZClipParams.min_z_m must be <= max_z_m (1.5), got 2"},
  });
  expect_accepted<ZClipParams>({
      [](auto& p) { p.min_z_m = -kInfd; },
      [](auto& p) { p.min_z_m = p.max_z_m = 0.8; },  // an empty range is not an error
      [](auto& p) {
        p.roi_width = 10;  // any roi: whether it fits is a question of the cloud
        p.roi_height = 10;
      },
  });
}

TEST(SegmentParams, PlaneFitParamsNamesEachField) {
  expect_messages<PlaneFitParams>({
      {[](auto& p) { p.distance_threshold_m = 0.0; },
       "PlaneFitParams.distance_threshold_m must be finite and > 0, got 0"},
      {[](auto& p) { p.distance_threshold_m = kInfd; },
       "PlaneFitParams.distance_threshold_m must be finite and > 0, got inf"},
      {[](auto& p) { p.max_iterations = 0; }, "PlaneFitParams.max_iterations must be >= 1, got 0"},
      {[](auto& p) { p.min_iterations = -1; }, "PlaneFitParams.min_iterations must be >= 0, got -1"},
      {[](auto& p) { p.confidence = 0.0; },
       "PlaneFitParams.confidence must be > 0 (>= 1 disables adaptive stopping), got 0"},
      {[](auto& p) { p.confidence = kNaNd; },
       "PlaneFitParams.confidence must be > 0 (>= 1 disables adaptive stopping), got nan"},
      {[](auto& p) { p.refit_rounds = -2; }, "PlaneFitParams.refit_rounds must be >= 0, got -2"},
      {[](auto& p) { p.min_inlier_fraction = 1.5; }, "PlaneFitParams.min_inlier_fraction must be in [0, 1], got 1.5"},
      {[](auto& p) { p.min_inlier_fraction = -0.1; },
       "PlaneFitParams.min_inlier_fraction must be in [0, 1], got -0.1"},
      {[](auto& p) { p.axis = Eigen::Vector3f(0.0f, std::nanf(""), 1.0f); },
       "PlaneFitParams.axis must be finite, got (0, nan, 1)"},
      {[](auto& p) { p.max_axis_angle_rad = kNaNd; },
       "PlaneFitParams.max_axis_angle_rad must be a number (not NaN), got nan"},
      {[](auto& p) { p.threads = 0; }, "PlaneFitParams.threads must be >= 1, got 0"},
  });
  expect_accepted<PlaneFitParams>({
      [](auto& p) { p.max_iterations = 1; },
      [](auto& p) { p.min_iterations = 0; },
      [](auto& p) { p.confidence = kInfd; },  // like every confidence >= 1: no adaptive stop
      [](auto& p) { p.refit_rounds = 0; },
      [](auto& p) { p.min_inlier_fraction = 0.0; },
      [](auto& p) { p.min_inlier_fraction = 1.0; },
      [](auto& p) { p.sample_size = 0; },
      [](auto& p) { p.axis = Eigen::Vector3f(0, 0, 1); },
  });
}

TEST(SegmentParams, PlaneRemovalParamsNamesEachField) {
  expect_messages<PlaneRemovalParams>({
      {[](auto& p) { p.distance_m = -0.01; }, "PlaneRemovalParams.distance_m must be finite and >= 0, got -0.01"},
      {[](auto& p) { p.distance_m = kNaNd; }, "PlaneRemovalParams.distance_m must be finite and >= 0, got nan"},
      {[](auto& p) { p.max_height_m = 0.005; },
       "PlaneRemovalParams.max_height_m must be >= distance_m (0.01), got 0.005"},
      {[](auto& p) { p.max_height_m = kNaNd; },
       "PlaneRemovalParams.max_height_m must be >= distance_m (0.01), got nan"},
      {[](auto& p) { p.threads = -1; }, "PlaneRemovalParams.threads must be >= 1, got -1"},
  });
  expect_accepted<PlaneRemovalParams>({
      [](auto& p) { p.distance_m = 0.0; },
      [](auto& p) { p.max_height_m = p.distance_m; },
      [](auto& p) { p.keep_below = true; },
  });
}

TEST(SegmentParams, RadiusFilterParamsNamesEachField) {
  expect_messages<RadiusFilterParams>({
      {[](auto& p) { p.radius_m = 0.0; }, "RadiusFilterParams.radius_m must be finite and > 0, got 0"},
      {[](auto& p) { p.radius_m = kNaNd; }, "RadiusFilterParams.radius_m must be finite and > 0, got nan"},
      {[](auto& p) { p.min_neighbours = -1; }, "RadiusFilterParams.min_neighbours must be >= 0, got -1"},
      {[](auto& p) { p.neighbourhood.max_window_px = 0; },
       "RadiusFilterParams.neighbourhood.max_window_px must be in [1, 15], got 0"},
      {[](auto& p) { p.neighbourhood.focal_px = -5.0; },
       "RadiusFilterParams.neighbourhood.focal_px must be finite and >= 0 (0 = estimate), got -5"},
      {[](auto& p) { p.threads = 0; }, "RadiusFilterParams.threads must be >= 1, got 0"},
  });
  expect_accepted<RadiusFilterParams>({[](auto& p) { p.min_neighbours = 0; }});
}

TEST(SegmentParams, DbscanParamsNamesEachField) {
  expect_messages<DbscanParams>({
      {[](auto& p) { p.eps_m = -0.01; }, "DbscanParams.eps_m must be finite and > 0, got -0.01"},
      {[](auto& p) { p.eps_m = kInfd; }, "DbscanParams.eps_m must be finite and > 0, got inf"},
      {[](auto& p) { p.min_points = 0; }, "DbscanParams.min_points must be >= 1, got 0"},
      {[](auto& p) { p.neighbourhood.max_window_px = 16; },
       "DbscanParams.neighbourhood.max_window_px must be in [1, 15], got 16"},
      {[](auto& p) { p.neighbourhood.focal_px = kNaNd; },
       "DbscanParams.neighbourhood.focal_px must be finite and >= 0 (0 = estimate), got nan"},
      {[](auto& p) { p.threads = 0; }, "DbscanParams.threads must be >= 1, got 0"},
  });
  expect_accepted<DbscanParams>({
      [](auto& p) { p.min_points = 1; },
      [](auto& p) { p.min_cluster_points = 0; },
  });
}

TEST(SegmentParams, SurfaceBreakParamsNamesEachField) {
  expect_messages<SurfaceBreakParams>({
      {[](auto& p) { p.normal_radius_m = kNaNd; },
       "SurfaceBreakParams.normal_radius_m must be finite and > 0, got nan"},
      {[](auto& p) { p.concave_angle_rad = 0.0; }, "SurfaceBreakParams.concave_angle_rad must be in (0, pi], got 0"},
      {[](auto& p) { p.concave_angle_rad = 3.5; }, "SurfaceBreakParams.concave_angle_rad must be in (0, pi], got 3.5"},
      {[](auto& p) { p.max_gap_m = -1.0; }, "SurfaceBreakParams.max_gap_m must be finite and > 0, got -1"},
      {[](auto& p) { p.neighbourhood.max_window_px = 0; },
       "SurfaceBreakParams.neighbourhood.max_window_px must be in [1, 15], got 0"},
      {[](auto& p) { p.threads = 0; }, "SurfaceBreakParams.threads must be >= 1, got 0"},
  });
  expect_accepted<SurfaceBreakParams>({
      [](auto& p) { p.concave_angle_rad = kPi; },
      [](auto& p) { p.min_piece_points = 0; },
  });
}

TEST(SegmentParams, OcclusionMergeParamsNamesEachField) {
  expect_messages<OcclusionMergeParams>({
      {[](auto& p) { p.plane_distance_m = 0.0; },
       "OcclusionMergeParams.plane_distance_m must be finite and > 0, got 0"},
      {[](auto& p) { p.occluder_margin_m = kInfd; },
       "OcclusionMergeParams.occluder_margin_m must be finite and > 0, got inf"},
      {[](auto& p) { p.neighbourhood.max_window_px = 0; },
       "OcclusionMergeParams.neighbourhood.max_window_px must be in [1, 15], got 0"},
  });
}

TEST(SegmentParams, ProjectionParamsNamesEachField) {
  expect_messages<ProjectionParams>({
      {[](auto& p) { p.focal_px = -1.0; }, "ProjectionParams.focal_px must be finite and >= 0 (0 = estimate), got -1"},
      {[](auto& p) { p.pixel_density = 0.0; }, "ProjectionParams.pixel_density must be finite and > 0, got 0"},
      {[](auto& p) { p.max_pixels = 15; }, "ProjectionParams.max_pixels must be >= 16, got 15"},
  });
  expect_accepted<ProjectionParams>({[](auto& p) { p.max_pixels = 16; }});
}

TEST(SegmentParams, FarthestPointParamsNamesEachField) {
  expect_messages<FarthestPointParams>({
      {[](auto& p) { p.count = 0; }, "FarthestPointParams.count must be >= 1, got 0"},
      {[](auto& p) { p.threads = 0; }, "FarthestPointParams.threads must be >= 1, got 0"},
  });
  expect_accepted<FarthestPointParams>({[](auto& p) { p.count = 1; }});
}

// The stage functions check their parameters with validate(): the same message, before the input
// is looked at (an empty selection does not hide a bad parameter).
TEST(SegmentParams, StageFunctionsReportTheStructsMessage) {
  const PointCloud c = patch();
  const Indices none;
  ZClipParams clip;
  clip.max_z_m = kNaNd;
  ZClipResult clipped;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { clip_z(c, none, clip, clipped); }),
            "ZClipParams.max_z_m must be a number (not NaN), got nan");
  PlaneFitParams fit;
  fit.max_iterations = 0;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { fit_plane(c, none, fit); }),
            "PlaneFitParams.max_iterations must be >= 1, got 0");
  PlaneRemovalParams removal;
  removal.threads = 0;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { remove_plane(c, Plane{}, removal); }),
            "PlaneRemovalParams.threads must be >= 1, got 0");
  RadiusFilterParams filter;
  filter.radius_m = -1.0;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { radius_filter(c, none, filter); }),
            "RadiusFilterParams.radius_m must be finite and > 0, got -1");
  DbscanParams db;
  db.neighbourhood.max_window_px = 0;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { dbscan(c, indices_of_all(c), db); }),
            "DbscanParams.neighbourhood.max_window_px must be in [1, 15], got 0");
  SurfaceBreakParams breaks;
  breaks.max_gap_m = 0.0;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { split_surface_breaks(c, Clusters{}, breaks); }),
            "SurfaceBreakParams.max_gap_m must be finite and > 0, got 0");
  OcclusionMergeParams merge;
  merge.plane_distance_m = kNaNd;
  Clusters merged;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { merge_occluded_parts(c, Clusters{}, merge, merged); }),
            "OcclusionMergeParams.plane_distance_m must be finite and > 0, got nan");
  ProjectionParams projection;
  projection.pixel_density = -2.0;
  OrganisedProjection projected;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { organise_by_projection(c, none, projection, projected); }),
            "ProjectionParams.pixel_density must be finite and > 0, got -2");
  FarthestPointParams fps;
  fps.count = 0;
  EXPECT_EQ(test::message_of<InvalidArgument>([&] { farthest_point_sampling(c, indices_of_all(c), fps); }),
            "FarthestPointParams.count must be >= 1, got 0");
}
