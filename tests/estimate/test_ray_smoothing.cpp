// Depth noise averaged along the rays (estimate/ray_smoothing.hpp), and the top of a composite
// object (LocateParams::top_depth_m). The truth here is the exact intersection of each pixel's ray
// with the rendered plane, computed in the test, not by the code under test.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/estimate/locate_method.hpp"
#include "pose6d/estimate/plane_locator.hpp"
#include "pose6d/estimate/ray_smoothing.hpp"
#include "pose6d/synth/dataset.hpp"
#include "pose6d/synth/primitives.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "test_support.hpp"

using namespace pose6d;
using estimate::smooth_along_rays;
using estimate::smoothed_along_rays;

namespace {

constexpr std::uint32_t kWidth = 640;
constexpr double kF = 500, kCx = 320, kCy = 240;

// A block of pixels [u0, u0 + w) x [v0, v0 + h) of a tilted plane n . p = c seen by a pinhole: the
// exact points, and the same with Gaussian noise in inverse depth (a stereo camera's, in disparity).
struct Patch {
  std::vector<std::uint32_t> pixels;
  std::vector<Eigen::Vector3f> exact, noisy;
};
Patch tilted_patch(std::uint32_t u0, std::uint32_t v0, std::uint32_t w, std::uint32_t h, double inverse_sigma) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.0, -0.6, -0.8).normalized();
  const double c = -1.2;  // the plane n . p = c, about 1.2-1.6 m away, seen obliquely
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, inverse_sigma);
  Patch p;
  for (std::uint32_t v = v0; v < v0 + h; ++v) {
    for (std::uint32_t u = u0; u < u0 + w; ++u) {
      const Eigen::Vector3d ray((u - kCx) / kF, (v - kCy) / kF, 1.0);  // z = 1
      const double z = c / n.dot(ray);
      p.pixels.push_back(v * kWidth + u);
      p.exact.push_back((ray * z).cast<float>());
      p.noisy.push_back((ray / (1.0 / z + noise(rng))).cast<float>());
    }
  }
  return p;
}

double rms_depth_error(const std::vector<Eigen::Vector3f>& a, const std::vector<Eigen::Vector3f>& truth) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += std::pow(static_cast<double>(a[k].z() - truth[k].z()), 2);
  return std::sqrt(s / static_cast<double>(a.size()));
}

}  // namespace

// On a flat face the plane fit in inverse depth is exact: noise-free points stay where they are,
// the object's edge pixels too (their window is one-sided; a window mean moved them).
TEST(RaySmoothing, LeavesAFlatFaceWhereItIs) {
  Patch p = tilted_patch(100, 200, 40, 30, 0.0);
  std::vector<Eigen::Vector3f> points = p.exact;
  smooth_along_rays(p.pixels, kWidth, 3, points);
  double worst = 0;
  for (std::size_t k = 0; k < points.size(); ++k) worst = std::max(worst, static_cast<double>((points[k] - p.exact[k]).norm()));
  EXPECT_LT(worst, 2e-5);  // metres: float rounding at ~1.5 m
}

// With noise, the depth error falls by about the square root of the pixels fitted (25 in a 5 x 5
// window, less at the edges), and each point stays on its own ray.
TEST(RaySmoothing, AveragesTheNoiseAlongEachRay) {
  Patch p = tilted_patch(100, 200, 40, 30, 0.004);  // ~7 mm of depth noise at 1.3 m
  std::vector<Eigen::Vector3f> points = p.noisy;
  smooth_along_rays(p.pixels, kWidth, 3, points);
  const double before = rms_depth_error(p.noisy, p.exact), after = rms_depth_error(points, p.exact);
  EXPECT_GT(before, 0.004);
  EXPECT_LT(after, before / 3.0);
  for (std::size_t k = 0; k < points.size(); ++k) {
    EXPECT_LT(points[k].normalized().cross(p.noisy[k].normalized()).norm(), 1e-5f) << k;
  }
}

// Only the listed pixels count: a second object beside this one, at another depth, is not averaged
// in, and radius 0 changes nothing.
TEST(RaySmoothing, UsesOnlyTheObjectsOwnPixels) {
  Patch a = tilted_patch(100, 200, 20, 20, 0.0);
  std::vector<Eigen::Vector3f> points = a.exact;
  smooth_along_rays(a.pixels, kWidth, 3, points);
  Patch both = a;  // the same pixels, and a nearer object in the 20 columns to their right
  for (std::uint32_t v = 200; v < 220; ++v) {
    for (std::uint32_t u = 120; u < 140; ++u) {
      both.pixels.push_back(v * kWidth + u);
      const Eigen::Vector3f ray(static_cast<float>((u - kCx) / kF), static_cast<float>((v - kCy) / kF), 1.0f);
      both.exact.push_back(ray * 0.5f);  // z = 0.5 m
    }
  }
  std::vector<Eigen::Vector3f> joint = both.exact;
  smooth_along_rays(both.pixels, kWidth, 3, joint);
  // Given as one object, the edge columns mix (the fit spans the step); given alone, they do not.
  double moved_alone = 0, moved_joint = 0;
  for (std::size_t k = 0; k < a.exact.size(); ++k) {
    moved_alone = std::max(moved_alone, static_cast<double>((points[k] - a.exact[k]).norm()));
    moved_joint = std::max(moved_joint, static_cast<double>((joint[k] - a.exact[k]).norm()));
  }
  EXPECT_LT(moved_alone, 2e-5);
  EXPECT_GT(moved_joint, 0.01);
  std::vector<Eigen::Vector3f> same = a.noisy;
  smooth_along_rays(a.pixels, kWidth, 0, same);
  EXPECT_EQ(same, a.noisy);
}

// The locator smooths only the points its box uses, each over all of the object's points. Checked
// against a least-squares plane fit written out here (a QR solve over the window's listed pixels),
// on a noisy patch with holes in its top half and a point that is not finite: at its corners,
// edges, next to the holes, inside windows without holes, beside a pixel given two points, and for
// a point selected twice.
TEST(RaySmoothing, SmoothsTheSelectedPointsOverAllOfTheObjects) {
  Patch full = tilted_patch(100, 200, 30, 20, 0.004);
  Patch p;
  for (std::size_t k = 0; k < full.pixels.size(); ++k) {
    if (k < 300 && (k % 7 == 3 || k % 11 == 5)) continue;  // holes in the top 10 rows, none below
    p.pixels.push_back(full.pixels[k]);
    p.noisy.push_back(full.noisy[k]);
  }
  p.noisy[10] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  const std::size_t twice = p.pixels.size() - 3 * 30 - 15;  // a pixel with two points, in the full rows
  p.pixels.push_back(p.pixels[twice]);
  p.noisy.push_back(p.noisy[twice] * 1.01f);
  const int radius = 2;
  std::vector<std::size_t> selected;
  for (std::size_t k = 0; k < p.pixels.size(); k += 5) selected.push_back(k);
  const std::size_t again = selected.size();
  selected.push_back(0);  // twice
  selected.push_back(p.pixels.size() - 1);
  selected.push_back(twice);
  selected.push_back(twice + 1);  // beside it
  const std::vector<Eigen::Vector3f> out = smoothed_along_rays(p.pixels, kWidth, radius, p.noisy, selected);
  ASSERT_EQ(out.size(), selected.size());
  int fitted = 0;
  for (std::size_t j = 0; j < selected.size(); ++j) {
    const std::size_t k = selected[j];
    if (!p.noisy[k].allFinite()) {
      EXPECT_FALSE(out[j].allFinite()) << "a NaN point stays as it is";
      continue;
    }
    const int u = static_cast<int>(p.pixels[k] % kWidth), v = static_cast<int>(p.pixels[k] / kWidth);
    std::vector<Eigen::Vector3d> rows;  // (1, du, dv) -> 1/z
    std::vector<double> rhs;
    for (std::size_t m = 0; m < p.pixels.size(); ++m) {
      const int du = static_cast<int>(p.pixels[m] % kWidth) - u, dv = static_cast<int>(p.pixels[m] / kWidth) - v;
      if (std::abs(du) > radius || std::abs(dv) > radius || !p.noisy[m].allFinite()) continue;
      rows.emplace_back(1.0, du, dv);
      rhs.push_back(1.0 / static_cast<double>(p.noisy[m].z()));
    }
    ASSERT_GE(rows.size(), 4u);
    Eigen::MatrixXd A(rows.size(), 3);
    Eigen::VectorXd b(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) A.row(static_cast<Eigen::Index>(r)) = rows[r].transpose(), b(static_cast<Eigen::Index>(r)) = rhs[r];
    const double z = 1.0 / A.colPivHouseholderQr().solve(b)(0);
    const Eigen::Vector3d expected = p.noisy[k].cast<double>() * (z / p.noisy[k].z());
    EXPECT_LT((out[j].cast<double>() - expected).norm(), 1e-5) << "point " << k;  // float rounding at ~1.4 m
    ++fitted;
  }
  EXPECT_EQ(fitted, static_cast<int>(selected.size()) - 1);  // all but the NaN point, which is selected
  EXPECT_EQ(out[again], out[0]);
  // The same as smoothing every point in place.
  std::vector<Eigen::Vector3f> all = p.noisy;
  smooth_along_rays(p.pixels, kWidth, radius, all);
  for (std::size_t j = 0; j < selected.size(); ++j) {
    if (all[selected[j]].allFinite()) {
      EXPECT_EQ(out[j], all[selected[j]]) << j;
    }
  }
  // radius 0 selects the points as they are.
  const std::vector<Eigen::Vector3f> same = smoothed_along_rays(p.pixels, kWidth, 0, p.noisy, {1, 2});
  ASSERT_EQ(same.size(), 2u);
  EXPECT_EQ(same[0], p.noisy[1]);
  EXPECT_EQ(same[1], p.noisy[2]);
}

TEST(RaySmoothing, BadInputIsNamed) {
  std::vector<Eigen::Vector3f> points(3, Eigen::Vector3f(0, 0, 1));
  const std::vector<std::uint32_t> two{0, 1};
  test::expect_error<InvalidArgument>([&] { smooth_along_rays(two, kWidth, 2, points); }, {"smooth_along_rays", "2 pixels", "3 points"});
  const std::vector<std::uint32_t> three{0, 1, 2};
  test::expect_error<InvalidArgument>([&] { smooth_along_rays(three, kWidth, -1, points); }, {"radius_px", ">= 0", "-1"});
  test::expect_error<InvalidArgument>([&] { smooth_along_rays(three, 0, 2, points); }, {"width is 0"});
  test::expect_error<InvalidArgument>([&] { smoothed_along_rays(three, kWidth, 2, points, {0, 3}); },
                                      {"smoothed_along_rays", "selected index 3", "3 points"});
  test::expect_error<InvalidArgument>([&] { smoothed_along_rays(two, kWidth, 2, points, {0}); }, {"2 pixels", "3 points"});
  estimate::LocateParams p;
  p.ray_smoothing_px = 17;
  test::expect_error<InvalidArgument>([&] { p.validate(); }, {"LocateParams.ray_smoothing_px", "[0, 16]", "17"});
  test::expect_error<InvalidArgument>([&] { estimate::locate_params({{"ray_smoothing", "-2"}}); }, {"ray_smoothing", "-2"});
  EXPECT_EQ(estimate::locate_params({{"ray_smoothing", "0"}}).ray_smoothing_px, 0);
  estimate::LocateParams q;
  q.top_depth_m = q.top_window_m;
  test::expect_error<InvalidArgument>([&] { q.validate(); }, {"LocateParams.top_depth_m", "top_window_m"});
}

// A small cylinder (radius 2 cm, top 15 cm) standing on a larger one (radius 4 cm, 8 cm high),
// seen from above: the larger one's annulus holds more points than the small top, and was taken for
// the top (8 cm). The top is the highest surface within top_depth_m of the height quantile.
TEST(RaySmoothing, TheTopOfAStackedShapeIsItsHighestSurface) {
  std::vector<Eigen::Vector3f> points;  // plane z = 0 (normal +z), heights are z
  for (double x = -0.04; x <= 0.04; x += 0.002) {
    for (double y = -0.04; y <= 0.04; y += 0.002) {
      const double r = std::hypot(x, y);
      if (r <= 0.02) points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.15f);
      else if (r <= 0.04) points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.08f);
    }
  }
  for (double h = 0.081; h < 0.15; h += 0.004) {  // the small cylinder's side, seen from one side
    for (double a = 0; a < M_PI; a += 0.1) {
      points.emplace_back(static_cast<float>(0.02 * std::cos(a)), static_cast<float>(0.02 * std::sin(a)), static_cast<float>(h));
    }
  }
  segment::Plane plane;
  plane.normal = Eigen::Vector3f::UnitZ();
  plane.d = 0;
  estimate::LocateParams params;
  EXPECT_NEAR(estimate::box_on_plane(points, plane, params).height, 0.15f, 0.002f);
  params.top_depth_m = 1.0f;  // every point above half the quantile competes, as before
  EXPECT_NEAR(estimate::box_on_plane(points, plane, params).height, 0.08f, 0.002f);
}

// On D435 frames of one box the locator measures its extents on the smoothed points and its yaw on
// the points as measured: the rotation is bit for bit the one without smoothing, the extents are
// not (the fit spans both faces at a convex vertical edge and would round it for the yaw).
TEST(RaySmoothing, TheYawIsMeasuredOnThePointsAsTheyAre) {
  synth::SynthParams sp;
  sp.tabletop.objects = 1;
  sp.sensor.kind = synth::SensorKind::d435;
  sp.render.shade = false;
  sp.seed = 11;
  const synth::PrimitiveShape shape = synth::sample_primitive(synth::PrimitiveKind::cuboid, 501);
  std::vector<synth::SynthObject> models;
  models.push_back(synth::make_synth_object(
      model::make_object_model(1, "box", synth::primitive_mesh(shape), synth::primitive_symmetries(shape))));
  synth::FrameGenerator generator(models, sp);
  estimate::LocateParams off = estimate::LocateParams::standard();
  off.ray_smoothing_px = 0;
  estimate::PlaneLocator smoothed(estimate::LocateParams::standard()), raw(off);
  int extents_differ = 0;
  for (int f = 0; f < 4; ++f) {
    synth::SynthFrame frame;
    generator.make(f, 0, frame, false);
    const estimate::LocateResult a = smoothed.locate(frame.depth, sp.camera, frame.T_world_cam);
    const estimate::LocateResult b = raw.locate(frame.depth, sp.camera, frame.T_world_cam);
    ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
    ASSERT_EQ(a.objects.size(), b.objects.size());
    EXPECT_TRUE(a.objects[0].T_cam_obj.linear() == b.objects[0].T_cam_obj.linear()) << "frame " << f;
    extents_differ += a.objects[0].length != b.objects[0].length || a.objects[0].width != b.objects[0].width;
  }
  EXPECT_EQ(extents_differ, 4);
}

// Inside a face the fit is the window's mean, which the code reads from summed-area tables when
// many points are smoothed and sums directly when few are: both must give the mean computed here,
// and the same floats as each other (the tables are exact in double).
TEST(RaySmoothing, WindowTablesGiveTheDirectMeans) {
  Patch p = tilted_patch(200, 100, 60, 40, 0.004);
  p.noisy[5 * 60 + 30] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());  // a hole
  const int radius = 2;
  std::vector<Eigen::Vector3f> all = p.noisy;
  smooth_along_rays(p.pixels, kWidth, radius, all);  // every point: the tables
  const std::vector<std::size_t> few = {20 * 60 + 30, 10 * 60 + 10, 5 * 60 + 32, 0};  // direct sums
  const std::vector<Eigen::Vector3f> out = smoothed_along_rays(p.pixels, kWidth, radius, p.noisy, few);
  for (std::size_t j = 0; j < few.size(); ++j) EXPECT_EQ(out[j], all[few[j]]) << few[j];
  // The interior point's window holds 25 points: its smoothed depth is 1 / their mean 1/z.
  const std::size_t k = few[0];
  double sum = 0;
  for (int dv = -radius; dv <= radius; ++dv) {
    for (int du = -radius; du <= radius; ++du) sum += 1.0 / static_cast<double>(p.noisy[k + dv * 60 + du].z());
  }
  EXPECT_NEAR(all[k].z(), 25.0 / sum, 1e-6);
  // Next to the hole the window is not full: the plane fit, still away from the raw depth.
  EXPECT_NE(all[5 * 60 + 32].z(), p.noisy[5 * 60 + 32].z());
}
