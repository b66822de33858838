// Sensor models: their statistics against the published figures, their holes where the geometry
// says, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/synth/sensor.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::expect_error;

namespace {

using pose6d::kPi;

Image<float> flat(double z_m, const CameraIntrinsics& c = {}) { return Image<float>(c.width, c.height, 1, static_cast<float>(z_m)); }

struct Stats {
  double mean_mm = 0, std_mm = 0;
  std::size_t valid = 0;
};

Stats stats(const DepthImage& d, double mm_per_unit = 1.0) {
  Stats s;
  double sum = 0, sum2 = 0;
  for (std::uint16_t v : d.data) {
    if (v == 0) continue;
    ++s.valid;
    sum += v * mm_per_unit;
    sum2 += v * mm_per_unit * v * mm_per_unit;
  }
  s.mean_mm = sum / static_cast<double>(s.valid);
  s.std_mm = std::sqrt(sum2 / static_cast<double>(s.valid) - s.mean_mm * s.mean_mm);
  return s;
}

// A wall at `wall_m` with a plate at `plate_m` covering u in [u0, u1), v in [v0, v1).
Image<float> plate_on_wall(double wall_m, double plate_m, int u0, int u1, int v0, int v1) {
  Image<float> d = flat(wall_m);
  for (int v = v0; v < v1; ++v) {
    for (int u = u0; u < u1; ++u) d.at(u, v) = static_cast<float>(plate_m);
  }
  return d;
}

}  // namespace

TEST(SensorD435, AxialNoiseFollowsIntelsRmsFormulaAt1And2Metres) {
  SensorParams params;
  params.kind = SensorKind::d435;
  const D435Params& p = params.d435;
  const CameraIntrinsics camera;  // D435 colour intrinsics, 640x480, depth in mm
  const double focal = 0.5 * p.depth_xres_px / std::tan(0.5 * p.depth_hfov_rad);  // 424 px
  std::map<double, double> measured;
  for (double z : {1.0, 2.0}) {
    const DepthImage d = simulate_sensor(flat(z), camera, params, 7);
    const Stats s = stats(d);
    // Intel: RMS error = z^2 subpixel / (f B), in mm: 3.77 mm at 1 m, 15.1 mm at 2 m.
    const double rms = z * z * p.subpixel_rms_px / (focal * p.baseline_m) * 1e3;
    // The model exactly: disparity f B / z + N(0, subpixel) rounded to 1/32-pixel steps k, the
    // depth f B / (k / 32) rounded to whole mm; its standard deviation by summing over k.
    const double k0 = focal * p.baseline_m / z / p.disparity_step_px;
    const double sigma_k = p.subpixel_rms_px / p.disparity_step_px;
    auto phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
    double m1 = 0.0, m2 = 0.0;
    for (int k = static_cast<int>(k0 - 8 * sigma_k); k <= static_cast<int>(k0 + 8 * sigma_k) + 1; ++k) {
      const double pk = phi((k + 0.5 - k0) / sigma_k) - phi((k - 0.5 - k0) / sigma_k);
      const double mm = std::round(focal * p.baseline_m / (k * p.disparity_step_px) * 1e3);
      m1 += pk * mm;
      m2 += pk * mm * mm;
    }
    const double expected = std::sqrt(m2 - m1 * m1);
    // 307,200 samples: the sampling error of a standard deviation is 0.13 %.
    EXPECT_EQ(s.valid, d.data.size()) << "a fronto-parallel wall has no holes";
    EXPECT_NEAR(s.std_mm, expected, 0.01 * expected) << "z = " << z;
    EXPECT_NEAR(s.mean_mm, m1, 0.05) << "z = " << z;
    EXPECT_NEAR(s.std_mm, rms, 0.03 * rms) << "z = " << z;  // the roundings add 1 to 2 %
    // Unbiased up to the two roundings (disparity steps of 1.5 mm at 1 m, then whole mm).
    EXPECT_NEAR(s.mean_mm, z * 1e3, 0.5) << "unbiased";
    measured[z] = s.std_mm;
    std::printf("[ figures  ] D435 at %.0f m: std %.3f mm (Intel's formula %.3f, with quantisation %.3f), mean %.2f mm\n", z,
                s.std_mm, rms, expected, s.mean_mm);
  }
  EXPECT_NEAR(measured[2.0] / measured[1.0], 4.0, 0.12);  // grows with the square of the depth
}

TEST(SensorKinect, DisparityStepsAndRandomErrorOfKhoshelhamAndOudeElberink) {
  SensorParams params;
  params.kind = SensorKind::kinect;
  const double q = params.kinect.inverse_depth_step_per_m;  // 2.85e-3 per m per disparity unit
  std::map<double, double> measured;
  for (double z : {1.0, 2.0}) {
    const DepthImage d = simulate_sensor(flat(z), CameraIntrinsics{}, params, 3);
    const Stats s = stats(d);
    EXPECT_EQ(s.valid, d.data.size());
    // Every value is a disparity step: 1/Z = k q for an integer k (then rounded to mm).
    std::map<std::uint16_t, int> values;
    for (std::uint16_t v : d.data) ++values[v];
    for (const auto& [v, count] : values) {
      const long k = std::lround(1000.0 / (v * q));
      EXPECT_EQ(std::lround(1000.0 / (k * q)), v) << "value " << v << " mm is not on a disparity step";
    }
    // Steps of q Z^2: 2.85 mm at 1 m, 11.4 mm at 2 m; with sigma_d' = 0.5 units only a few occur.
    const double step_mm = q * z * z * 1e3;
    auto it = values.begin();
    const std::uint16_t first = it->first;
    ++it;
    EXPECT_NEAR(it->first - first, step_mm, 1.0) << "z = " << z;
    EXPECT_LE(values.size(), 9u);
    // sigma_Z = q Z^2 sigma_d': 1.43 mm at 1 m, 5.7 mm at 2 m (the rounding of a 0.41-unit Gaussian
    // to whole units is not quite uniform: within 10 %).
    const double expected = q * z * z * params.kinect.disparity_sigma_units * 1e3;
    EXPECT_NEAR(s.std_mm, expected, 0.1 * expected) << "z = " << z;
    measured[z] = s.std_mm;
    std::printf("[ figures  ] Kinect at %.0f m: std %.3f mm (Khoshelham & Oude Elberink %.3f), %zu distinct values\n", z,
                s.std_mm, expected, values.size());
  }
  EXPECT_NEAR(measured[2.0] / measured[1.0], 4.0, 0.5);
}

TEST(SensorKinect, ShadowBesideTheLeftEdgeOfAForegroundPlateIsAsWideAsTheProjectorParallax) {
  SensorParams params;
  params.kind = SensorKind::kinect;
  params.kinect.lateral_sigma_px = 0.0;  // the band exactly
  const CameraIntrinsics camera;
  const DepthImage d = simulate_sensor(plate_on_wall(1.5, 1.0, 200, 440, 140, 340), camera, params, 1);
  // fx b (1/1.0 - 1/1.5) = 617.3 * 0.075 / 3 = 15.4 pixels left of the plate see no projector light.
  const double band = camera.fx * params.kinect.projector_offset_m * (1.0 / 1.0 - 1.0 / 1.5);
  for (int v = 150; v < 330; v += 7) {
    int holes = 0;
    for (int u = 150; u < 200; ++u) holes += d.at(u, v) == 0 ? 1 : 0;
    EXPECT_EQ(holes, static_cast<int>(band)) << "row " << v;
    EXPECT_EQ(d.at(200 - static_cast<int>(band) - 1, v) != 0, true);
    for (int u = 200; u < 640; ++u) ASSERT_NE(d.at(u, v), 0) << "no shadow on the plate or right of it, u " << u;
  }
  // Above and below the plate the wall is lit.
  for (int u = 0; u < 640; ++u) EXPECT_NE(d.at(u, 100), 0);
}

TEST(SensorD435, HolesAndFlyingPixelsOnlyAtDepthEdges) {
  SensorParams params;
  params.kind = SensorKind::d435;
  const CameraIntrinsics camera;
  const Image<float> scene = plate_on_wall(1.5, 1.0, 200, 440, 140, 340);
  {
    // The left-right check alone: fx B (1/1.0 - 1/1.5) = 10.3 pixels left of the plate.
    SensorParams band_only = params;
    band_only.d435.lateral_sigma_px = 0.0;
    band_only.d435.edge_hole_probability = 0.0;
    band_only.d435.flying_pixel_probability = 0.0;
    const DepthImage d = simulate_sensor(scene, camera, band_only, 1);
    const int band = static_cast<int>(camera.fx * params.d435.baseline_m * (1.0 / 1.0 - 1.0 / 1.5));
    EXPECT_EQ(band, 10);
    for (int v = 150; v < 330; v += 11) {
      for (int u = 150; u < 250; ++u) EXPECT_EQ(d.at(u, v) == 0, u >= 200 - band && u < 200) << "u " << u << " v " << v;
    }
  }
  const DepthImage d = simulate_sensor(scene, camera, params, 2);
  // Distance of each pixel to the plate's outline (Chebyshev), the band excluded.
  auto edge_distance = [](int u, int v) {
    const int du = std::min(std::abs(u - 200), std::abs(u - 439));
    const int dv = std::min(std::abs(v - 140), std::abs(v - 339));
    const bool inside_u = u >= 200 && u < 440, inside_v = v >= 140 && v < 340;
    if (inside_u && inside_v) return std::min(du, dv);
    if (inside_u) return std::abs(v < 140 ? 139 - v : v - 340);
    if (inside_v) return std::abs(u < 200 ? 199 - u : u - 440);
    return std::max(std::abs(u < 200 ? 199 - u : u - 440), std::abs(v < 140 ? 139 - v : v - 340));
  };
  const double sigma_far = 1.5 * 1.5 * 0.08 / 21.2 * 1e3;  // 8.5 mm at the wall
  int near_holes = 0, flying = 0, far_bad = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const bool in_band = v >= 140 && v < 340 && u >= 189 && u < 200;
      if (in_band) continue;
      const int dist = edge_distance(u, v);
      const std::uint16_t z = d.at(u, v);
      const bool between = z > 1000 + 6 * 3.8 && z < 1500 - 6 * sigma_far;
      if (dist <= 3) {
        near_holes += z == 0 ? 1 : 0;
        flying += between ? 1 : 0;
      } else {
        far_bad += (z == 0 || between) ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(far_bad, 0) << "holes or mixed depths away from the edges";
  EXPECT_GT(near_holes, 400);  // the outline is ~ 880 pixels long, half of its pixels dropped
  EXPECT_GT(flying, 50);
}

TEST(SensorD435, GrazingSurfacesLoseTheirDepth) {
  SensorParams params;
  params.kind = SensorKind::d435;
  const CameraIntrinsics camera;
  // A plane through (0, 0, 1) tilted 80 degrees about x: z = 1 / (1 + y tan 80), y = (v - cy) / fy;
  // incidence from 59 degrees at the bottom of the image to 90 where it meets the horizon.
  const double tilt = 80.0 * kPi / 180.0;
  const Eigen::Vector3d normal(0.0, -std::sin(tilt), -std::cos(tilt));
  Image<float> depth(camera.width, camera.height, 1, 0.0f);
  Image<float> incidence(camera.width, camera.height, 1, 0.0f);
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d r((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
      const double z = 1.0 / (1.0 + r.y() * std::tan(tilt));
      if (!(z > 0.0 && z < 2.0)) continue;  // beyond 2 m the rows are 2 % apart in depth: edges
      depth.at(u, v) = static_cast<float>(z);
      incidence.at(u, v) = static_cast<float>(std::acos(std::abs(normal.dot(r)) / r.norm()) * 180.0 / kPi);
    }
  }
  const DepthImage d = simulate_sensor(depth, camera, params, 4);
  std::map<int, std::pair<int, int>> bins;  // 2-degree bins of incidence: valid, all
  for (int v = 1; v < camera.height - 1; ++v) {
    for (int u = 1; u < camera.width - 1; ++u) {
      if (!(depth.at(u, v) > 0.0f) || !(depth.at(u, v - 1) > 0.0f) || !(depth.at(u, v + 1) > 0.0f)) continue;
      auto& bin = bins[static_cast<int>(incidence.at(u, v) / 2.0f) * 2];
      bin.first += d.at(u, v) != 0 ? 1 : 0;
      ++bin.second;
    }
  }
  int checked = 0;
  for (const auto& [angle, counts] : bins) {
    if (counts.second < 2000) continue;
    const double centre = angle + 1.0;
    const double expected = 1.0 - std::clamp((centre - 70.0) / 15.0, 0.0, 1.0);
    EXPECT_NEAR(static_cast<double>(counts.first) / counts.second, expected, 0.06) << "incidence " << centre << " deg";
    ++checked;
  }
  EXPECT_GE(checked, 8);  // from below 65 to beyond 85 degrees
}

TEST(Sensor, SameSeedSameImageOtherSeedOtherImage) {
  for (SensorKind kind : {SensorKind::d435, SensorKind::kinect}) {
    SensorParams params;
    params.kind = kind;
    const Image<float> scene = plate_on_wall(1.2, 0.8, 100, 300, 100, 300);
    SensorSimulator simulator(params);
    DepthImage a, b, c;
    simulator.simulate(scene, CameraIntrinsics{}, 11, a);
    simulator.simulate(scene, CameraIntrinsics{}, 12, c);
    simulator.simulate(scene, CameraIntrinsics{}, 11, b);  // after another frame: no hidden state
    EXPECT_EQ(a.data, b.data) << sensor_name(kind);
    EXPECT_EQ(simulate_sensor(scene, CameraIntrinsics{}, params, 11).data, a.data) << sensor_name(kind);
    EXPECT_NE(a.data, c.data) << sensor_name(kind);
  }
}

TEST(Sensor, NoneQuantisesToTheDepthUnit) {
  CameraIntrinsics camera;
  camera.width = 3;
  camera.height = 1;
  Image<float> depth(3, 1, 1, 0.0f);
  depth.at(0, 0) = 1.2344f;
  depth.at(1, 0) = 70.0f;  // beyond 16 bits of mm
  depth.at(2, 0) = 0.0f;
  SensorParams params;
  DepthImage out = simulate_sensor(depth, camera, params, 0);
  EXPECT_EQ(out.data, (std::vector<std::uint16_t>{1234, 0, 0}));
  camera.depth_scale = 0.1;  // 0.1 mm per unit
  quantise_depth(depth, camera, out);
  EXPECT_EQ(out.data[0], 12344);
}

TEST(Sensor, BadInputIsANamedInvalidArgument) {
  SensorParams p;
  p.d435.edge_hole_probability = 1.5;
  expect_error<InvalidArgument>([&p] { SensorSimulator s(p); }, {"edge_hole_probability"});
  p = SensorParams{};
  p.d435.grazing_start_rad = 1.5;
  expect_error<InvalidArgument>([&p] { SensorSimulator s(p); }, {"grazing_start_rad"});
  p = SensorParams{};
  p.kinect.inverse_depth_step_per_m = 0.0;
  expect_error<InvalidArgument>([&p] { SensorSimulator s(p); }, {"inverse_depth_step_per_m"});
  p = SensorParams{};
  p.kind = SensorKind::d435;
  CameraIntrinsics small;
  small.width = 320;
  small.height = 240;
  expect_error<InvalidArgument>([&] { simulate_sensor(flat(1.0), small, p, 0); }, {"camera is 320x240", "640x480"});
}
