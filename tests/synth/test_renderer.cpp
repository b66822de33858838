#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pose6d/core/error.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/io/camera_json.hpp"
#include "pose6d/io/image_io.hpp"
#include "pose6d/io/ply.hpp"
#include "pose6d/synth/renderer.hpp"
#include "test_support.hpp"

using namespace pose6d;
using namespace pose6d::synth;
using pose6d::test::shared_data;

namespace {

CameraIntrinsics make_camera(int width, int height, double f, double cx, double cy) {
  CameraIntrinsics c;
  c.fx = f;
  c.fy = f;
  c.cx = cx;
  c.cy = cy;
  c.width = width;
  c.height = height;
  return c;
}

// The camera-frame point that projects to pixel position (u, v) at depth z.
Eigen::Vector3f at_pixel(const CameraIntrinsics& c, double u, double v, double z) {
  return Eigen::Vector3d((u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z).cast<float>();
}

Eigen::Vector3d ray(const CameraIntrinsics& c, double u, double v) {
  return {(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0};
}

TriangleMesh make_mesh(std::vector<Eigen::Vector3f> vertices, std::vector<std::array<std::uint32_t, 3>> faces) {
  TriangleMesh m;
  m.vertices = std::move(vertices);
  m.faces = std::move(faces);
  return m;
}

// An axis-aligned cube of half-size h centred on its origin; faces counter-clockwise seen from
// outside. Vertex i has x = +h when bit 0 is set, y when bit 1, z when bit 2.
TriangleMesh make_cube(float h) {
  std::vector<Eigen::Vector3f> v;
  for (int i = 0; i < 8; ++i) v.emplace_back((i & 1) ? h : -h, (i & 2) ? h : -h, (i & 4) ? h : -h);
  return make_mesh(v, {{0, 2, 1},
                       {1, 2, 3},
                       {4, 5, 6},
                       {5, 7, 6},
                       {0, 1, 4},
                       {1, 5, 4},
                       {2, 6, 3},
                       {3, 6, 7},
                       {0, 4, 2},
                       {2, 4, 6},
                       {1, 3, 5},
                       {3, 7, 5}});
}

RenderObject object_of(const TriangleMesh& mesh, const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity()) {
  RenderObject o;
  o.mesh = &mesh;
  o.T_cam_obj = T;
  return o;
}

std::size_t covered(const Image<float>& depth) {
  return static_cast<std::size_t>(std::count_if(depth.data.begin(), depth.data.end(), [](float d) { return d > 0; }));
}

// Depth of the ray through (u, v) where it meets triangle (a, b, c) (camera frame), if it does.
std::optional<double> hit_triangle(const CameraIntrinsics& cam, double u, double v, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d r = ray(cam, u, v);
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double denom = n.dot(r);
  if (denom == 0.0) return std::nullopt;
  const double z = n.dot(a) / denom;  // r has z = 1, so the ray parameter is the depth
  const Eigen::Vector3d p = z * r;
  const double nn = n.squaredNorm();
  const double w0 = n.dot((c - b).cross(p - b)) / nn;
  const double w1 = n.dot((a - c).cross(p - c)) / nn;
  const double w2 = n.dot((b - a).cross(p - a)) / nn;
  if (w0 < 0 || w1 < 0 || w2 < 0 || z <= 0) return std::nullopt;
  return z;
}

// Whether the analytic coverage test is the same at the pixel centre and 0.01 px around it: only
// such samples have an unambiguous answer once the renderer has snapped corners to 1/256 px.
enum class Truth { inside, outside, ambiguous };
Truth classify(const std::function<bool(double, double)>& inside, int u, int v) {
  constexpr double d = 0.01;
  const bool c = inside(u, v);
  for (const auto& [du, dv] : {std::pair{d, 0.0}, {-d, 0.0}, {0.0, d}, {0.0, -d}}) {
    if (inside(u + du, v + dv) != c) return Truth::ambiguous;
  }
  return c ? Truth::inside : Truth::outside;
}

// Every unambiguous pixel agrees with `inside`; returns how many were ambiguous.
std::size_t expect_coverage(const Image<float>& depth, const std::function<bool(double, double)>& inside) {
  std::size_t ambiguous = 0;
  std::size_t wrong = 0;
  for (int v = 0; v < depth.height; ++v) {
    for (int u = 0; u < depth.width; ++u) {
      const Truth t = classify(inside, u, v);
      if (t == Truth::ambiguous) {
        ++ambiguous;
        continue;
      }
      if ((t == Truth::inside) != (depth.at(u, v) > 0)) {
        if (++wrong <= 5) {  // a few examples, then only the count
          ADD_FAILURE() << "pixel (" << u << ", " << v << ") should be " << (t == Truth::inside ? "covered" : "empty");
        }
      }
    }
  }
  EXPECT_EQ(wrong, 0u);
  return ambiguous;
}

// Tolerance for a rendered depth against the analytic depth z(u, v) of the same flat surface: float
// rounding (1e-6 relative) plus the effect of snapping the corners to 1/256 px. 1/z is linear in
// screen space with a constant gradient g over a triangle, and moving the corners by at most 1/512 px
// per axis changes 1/z anywhere inside by at most (|g_u| + |g_v|) / 512 (to first order), i.e. the
// depth by (|dz/du| + |dz/dv|) / 512 at that pixel: half the depth change over a 1/256 px step in u
// plus in v. Twice that bound, for the second-order terms.
double snap_tolerance(const std::function<std::optional<double>(double, double)>& z, int u, int v) {
  const std::optional<double> z0 = z(u, v);
  const std::optional<double> zu = z(u + 1.0 / 256, v);
  const std::optional<double> zv = z(u, v + 1.0 / 256);
  if (!z0 || !zu || !zv) return 0.0;  // not on one face: the caller skips it
  return 1e-6 * *z0 + (std::abs(*zu - *z0) + std::abs(*zv - *z0));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Coverage: fill rule, shared edges, silhouettes

// Two halves of the square [10.5, 30.5]^2 (pixel units) split along the diagonal u + v = 41, which
// runs exactly through the 20 pixel centres (11, 30) ... (30, 11). The square's sides pass between
// pixel centres, so it holds exactly 20 x 20 = 400 of them: the upper-left half owns the 190 with
// u + v < 41, the lower-right half the 210 with u + v >= 41 (the diagonal is its top-left edge).
TEST(RendererCoverage, SharedDiagonalThroughPixelCentresIsCoveredExactlyOnce) {
  const CameraIntrinsics cam = make_camera(48, 40, 100.0, 20.0, 20.0);
  const double z = 2.0;
  const TriangleMesh square = make_mesh({at_pixel(cam, 10.5, 10.5, z), at_pixel(cam, 30.5, 10.5, z),
                                         at_pixel(cam, 10.5, 30.5, z), at_pixel(cam, 30.5, 30.5, z)},
                                        {{0, 1, 2}, {3, 2, 1}});
  const TriangleMesh upper = make_mesh(square.vertices, {square.faces[0]});
  const TriangleMesh lower = make_mesh(square.vertices, {square.faces[1]});
  Renderer renderer;
  Image<float> depth;
  renderer.render_depth(cam, object_of(upper), depth);
  EXPECT_EQ(covered(depth), 190u);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const bool inside = u > 10.5 && v > 10.5 && u + v < 41;
      EXPECT_EQ(depth.at(u, v) > 0, inside) << u << ", " << v;
    }
  }
  renderer.render_depth(cam, object_of(lower), depth);
  EXPECT_EQ(covered(depth), 210u);
  EXPECT_GT(depth.at(30, 11), 0.0f);  // on the diagonal: the lower half's top-left edge
  EXPECT_EQ(depth.at(30, 10), 0.0f);

  RenderedFrame frame;
  renderer.render(cam, {object_of(square)}, std::nullopt, frame);
  EXPECT_EQ(covered(frame.depth), 400u);
  for (int v = 11; v <= 30; ++v) {
    for (int u = 11; u <= 30; ++u) {
      ASSERT_EQ(frame.instance.at(u, v), 1) << u << ", " << v;
      EXPECT_FLOAT_EQ(frame.depth.at(u, v), 2.0f);  // fronto-parallel: exact
    }
  }
}

// A fan of 11 triangles around an off-grid centre, corners at arbitrary sub-pixel positions: the
// triangles drawn one by one cover as many samples in total as drawn together (no sample twice),
// and together they cover every sample inside the outline and none outside (no crack).
TEST(RendererCoverage, FanAtArbitraryPositionsHasNoCracksAndNoDoubleCoverage) {
  const CameraIntrinsics cam = make_camera(80, 64, 300.0, 40.3, 31.7);
  std::vector<Eigen::Vector3f> vertices{at_pixel(cam, 39.37, 30.81, 1.3)};
  std::vector<Eigen::Vector2d> rim;
  const int n = 11;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / n + 0.1;
    const double radius = 21.0 + 5.3 * std::sin(3.7 * i);
    rim.emplace_back(39.37 + radius * std::cos(a), 30.81 + radius * std::sin(a));
    vertices.push_back(at_pixel(cam, rim.back().x(), rim.back().y(), 1.1 + 0.05 * i));  // not planar
  }
  std::vector<std::array<std::uint32_t, 3>> faces;
  for (std::uint32_t i = 0; i < n; ++i) faces.push_back({0, 1 + i, 1 + (i + 1) % n});
  const TriangleMesh fan = make_mesh(vertices, faces);

  Renderer renderer;
  Image<float> depth;
  std::size_t sum = 0;
  for (const auto& f : faces) {
    renderer.render_depth(cam, object_of(make_mesh(vertices, {f})), depth);
    sum += covered(depth);
  }
  renderer.render_depth(cam, object_of(fan), depth);
  EXPECT_EQ(covered(depth), sum);
  EXPECT_GT(sum, 1000u);
  // The fan's outline is the rim polygon (star-shaped around the centre).
  const auto inside = [&](double u, double v) {
    const Eigen::Vector2d p(u, v);
    const Eigen::Vector2d c(39.37, 30.81);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d a = rim[static_cast<std::size_t>(i)] - c;
      const Eigen::Vector2d b = rim[static_cast<std::size_t>((i + 1) % n)] - c;
      const Eigen::Vector2d q = p - c;
      const double d = a.x() * b.y() - a.y() * b.x();
      const double s = (q.x() * b.y() - q.y() * b.x()) / d;
      const double t = (a.x() * q.y() - a.y() * q.x()) / d;
      if (s >= 0 && t >= 0 && s + t <= 1) return true;
    }
    return false;
  };
  expect_coverage(depth, inside);
}

// A cube at a general pose: its silhouette is the convex hull of its projected corners, and the
// depth at every pixel is that of the first face the pixel's ray enters (ray-box intersection).
TEST(RendererCoverage, RotatedCubeSilhouetteAndDepthMatchRayCasting) {
  const CameraIntrinsics cam = make_camera(160, 120, 200.0, 80.3, 59.7);
  const TriangleMesh cube = make_cube(0.05f);
  for (const auto& f : cube.faces) {  // the mesh is what it says: outward counter-clockwise faces
    const Eigen::Vector3f a = cube.vertices[f[0]], b = cube.vertices[f[1]], c = cube.vertices[f[2]];
    ASSERT_GT((b - a).cross(c - a).dot(a + b + c), 0.0f);
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_euler_xyz({0.4, 0.6, 0.3});
  T.translation() = Eigen::Vector3d(0.02, -0.01, 0.5);

  Renderer renderer;
  RenderedFrame frame;
  renderer.render(cam, {object_of(cube, T)}, std::nullopt, frame);

  // Ray-box intersection in the cube's frame: the depth where the ray enters, and which face.
  const auto cast = [&](double u, double v, int* face) -> std::optional<double> {
    const Eigen::Vector3d o = T.inverse() * Eigen::Vector3d::Zero();
    const Eigen::Vector3d d = T.linear().transpose() * ray(cam, u, v);
    double enter = -1e300, leave = 1e300;
    int entering = -1;
    for (int k = 0; k < 3; ++k) {
      double t0 = (-0.05 - o[k]) / d[k], t1 = (0.05 - o[k]) / d[k];
      int side = 0;
      if (t0 > t1) {
        std::swap(t0, t1);
        side = 1;
      }
      if (t0 > enter) {
        enter = t0;
        entering = 2 * k + side;
      }
      leave = std::min(leave, t1);
    }
    if (enter > leave || enter <= 0) return std::nullopt;
    if (face != nullptr) *face = entering;
    return enter;  // the ray's z component is 1: its parameter is the depth
  };
  const std::size_t ambiguous =
      expect_coverage(frame.depth, [&](double u, double v) { return cast(u, v, nullptr).has_value(); });
  EXPECT_LT(ambiguous, 10u);
  std::size_t checked = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      int face = -1;
      const std::optional<double> z = cast(u, v, &face);
      if (!z || frame.depth.at(u, v) == 0.0f) continue;
      const auto same_face = [&](double uu, double vv) -> std::optional<double> {
        int f = -1;
        const std::optional<double> zz = cast(uu, vv, &f);
        return (zz && f == face) ? zz : std::nullopt;
      };
      const double tol = snap_tolerance(same_face, u, v);
      if (tol == 0.0) continue;  // at an edge between faces
      EXPECT_NEAR(frame.depth.at(u, v), *z, tol) << u << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000u);
}

// Fronto-parallel cube: the silhouette is the front face, a square whose sides project to
// u = cx +- 0.05 f / 0.45 exactly, and every pixel inside shows depth 0.45.
TEST(RendererCoverage, FrontoParallelCubeHasExactArea) {
  const CameraIntrinsics cam = make_camera(120, 100, 300.0, 60.2, 49.9);
  const TriangleMesh cube = make_cube(0.05f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.5);
  Renderer renderer;
  RenderedFrame frame;
  renderer.render(cam, {object_of(cube, T)}, std::nullopt, frame);
  // Front face: u in [60.2 - 33.33, 60.2 + 33.33) = [26.87, 93.53): u = 27 .. 93, 67 columns;
  // v in [49.9 - 33.33, 49.9 + 33.33) = [16.57, 83.23): v = 17 .. 83, 67 rows.
  const double half = 0.05 * 300.0 / 0.45;
  const int u0 = static_cast<int>(std::ceil(60.2 - half)), u1 = static_cast<int>(std::ceil(60.2 + half)) - 1;
  const int v0 = static_cast<int>(std::ceil(49.9 - half)), v1 = static_cast<int>(std::ceil(49.9 + half)) - 1;
  ASSERT_EQ(u1 - u0 + 1, 67);
  ASSERT_EQ(v1 - v0 + 1, 67);
  EXPECT_EQ(covered(frame.depth), 67u * 67u);
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) ASSERT_NEAR(frame.depth.at(u, v), 0.45f, 1e-6f) << u << ", " << v;
  }
}

// ---------------------------------------------------------------------------------------------
// Depth: perspective correctness, occlusion, the plane, near and far

// Corners placed on the 1/256-px grid, so the snap changes nothing and the only error is float
// rounding. Depth runs from 0.6 to 3 m across the triangle: interpolating z (instead of 1/z)
// linearly in screen space would be wrong by centimetres here.
TEST(RendererDepth, SlantedTriangleDepthIsPerspectiveCorrect) {
  const CameraIntrinsics cam = make_camera(100, 80, 250.0, 50.0, 40.0);
  const Eigen::Vector3d a = at_pixel(cam, 5.0, 8.0, 0.6).cast<double>();
  const Eigen::Vector3d b = at_pixel(cam, 95.0, 12.0, 3.0).cast<double>();
  const Eigen::Vector3d c = at_pixel(cam, 40.0, 75.0, 1.5).cast<double>();
  const TriangleMesh tri = make_mesh({a.cast<float>(), b.cast<float>(), c.cast<float>()}, {{0, 1, 2}});
  Renderer renderer;
  RenderedFrame frame;
  renderer.render(cam, {object_of(tri)}, std::nullopt, frame);
  double max_error = 0.0, max_linear_error = 0.0;
  std::size_t n = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const std::optional<double> z = hit_triangle(cam, u, v, a, b, c);
      if (!z || frame.depth.at(u, v) == 0.0f) continue;
      max_error = std::max(max_error, std::abs(frame.depth.at(u, v) - *z) / *z);
      // What screen-linear z would give: barycentrics of (u, v) in the projected triangle.
      const Eigen::Vector2d pa(5, 8), pb(95, 12), pc(40, 75), p(u, v);
      const auto cross = [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) {
        return x.x() * y.y() - x.y() * y.x();
      };
      const double area = cross(pb - pa, pc - pa);
      const double wb = cross(p - pa, pc - pa) / area, wc = cross(pb - pa, p - pa) / area;
      max_linear_error = std::max(max_linear_error, std::abs(0.6 + wb * 2.4 + wc * 0.9 - *z));
      ++n;
    }
  }
  EXPECT_GT(n, 2000u);
  EXPECT_LT(max_error, 1e-6);
  EXPECT_GT(max_linear_error, 0.1);  // the test would catch linear-z interpolation
}

// Two squares at 1.0 m and 1.5 m overlapping in the middle, drawn in both orders: the nearer one
// wins where they overlap, whatever the order; a wall at 1.2 m then hides the farther one entirely.
TEST(RendererDepth, NearestSurfaceWinsInAnyOrderAndThePlaneOccludes) {
  const CameraIntrinsics cam = make_camera(60, 40, 100.0, 30.0, 20.0);
  const auto square = [&](double u0, double u1, double z) {
    return make_mesh(
        {at_pixel(cam, u0, 5.5, z), at_pixel(cam, u1, 5.5, z), at_pixel(cam, u0, 30.5, z), at_pixel(cam, u1, 30.5, z)},
        {{0, 1, 2}, {3, 2, 1}});
  };
  const TriangleMesh near_square = square(5.5, 35.5, 1.0);  // u = 6 .. 35
  const TriangleMesh far_square = square(20.5, 50.5, 1.5);  // u = 21 .. 50
  Renderer renderer;
  RenderedFrame frame;
  for (const bool near_first : {true, false}) {
    const std::vector<RenderObject> objects =
        near_first ? std::vector<RenderObject>{object_of(near_square), object_of(far_square)}
                   : std::vector<RenderObject>{object_of(far_square), object_of(near_square)};
    const std::uint16_t near_id = near_first ? 1 : 2, far_id = near_first ? 2 : 1;
    renderer.render(cam, objects, std::nullopt, frame);
    EXPECT_EQ(frame.instance.at(10, 10), near_id);
    EXPECT_EQ(frame.instance.at(28, 10), near_id);  // overlap
    EXPECT_FLOAT_EQ(frame.depth.at(28, 10), 1.0f);
    EXPECT_EQ(frame.instance.at(40, 10), far_id);
    EXPECT_FLOAT_EQ(frame.depth.at(40, 10), 1.5f);
    EXPECT_EQ(frame.instance.at(55, 10), 0);
    EXPECT_EQ(frame.depth.at(55, 10), 0.0f);
    EXPECT_EQ(frame.instance.at(10, 35), 0);
  }
  SupportPlane wall;
  wall.normal = Eigen::Vector3d::UnitZ();
  wall.offset_m = -1.2;  // z = 1.2
  renderer.render(cam, {object_of(near_square), object_of(far_square)}, wall, frame);
  std::size_t far_pixels = 0;
  for (const std::uint16_t id : frame.instance.data) far_pixels += id == 2 ? 1 : 0;
  EXPECT_EQ(far_pixels, 0u);
  EXPECT_EQ(frame.instance.at(28, 10), 1);
  EXPECT_EQ(frame.instance.at(40, 10), kPlaneInstanceId);
  EXPECT_FLOAT_EQ(frame.depth.at(40, 10), 1.2f);
  EXPECT_EQ(frame.instance.at(55, 35), kPlaneInstanceId);  // the wall fills the background
}

// A floor 0.5 m below the camera (y = 0.5): pixel row v sees it at z = 0.5 fy / (v - cy), rows at or
// above the horizon (v <= cy) see nothing; far_m cuts it off; a cube standing in it is half hidden.
TEST(RendererDepth, SupportPlaneDepthAndIdAndFarLimit) {
  const CameraIntrinsics cam = make_camera(64, 48, 80.0, 31.5, 23.5);
  SupportPlane floor;
  floor.normal = Eigen::Vector3d(0.0, 2.0, 0.0);  // not unit: allowed
  floor.offset_m = -1.0;                          // 2 y - 1 = 0
  Renderer renderer;
  RenderedFrame frame;
  renderer.render(cam, {}, floor, frame);
  for (int v = 0; v < cam.height; ++v) {
    const double expected = v > cam.cy ? 0.5 * cam.fy / (v - cam.cy) : 0.0;
    for (int u = 0; u < cam.width; u += 9) {
      EXPECT_NEAR(frame.depth.at(u, v), expected, 1e-6 * expected) << u << ", " << v;
      EXPECT_EQ(frame.instance.at(u, v), expected > 0 ? kPlaneInstanceId : 0);
    }
  }
  RenderParams limited;
  limited.far_m = 5.0;  // 0.5 * 80 / (v - 23.5) <= 5  <=>  v >= 31.5
  Renderer near_only(limited);
  near_only.render(cam, {}, floor, frame);
  EXPECT_EQ(frame.depth.at(10, 31), 0.0f);  // 5.33 m
  EXPECT_NEAR(frame.depth.at(10, 32), 40.0 / 8.5, 1e-6);

  // A cube of half-size 0.3 centred on the floor 3 m ahead (y 0.2 .. 0.8, front face z = 2.7).
  // Column u = 31 looks along x ~ 0: the front face spans v = 23.5 + 80 y / 2.7 = 29.4 .. 38.3 above
  // the floor; below that line the floor (z = 40 / (v - 23.5) < 2.7) hides the cube's lower half.
  const TriangleMesh cube = make_cube(0.3f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.0, 0.5, 3.0);
  renderer.render(cam, {object_of(cube, T)}, floor, frame);
  EXPECT_EQ(frame.instance.at(31, 34), 1);
  EXPECT_NEAR(frame.depth.at(31, 34), 2.7, 1e-6);
  EXPECT_EQ(frame.instance.at(31, 40), kPlaneInstanceId);  // floor at 2.42 m, in front of the cube
  EXPECT_NEAR(frame.depth.at(31, 40), 40.0 / 16.5, 1e-6);
  EXPECT_EQ(frame.instance.at(31, 26), kPlaneInstanceId);  // above the cube: the floor at 16 m
  EXPECT_EQ(frame.instance.at(31, 20), 0);                 // above the horizon: nothing
}

// near_m = 0.5 and a triangle reaching from 2 m to behind the camera: it is cut exactly at z = 0.5
// (a pixel shows it iff its ray meets the triangle at z >= 0.5), with correct depth up to the cut,
// no non-finite values, and two such triangles sharing a clipped edge still cover every sample once.
TEST(RendererDepth, TrianglesCrossingTheNearPlaneAreClippedExactly) {
  const CameraIntrinsics cam = make_camera(80, 60, 60.0, 40.0, 30.0);
  RenderParams params;
  params.near_m = 0.5;
  Renderer renderer(params);
  // A planar parallelogram a b c d: the second half has two corners behind the camera.
  const Eigen::Vector3d a(-0.8, -0.5, 2.0), b(0.9, -0.4, 2.0), c(0.1, 0.6, -1.0);
  const Eigen::Vector3d d = a + c - b;
  const TriangleMesh quad =
      make_mesh({a.cast<float>(), b.cast<float>(), c.cast<float>(), d.cast<float>()}, {{0, 1, 2}, {0, 2, 3}});
  const TriangleMesh first = make_mesh(quad.vertices, {quad.faces[0]});
  const TriangleMesh second = make_mesh(quad.vertices, {quad.faces[1]});

  Image<float> depth;
  renderer.render_depth(cam, object_of(first), depth);
  const auto z_first = [&](double u, double v) -> std::optional<double> {
    const std::optional<double> z = hit_triangle(cam, u, v, a, b, c);
    return (z && *z >= 0.5) ? z : std::nullopt;
  };
  expect_coverage(depth, [&](double u, double v) { return z_first(u, v).has_value(); });
  std::size_t checked = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      ASSERT_TRUE(std::isfinite(depth.at(u, v)));
      if (depth.at(u, v) == 0.0f) continue;
      EXPECT_GE(depth.at(u, v), 0.5f * (1 - 1e-6f));
      const double tol = snap_tolerance(z_first, u, v);
      if (tol == 0.0) continue;
      EXPECT_NEAR(depth.at(u, v), *z_first(u, v), tol) << u << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 500u);
  const std::size_t n_first = covered(depth);
  renderer.render_depth(cam, object_of(second), depth);
  const std::size_t n_second = covered(depth);
  EXPECT_GT(n_second, 100u);
  renderer.render_depth(cam, object_of(quad), depth);
  EXPECT_EQ(covered(depth), n_first + n_second);
  const auto in_quad = [&](double u, double v) {
    for (const auto& [p, q, r] : {std::array{a, b, c}, std::array{a, c, d}}) {
      const std::optional<double> z = hit_triangle(cam, u, v, p, q, r);
      if (z && *z >= 0.5) return true;
    }
    return false;
  };
  expect_coverage(depth, in_quad);
}

TEST(RendererDepth, GeometryBehindTheCameraOrAtItsCentreDrawsNothingAndNeverGarbage) {
  const CameraIntrinsics cam = make_camera(40, 30, 50.0, 20.0, 15.0);
  Renderer renderer;
  Image<float> depth;
  const TriangleMesh behind = make_mesh({{-1, -1, -2}, {1, -1, -2}, {0, 1, -2}}, {{0, 1, 2}});
  renderer.render_depth(cam, object_of(behind), depth);
  EXPECT_EQ(covered(depth), 0u);
  // One corner in the plane of the camera centre (z = 0: it projects to infinity), the others in
  // front.
  const TriangleMesh touching = make_mesh({{0.2f, 0.1f, 0}, {0.5f, -0.2f, 1}, {-0.3f, 0.4f, 1}}, {{0, 1, 2}});
  renderer.render_depth(cam, object_of(touching), depth);
  EXPECT_GT(covered(depth), 0u);
  for (const float d : depth.data) {
    ASSERT_TRUE(std::isfinite(d));
    if (d > 0) {
      EXPECT_GE(d, 0.01f * (1 - 1e-6f));
    }
  }
  // A triangle whose plane contains the camera centre is seen edge-on: nothing to draw.
  const TriangleMesh edge_on = make_mesh({{0, 0, 0}, {0.5f, -0.2f, 1}, {-0.3f, 0.4f, 1}}, {{0, 1, 2}});
  renderer.render_depth(cam, object_of(edge_on), depth);
  EXPECT_EQ(covered(depth), 0u);
}

// Random triangles of every scale, many crossing the near plane or reaching behind the camera, some
// thousands of metres wide (clipped at the guard band): every pixel shows the nearest triangle its
// ray meets at z >= near_m, or nothing. Pixels where the nearest triangle changes within 0.01 px
// (its edges, intersections) are ambiguous after the 1/256-px snap and skipped.
TEST(RendererDepth, RandomTrianglesOfAnyScaleGiveTheNearestHitOrNothing) {
  const CameraIntrinsics cam = make_camera(64, 48, 50.0, 31.7, 23.2);
  RenderParams params;
  params.near_m = 0.2;
  Renderer renderer(params);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const std::array<double, 3> scales{0.3, 3.0, 3000.0};
  std::size_t checked = 0, skipped = 0, empty = 0, crossing_near = 0, beyond_guard_band = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed);
    std::vector<std::array<Eigen::Vector3d, 3>> triangles;
    TriangleMesh mesh;
    for (std::uint32_t i = 0; i < 24; ++i) {
      // One corner in view, the other two up to s metres away from it sideways and up to 3 m in
      // depth: the widest project tens of thousands of pixels out, beyond the guard band.
      const double s = scales[i % 3];
      std::array<Eigen::Vector3d, 3> t;
      t[0] = Eigen::Vector3d(0.5 * unit(rng), 0.4 * unit(rng), 1.5 + unit(rng));
      for (std::size_t j = 1; j < 3; ++j) {
        t[j] = t[0] + Eigen::Vector3d(s * unit(rng), s * unit(rng), std::min(s, 3.0) * unit(rng));
      }
      if (i % 8 == 0) t[1].z() = 0.0;  // in the camera centre's plane
      if (i % 8 == 4) t[2].z() = params.near_m;
      for (Eigen::Vector3d& p : t) {
        mesh.vertices.push_back(p.cast<float>());
        p = mesh.vertices.back().cast<double>();  // what the renderer sees
        if (p.z() < params.near_m) ++crossing_near;
        if (p.z() > 0 && std::abs(cam.fx * p.x() / p.z()) > 10000.0) ++beyond_guard_band;
      }
      triangles.push_back(t);
      mesh.faces.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    }
    Image<float> depth;
    renderer.render_depth(cam, object_of(mesh), depth);

    const auto nearest = [&](double u, double v) {
      std::pair<int, double> best{-1, INFINITY};
      for (std::size_t k = 0; k < triangles.size(); ++k) {
        const auto& [a, b, c] = triangles[k];
        const std::optional<double> z = hit_triangle(cam, u, v, a, b, c);
        if (z && *z >= params.near_m && *z < best.second) best = {static_cast<int>(k), *z};
      }
      return best;
    };
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        ASSERT_TRUE(std::isfinite(depth.at(u, v)));
        const auto [k, z] = nearest(u, v);
        bool stable = true;
        for (const auto& [du, dv] : {std::pair{0.01, 0.0}, {-0.01, 0.0}, {0.0, 0.01}, {0.0, -0.01}}) {
          stable = stable && nearest(u + du, v + dv).first == k;
        }
        if (!stable) {
          ++skipped;
          continue;
        }
        if (k < 0) {
          EXPECT_EQ(depth.at(u, v), 0.0f) << "seed " << seed << ", pixel " << u << ", " << v;
          ++empty;
          continue;
        }
        const auto& [a, b, c] = triangles[static_cast<std::size_t>(k)];
        const auto z_of_k = [&](double uu, double vv) { return hit_triangle(cam, uu, vv, a, b, c); };
        EXPECT_NEAR(depth.at(u, v), z, snap_tolerance(z_of_k, u, v))
            << "seed " << seed << ", pixel " << u << ", " << v << ", triangle " << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(crossing_near, 50u);
  EXPECT_GT(beyond_guard_band, 20u);
  EXPECT_GT(checked, 8u * 2000u);
  EXPECT_GT(empty, 200u);
  EXPECT_LT(skipped, 8u * 50u);
}

// ---------------------------------------------------------------------------------------------
// Faces, colour, buffers

// The upper half of the first test's square, seen from its back and, with its corners reversed,
// from its front: drawn both ways by default, only from the front with cull_back_faces.
TEST(RendererFaces, BothSidesByDefaultBackFacesCulledOnRequest) {
  const CameraIntrinsics cam = make_camera(48, 40, 100.0, 20.0, 20.0);
  // Corners go right, then down-left on the screen: by the right-hand rule the normal points along
  // +z, away from the camera, so the camera sees this triangle's back.
  const TriangleMesh back = make_mesh(
      {at_pixel(cam, 10.5, 10.5, 2), at_pixel(cam, 30.5, 10.5, 2), at_pixel(cam, 10.5, 30.5, 2)}, {{0, 1, 2}});
  const TriangleMesh front = make_mesh(back.vertices, {{0, 2, 1}});
  RenderParams cull;
  cull.cull_back_faces = true;
  Renderer both, culling(cull);
  Image<float> depth;
  both.render_depth(cam, object_of(back), depth);
  EXPECT_EQ(covered(depth), 190u);
  culling.render_depth(cam, object_of(back), depth);
  EXPECT_EQ(covered(depth), 0u);
  culling.render_depth(cam, object_of(front), depth);
  EXPECT_EQ(covered(depth), 190u);

  // A closed convex mesh looks the same either way: the back faces are all hidden.
  const TriangleMesh cube = make_cube(0.05f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_euler_xyz({-0.5, 0.2, 1.0});
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.4);
  Image<float> culled;
  both.render_depth(cam, object_of(cube, T), depth);
  culling.render_depth(cam, object_of(cube, T), culled);
  EXPECT_GT(covered(depth), 300u);
  EXPECT_EQ(depth.data, culled.data);
}

// RenderObject::closed takes effect: a triangle seen from behind and marked closed (wrongly: it is
// open) is skipped; once the near plane cuts it, nothing is skipped and it is drawn.
TEST(RendererFaces, ClosedFlagSkipsBackFacesUnlessTheNearPlaneCuts) {
  const CameraIntrinsics cam = make_camera(48, 40, 100.0, 20.0, 20.0);
  // Seen from its back (see BothSidesByDefaultBackFacesCulledOnRequest), tilted so that its corners
  // lie at depths 1, 2 and 3.
  const TriangleMesh back = make_mesh(
      {at_pixel(cam, 10.5, 10.5, 1), at_pixel(cam, 30.5, 10.5, 2), at_pixel(cam, 10.5, 30.5, 3)}, {{0, 1, 2}});
  RenderObject object = object_of(back);
  object.closed = true;
  Image<float> depth;
  Renderer far_near;  // near_m 0.01: the whole triangle is beyond it
  far_near.render_depth(cam, object, depth);
  EXPECT_EQ(covered(depth), 0u);
  object.closed = false;
  far_near.render_depth(cam, object, depth);
  EXPECT_EQ(covered(depth), 190u);
  RenderParams cutting;
  cutting.near_m = 1.5;  // the corner at depth 1 is nearer
  Renderer cut(cutting);
  object.closed = true;
  cut.render_depth(cam, object, depth);
  EXPECT_GT(covered(depth), 50u);
  RenderedFrame frame;
  cut.render(cam, {object}, std::nullopt, frame);
  EXPECT_EQ(frame.depth.data, depth.data);
}

// RenderObject::closed skips the back faces of a closed mesh: the same picture as drawing both
// sides, on a real scan (the LM-O duck, closed, 15.8k faces) at poses all round it. Only where a
// front and a back face meet at the silhouette may the other one of the two take a sample; there
// the depths agree to float rounding. When the near plane cuts the object the camera may look into
// it, so nothing is skipped: exactly the two-sided image.
TEST(RendererFaces, ClosedMeshSkipsBackFacesWithTheSameImage) {
  POSE6D_REQUIRE_DATA();
  const TriangleMesh duck = io::read_ply_mesh(shared_data("lmo/models/obj_000009.ply"), 0.001);
  ASSERT_TRUE(is_closed_outward(duck));
  const CameraIntrinsics cam = make_camera(320, 240, 300.0, 160.0, 120.0);
  RenderParams params;
  params.shade = false;
  Renderer renderer(params);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-3.14159, 3.14159);
  std::size_t pixels = 0, differing = 0;
  for (int k = 0; k < 12; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotation_from_euler_xyz({angle(rng), angle(rng), angle(rng)});
    T.translation() = Eigen::Vector3d(0.0, 0.0, 0.3);
    RenderObject both = object_of(duck, T);
    RenderObject front = both;
    front.closed = true;
    RenderedFrame a, b;
    renderer.render(cam, {both}, std::nullopt, a);
    renderer.render(cam, {front}, std::nullopt, b);
    EXPECT_EQ(a.instance.data, b.instance.data) << "pose " << k;
    for (std::size_t i = 0; i < a.depth.data.size(); ++i) {
      if (a.depth.data[i] == 0.0f) continue;
      ++pixels;
      if (a.depth.data[i] != b.depth.data[i]) {
        ++differing;
        EXPECT_NEAR(a.depth.data[i], b.depth.data[i], 1e-5f) << "pose " << k << " pixel " << i;
      }
    }
  }
  EXPECT_GT(pixels, 12u * 2000u);
  EXPECT_LT(differing, pixels / 200) << "a silhouette effect, not a different picture";

  // The near plane through the middle of the duck (its origin, 0.3 m away): its inside shows.
  RenderParams near = params;
  near.near_m = 0.3;
  Renderer cut(near);
  RenderObject both = object_of(duck, Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, 0.3)));
  RenderObject front = both;
  front.closed = true;
  RenderedFrame a, b;
  cut.render(cam, {both}, std::nullopt, a);
  cut.render(cam, {front}, std::nullopt, b);
  EXPECT_GT(covered(a.depth), 1000u);
  EXPECT_EQ(a.depth.data, b.depth.data);
}

// Lambert with the light at the camera: a fronto-parallel face at pixel (u, v) has
// cos = 1 / |r|, r = ((u - cx)/f, (v - cy)/f, 1), so the channel is round(c (a + (1 - a) / |r|)).
TEST(RendererColour, FlatColourLambertShading) {
  const CameraIntrinsics cam = make_camera(48, 40, 20.0, 20.0, 20.0);  // short focal: wide angles
  const TriangleMesh tri =
      make_mesh({at_pixel(cam, 0.5, 0.5, 1), at_pixel(cam, 47.5, 0.5, 1), at_pixel(cam, 0.5, 39.5, 1)}, {{0, 1, 2}});
  RenderObject o = object_of(tri);
  o.color = Rgb{200, 100, 50};
  RenderParams params;
  params.ambient = 0.25;
  Renderer renderer(params);
  RenderedFrame frame;
  renderer.render(cam, {o}, std::nullopt, frame);
  for (const auto& [u, v] : {std::pair{20, 20}, {2, 2}, {30, 5}, {5, 30}}) {
    const double gain = 0.25 + 0.75 / ray(cam, u, v).norm();
    EXPECT_NEAR(frame.color.at(u, v, 0), 200 * gain, 0.501) << u << ", " << v;
    EXPECT_NEAR(frame.color.at(u, v, 1), 100 * gain, 0.501);
    EXPECT_NEAR(frame.color.at(u, v, 2), 50 * gain, 0.501);
  }
  EXPECT_EQ(frame.color.at(20, 20, 0), 200);  // on the optical axis: full light, exactly
  EXPECT_EQ(frame.color.at(40, 30, 0), 0);    // outside: black background
}

// Vertex colours on a slanted triangle: the colour at a pixel is the barycentric mix at the 3D
// point the pixel sees (perspective-correct), which differs here from a mix in screen space.
TEST(RendererColour, VertexColoursInterpolatedPerspectiveCorrectly) {
  const CameraIntrinsics cam = make_camera(80, 60, 100.0, 40.0, 30.0);
  const Eigen::Vector3d a = at_pixel(cam, 5, 5, 0.5).cast<double>();
  const Eigen::Vector3d b = at_pixel(cam, 75, 10, 3.0).cast<double>();
  const Eigen::Vector3d c = at_pixel(cam, 20, 55, 1.0).cast<double>();
  TriangleMesh tri = make_mesh({a.cast<float>(), b.cast<float>(), c.cast<float>()}, {{0, 1, 2}});
  tri.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  RenderParams params;
  params.ambient = 1.0;  // no angle dependence: the colour alone
  Renderer renderer(params);
  RenderedFrame frame;
  renderer.render(cam, {object_of(tri)}, std::nullopt, frame);
  const int u = 35, v = 22;
  const std::optional<double> z = hit_triangle(cam, u, v, a, b, c);
  ASSERT_TRUE(z);
  const Eigen::Vector3d p = *z * ray(cam, u, v);
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double wa = n.dot((c - b).cross(p - b)) / n.squaredNorm();
  const double wb = n.dot((a - c).cross(p - c)) / n.squaredNorm();
  const double wc = 1.0 - wa - wb;
  EXPECT_NEAR(frame.color.at(u, v, 0), 255 * wa, 1.0);
  EXPECT_NEAR(frame.color.at(u, v, 1), 255 * wb, 1.0);
  EXPECT_NEAR(frame.color.at(u, v, 2), 255 * wc, 1.0);
  // The screen-space mix at the same pixel is far off (so the test tells the two apart).
  const Eigen::Vector2d pa(5, 5), pb(75, 10), pc(20, 55), q(u, v);
  const auto cross = [](const Eigen::Vector2d& x, const Eigen::Vector2d& y) { return x.x() * y.y() - x.y() * y.x(); };
  const double screen_wb = cross(q - pa, pc - pa) / cross(pb - pa, pc - pa);
  EXPECT_GT(std::abs(255 * screen_wb - 255 * wb), 10.0);
}

// The exact Lambert gain a + (1 - a) |n . r| / (|n| |r|) for the ray through pixel (u, v).
double lambert_gain(const CameraIntrinsics& cam, int u, int v, const Eigen::Vector3d& normal, double ambient) {
  const Eigen::Vector3d r = ray(cam, u, v);
  return ambient + (1.0 - ambient) * std::abs(normal.dot(r)) / (normal.norm() * r.norm());
}

// A slanted face lit from the camera: at every pixel it covers, each channel is the flat colour
// times the exact Lambert gain of that pixel's ray, rounded (float arithmetic inside: within 0.501).
TEST(RendererColour, SlantedFlatFaceIsTheLambertFormulaAtEveryPixel) {
  const CameraIntrinsics cam = make_camera(61, 47, 40.0, 30.0, 23.0);  // odd sizes: every code path
  const Eigen::Vector3d a = at_pixel(cam, 2, 3, 0.6).cast<double>();
  const Eigen::Vector3d b = at_pixel(cam, 58, 6, 2.0).cast<double>();
  const Eigen::Vector3d c = at_pixel(cam, 10, 44, 1.1).cast<double>();
  const TriangleMesh tri = make_mesh({a.cast<float>(), b.cast<float>(), c.cast<float>()}, {{0, 1, 2}});
  RenderObject o = object_of(tri);
  o.color = Rgb{250, 130, 7};
  RenderParams params;
  params.ambient = 0.2;
  Renderer renderer(params);
  RenderedFrame frame;
  renderer.render(cam, {o}, std::nullopt, frame);
  const Eigen::Vector3d n = (b - a).cross(c - a);
  std::size_t checked = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      if (frame.instance.at(u, v) != 1) {
        ASSERT_EQ(frame.color.at(u, v, 0) + frame.color.at(u, v, 1) + frame.color.at(u, v, 2), 0) << u << ", " << v;
        continue;
      }
      const double gain = lambert_gain(cam, u, v, n, params.ambient);
      for (int ch = 0; ch < 3; ++ch) {
        ASSERT_NEAR(frame.color.at(u, v, ch), (*o.color)[static_cast<std::size_t>(ch)] * gain, 0.501)
            << u << ", " << v << " channel " << ch;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 500u);
}

// The support plane, alone and with an object in front of part of it: at every plane pixel the
// colour is the plane colour times the exact Lambert gain, and the plane pixels the object leaves
// are byte for byte those of the plane alone (plane pixels are shaded four at a time where four
// neighbours are all plane, one at a time beside an object: both give the same bytes).
TEST(RendererColour, PlaneIsTheLambertFormulaAtEveryPixelAndTheSameBesideObjects) {
  const CameraIntrinsics cam = make_camera(61, 47, 35.0, 29.5, 22.0);
  SupportPlane table;
  table.normal = Eigen::Vector3d(0.2, -1.0, -0.45);  // tilted, facing the camera from below
  table.offset_m = 0.5;
  table.color = Rgb{255, 201, 64};
  RenderParams params;
  params.ambient = 0.35;
  Renderer renderer(params);
  RenderedFrame alone;
  renderer.render(cam, {}, table, alone);
  std::size_t plane_pixels = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      if (alone.instance.at(u, v) != kPlaneInstanceId) continue;
      ++plane_pixels;
      const double gain = lambert_gain(cam, u, v, table.normal, params.ambient);
      for (int ch = 0; ch < 3; ++ch) {
        ASSERT_NEAR(alone.color.at(u, v, ch), table.color[static_cast<std::size_t>(ch)] * gain, 0.501)
            << u << ", " << v << " channel " << ch;
      }
    }
  }
  EXPECT_GT(plane_pixels, 1000u);

  const TriangleMesh cube = make_cube(0.05f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_euler_xyz({0.3, -0.4, 0.2});
  T.translation() = Eigen::Vector3d(0.01, 0.05, 0.45);
  RenderedFrame with_cube;
  renderer.render(cam, {object_of(cube, T)}, table, with_cube);
  std::size_t cube_pixels = 0;
  std::size_t compared = 0;
  for (std::size_t i = 0; i < with_cube.instance.data.size(); ++i) {
    if (with_cube.instance.data[i] == 1) ++cube_pixels;
    if (with_cube.instance.data[i] != kPlaneInstanceId) continue;
    ASSERT_EQ(alone.instance.data[i], kPlaneInstanceId);
    for (std::size_t ch = 0; ch < 3; ++ch) ASSERT_EQ(with_cube.color.data[3 * i + ch], alone.color.data[3 * i + ch]) << i;
    ++compared;
  }
  EXPECT_GT(cube_pixels, 50u);
  EXPECT_GT(compared, 1000u);
}

// Deferred shading: a face is shaded only where it won the z-test. A red face in front of a larger
// blue one, drawn before it, after it, as two objects or as one mesh: where they overlap the pixels
// are pure red, never a trace of blue; where only the blue one is, pure blue.
TEST(RendererColour, AHiddenSurfaceNeverShows) {
  const CameraIntrinsics cam = make_camera(48, 40, 50.0, 24.0, 20.0);
  const auto square = [&](double lo, double hi, double z) {
    return std::vector<Eigen::Vector3f>{at_pixel(cam, lo, lo, z), at_pixel(cam, hi, lo, z), at_pixel(cam, hi, hi, z),
                                        at_pixel(cam, lo, hi, z)};
  };
  TriangleMesh red = make_mesh(square(12.5, 27.5, 0.5), {{0, 1, 2}, {0, 2, 3}});
  red.colors.assign(4, Rgb{255, 0, 0});
  TriangleMesh blue = make_mesh(square(6.5, 33.5, 0.9), {{0, 1, 2}, {0, 2, 3}});
  blue.colors.assign(4, Rgb{0, 0, 255});
  TriangleMesh both = red;  // one mesh: the red faces first, then the blue ones
  for (std::size_t i = 0; i < 4; ++i) both.vertices.push_back(blue.vertices[i]);
  both.colors.insert(both.colors.end(), blue.colors.begin(), blue.colors.end());
  both.faces.push_back({4, 5, 6});
  both.faces.push_back({4, 6, 7});
  TriangleMesh both_reversed = both;  // the blue faces first
  std::swap(both_reversed.faces[0], both_reversed.faces[2]);
  std::swap(both_reversed.faces[1], both_reversed.faces[3]);

  RenderParams params;
  params.ambient = 1.0;  // no angle dependence: the colour alone
  Renderer renderer(params);
  const std::vector<std::vector<RenderObject>> scenes = {{object_of(red), object_of(blue)},
                                                         {object_of(blue), object_of(red)},
                                                         {object_of(both)},
                                                         {object_of(both_reversed)}};
  for (std::size_t scene = 0; scene < scenes.size(); ++scene) {
    RenderedFrame frame;
    renderer.render(cam, scenes[scene], std::nullopt, frame);
    std::size_t red_pixels = 0;
    std::size_t blue_pixels = 0;
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const bool in_red = u >= 13 && u <= 27 && v >= 13 && v <= 27;
        const bool in_blue = u >= 7 && u <= 33 && v >= 7 && v <= 33;
        const Rgb got{frame.color.at(u, v, 0), frame.color.at(u, v, 1), frame.color.at(u, v, 2)};
        const Rgb want = in_red ? Rgb{255, 0, 0} : in_blue ? Rgb{0, 0, 255} : Rgb{0, 0, 0};
        ASSERT_EQ(got, want) << "scene " << scene << " pixel " << u << ", " << v;
        red_pixels += in_red;
        blue_pixels += in_blue && !in_red;
        if (in_red) {
          EXPECT_NEAR(frame.depth.at(u, v), 0.5, 1e-6);
        }
      }
    }
    EXPECT_EQ(red_pixels, 15u * 15u);
    EXPECT_EQ(blue_pixels, 27u * 27u - 15u * 15u);
  }
}

// The normal image: unit normals of the surface each pixel sees, camera frame, turned towards the
// camera; on a rotated cube each is one of its six face normals, the one the colour was shaded
// with; on the plane the plane's; zeros elsewhere. Left alone unless asked for.
TEST(RendererNormals, UnitNormalsOfTheVisibleSurfaceFacingTheCamera) {
  const CameraIntrinsics cam = make_camera(64, 48, 60.0, 32.0, 24.0);
  const TriangleMesh cube = make_cube(0.08f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_euler_xyz({0.6, -0.5, 0.3});
  T.translation() = Eigen::Vector3d(0.0, -0.02, 0.5);
  SupportPlane floor;
  floor.normal = Eigen::Vector3d(0.0, 2.0, 0.0);  // not unit length, pointing away from the camera
  floor.offset_m = -0.15;
  RenderParams params;
  params.ambient = 0.25;
  params.normals = true;
  Renderer renderer(params);
  RenderedFrame frame;
  renderer.render(cam, {object_of(cube, T)}, floor, frame);
  ASSERT_EQ(frame.normal.width, cam.width);
  ASSERT_EQ(frame.normal.height, cam.height);
  ASSERT_EQ(frame.normal.channels, 3);

  const Eigen::Matrix3d R = T.linear();
  std::size_t cube_pixels = 0;
  std::size_t floor_pixels = 0;
  std::size_t background = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d n(frame.normal.at(u, v, 0), frame.normal.at(u, v, 1), frame.normal.at(u, v, 2));
      const std::uint16_t id = frame.instance.at(u, v);
      if (id == 0) {
        ASSERT_EQ(n, Eigen::Vector3d::Zero()) << u << ", " << v;
        ++background;
        continue;
      }
      ASSERT_NEAR(n.norm(), 1.0, 1e-6) << u << ", " << v;
      ASSERT_LE(n.dot(ray(cam, u, v)), 0.0) << u << ", " << v;
      if (id == kPlaneInstanceId) {
        ASSERT_NEAR((n - Eigen::Vector3d(0.0, -1.0, 0.0)).norm(), 0.0, 1e-6) << u << ", " << v;
        ++floor_pixels;
        continue;
      }
      // One of the cube's outward face normals: the camera sees the outside of a convex body.
      double best = 1.0;
      for (int axis = 0; axis < 3; ++axis) {
        for (const double sign : {-1.0, 1.0}) best = std::min(best, (n - sign * R.col(axis)).norm());
      }
      ASSERT_LT(best, 1e-5) << u << ", " << v;
      // The shading used the same normal.
      const double gain = params.ambient + (1.0 - params.ambient) * -n.dot(ray(cam, u, v)) / ray(cam, u, v).norm();
      ASSERT_NEAR(frame.color.at(u, v, 0), RenderObject::kDefaultColor[0] * gain, 0.501) << u << ", " << v;
      ++cube_pixels;
    }
  }
  EXPECT_GT(cube_pixels, 300u);
  EXPECT_GT(floor_pixels, 300u);
  EXPECT_GT(background, 100u);

  // The same plane written with the other sign: the same normals.
  SupportPlane flipped = floor;
  flipped.normal = -floor.normal;
  flipped.offset_m = -floor.offset_m;
  RenderedFrame again;
  renderer.render(cam, {object_of(cube, T)}, flipped, again);
  EXPECT_EQ(again.normal.data, frame.normal.data);

  // Off by default: the normal image is not touched, and the rest is the same.
  RenderParams without = params;
  without.normals = false;
  EXPECT_FALSE(RenderParams().normals);
  RenderedFrame plain;
  Renderer(without).render(cam, {object_of(cube, T)}, floor, plain);
  EXPECT_TRUE(plain.normal.empty());
  EXPECT_EQ(plain.color.data, frame.color.data);
}

// A frame reused for a smaller scene and a different camera holds exactly what a fresh frame would.
TEST(RendererBuffers, ReusedFrameEqualsAFreshOne) {
  const CameraIntrinsics big = make_camera(64, 48, 60.0, 32.0, 24.0);
  const CameraIntrinsics small = make_camera(40, 30, 40.0, 20.0, 15.0);
  const TriangleMesh cube = make_cube(0.1f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.05, 0.0, 0.6);
  SupportPlane floor;
  floor.offset_m = -0.3;
  Renderer renderer;
  RenderedFrame reused;
  renderer.render(big, {object_of(cube, T), object_of(cube, T)}, floor, reused);
  for (const CameraIntrinsics& cam : {big, small}) {
    Eigen::Isometry3d moved = T;
    moved.translation().x() = -0.1;
    renderer.render(cam, {object_of(cube, moved)}, std::nullopt, reused);
    RenderedFrame fresh;
    Renderer().render(cam, {object_of(cube, moved)}, std::nullopt, fresh);
    EXPECT_EQ(reused.depth.width, cam.width);
    EXPECT_EQ(reused.depth.data, fresh.depth.data);
    EXPECT_EQ(reused.instance.data, fresh.instance.data);
    EXPECT_EQ(reused.color.data, fresh.color.data);
    EXPECT_GT(covered(fresh.depth), 50u);
  }
}

// render_depth draws one object as if alone: the same depth as render() of that object alone, and
// on a padded canvas the part cut off by the image border too (BOP's px_count_all).
TEST(RendererBuffers, ObjectAloneAndPaddedCanvas) {
  const CameraIntrinsics cam = make_camera(64, 48, 60.0, 32.0, 24.0);
  const TriangleMesh cube = make_cube(0.1f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rotation_from_euler_xyz({0.3, 0.2, 0.1});
  T.translation() = Eigen::Vector3d(0.55, 0.0, 1.0);  // across the right border
  Renderer renderer;
  RenderedFrame frame;
  renderer.render(cam, {object_of(cube, T)}, std::nullopt, frame);
  Image<float> alone;
  renderer.render_depth(cam, object_of(cube, T), alone);
  EXPECT_EQ(alone.data, frame.depth.data);

  const CameraIntrinsics padded = padded_camera(cam, cam.width, cam.height);
  EXPECT_EQ(padded.width, 3 * cam.width);
  EXPECT_DOUBLE_EQ(padded.cx, cam.cx + cam.width);
  Image<float> full;
  renderer.render_depth(padded, object_of(cube, T), full);
  std::size_t inside_image = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      EXPECT_NEAR(full.at(u + cam.width, v + cam.height), alone.at(u, v), 1e-6f);
      inside_image += full.at(u + cam.width, v + cam.height) > 0 ? 1 : 0;
    }
  }
  EXPECT_EQ(inside_image, covered(alone));
  EXPECT_GT(covered(full), inside_image + 100);  // the truncated part
  EXPECT_THROW(padded_camera(cam, -1, 0), InvalidArgument);
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST(RendererErrors, BadInputIsANamedInvalidArgument) {
  const CameraIntrinsics cam = make_camera(32, 24, 30.0, 16.0, 12.0);
  const TriangleMesh cube = make_cube(0.1f);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, 1);
  Renderer renderer;
  RenderedFrame frame;
  const auto expect_error = [&](const std::function<void()>& call, const std::string& words) {
    try {
      call();
      ADD_FAILURE() << "no error; expected one mentioning '" << words << "'";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  const auto render_one = [&](const RenderObject& o) {
    renderer.render(cam, {object_of(cube, T), o}, std::nullopt, frame);
  };

  expect_error([&] { render_one(RenderObject{}); }, "object 1: mesh is null");
  TriangleMesh bad_face = cube;
  bad_face.faces[5][1] = 8;
  expect_error([&] { render_one(object_of(bad_face, T)); }, "face 5 has vertex index 8");
  TriangleMesh bad_vertex = cube;
  bad_vertex.vertices[3].y() = std::nanf("");
  expect_error([&] { render_one(object_of(bad_vertex, T)); }, "vertex 3 is not finite");
  TriangleMesh bad_colours = cube;
  bad_colours.colors.resize(3);
  expect_error([&] { render_one(object_of(bad_colours, T)); }, "3 colours for 8 vertices");
  Eigen::Isometry3d scaled = T;
  scaled.linear() *= 1.1;
  expect_error([&] { render_one(object_of(cube, scaled)); }, "not a rotation");
  Eigen::Isometry3d mirrored = T;
  mirrored.linear()(0, 0) = -1.0;
  expect_error([&] { render_one(object_of(cube, mirrored)); }, "not a rotation");
  Eigen::Isometry3d far_away = T;
  far_away.translation().x() = INFINITY;
  expect_error([&] { render_one(object_of(cube, far_away)); }, "translation is not finite");

  CameraIntrinsics no_size = cam;
  no_size.width = 0;
  expect_error([&] { renderer.render(no_size, {}, std::nullopt, frame); }, "camera size");
  CameraIntrinsics huge = cam;
  huge.height = Renderer::kMaxImageSide + 1;
  expect_error([&] { renderer.render(huge, {}, std::nullopt, frame); }, "camera size");
  CameraIntrinsics no_focal = cam;
  no_focal.fx = 0.0;
  expect_error([&] { renderer.render_depth(no_focal, object_of(cube, T), frame.depth); }, "fx");
  SupportPlane flat;
  flat.normal = Eigen::Vector3d::Zero();
  expect_error([&] { renderer.render(cam, {}, flat, frame); }, "plane normal");

  RenderParams p;
  p.near_m = 0.0;
  expect_error([&] { const Renderer r(p); }, "near_m");
  p = RenderParams{};
  p.far_m = 0.005;
  expect_error([&] { const Renderer r(p); }, "far_m");
  p = RenderParams{};
  p.ambient = 1.5;
  expect_error([&] { const Renderer r(p); }, "ambient");

  // Nothing was drawn by the failed calls: the frame is still the last good render's (none here).
  EXPECT_TRUE(frame.depth.empty());
}

// ---------------------------------------------------------------------------------------------
// Acceptance on real data: LM-O test scene 2, image 3 (Kinect v1), the real models at the ground
// truth poses against the real depth; visibility computed the way the BOP toolkit's calc_gt_info
// does: distance images (length of the ray, not z), an object's own render (alone) visible where it
// is at most delta = 15 mm behind the measured surface or where the sensor measured nothing
// ("bop19" mode), px_count_all on a canvas padded by the image size on each side.
TEST(RendererLmo, ReproducesTheRealKinectDepthAndBopVisibility) {
  POSE6D_REQUIRE_DATA();
  const CameraIntrinsics cam = io::read_camera_json(shared_data("lmo/camera.json"));
  const std::vector<io::GtPose> gt = io::read_scene_gt(shared_data("lmo/test/000002/scene_gt.json")).at(3);
  const std::vector<io::GtInfo> info = io::read_scene_gt_info(shared_data("lmo/test/000002/scene_gt_info.json")).at(3);
  const DepthImage measured = io::read_depth(shared_data("lmo/test/000002/depth/000003.png"));
  ASSERT_EQ(gt.size(), info.size());
  ASSERT_EQ(measured.width, cam.width);

  std::map<int, TriangleMesh> models;
  std::vector<RenderObject> objects;
  for (const io::GtPose& g : gt) {
    char name[32];
    std::snprintf(name, sizeof name, "lmo/models/obj_%06d.ply", g.obj_id);
    if (!models.count(g.obj_id)) models[g.obj_id] = io::read_ply_mesh(shared_data(name), 0.001);
  }
  for (const io::GtPose& g : gt) objects.push_back(object_of(models.at(g.obj_id), g.T_cam_obj));

  RenderParams params;
  params.shade = false;
  Renderer renderer(params);
  RenderedFrame frame;
  renderer.render(cam, objects, std::nullopt, frame);

  const double metres_per_unit = cam.metres_per_unit();
  std::vector<double> residuals;
  for (std::size_t i = 0; i < frame.depth.data.size(); ++i) {
    const std::uint16_t id = frame.instance.data[i];
    if (id == 0 || id > objects.size() || measured.data[i] == 0) continue;
    residuals.push_back(std::abs(frame.depth.data[i] - measured.data[i] * metres_per_unit));
  }
  ASSERT_GT(residuals.size(), 10000u);
  std::nth_element(residuals.begin(), residuals.begin() + residuals.size() / 2, residuals.end());
  const double median_mm = residuals[residuals.size() / 2] * 1000.0;
  std::cout << "LM-O 2/3: median |rendered - measured| = " << median_mm << " mm over " << residuals.size()
            << " pixels\n";
  RecordProperty("median_depth_error_mm", std::to_string(median_mm));
  // Measured 4.79 mm (docs/benchmarks.md); guard 5.0 mm: the render of these fixed poses is
  // deterministic, so the margin is for floating-point order, and a worse rasteriser fails.
  EXPECT_LE(median_mm, 5.0);

  // Per object, alone on the padded canvas.
  const CameraIntrinsics padded = padded_camera(cam, cam.width, cam.height);
  const auto ray_length = [&](int u, int v) { return ray(cam, u, v).norm(); };
  const double delta_m = 0.015;
  Image<float> own;
  std::size_t compared = 0;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    renderer.render_depth(padded, objects[k], own);
    const std::size_t px_count_all = covered(own);
    std::size_t px_count_visib = 0;
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const double d_model = own.at(u + cam.width, v + cam.height) * ray_length(u, v);
        if (d_model <= 0.0) continue;
        const std::uint16_t raw = measured.at(u, v);
        const double d_test = raw * metres_per_unit * ray_length(u, v);
        if (raw == 0 || d_model - d_test <= delta_m) ++px_count_visib;
      }
    }
    const double visib_fract = px_count_all > 0 ? double(px_count_visib) / double(px_count_all) : 0.0;
    const io::GtInfo& bop = info[k];
    std::cout << "  obj " << gt[k].obj_id << ": px_count_all " << px_count_all << " (BOP " << bop.px_count_all
              << "), px_count_visib " << px_count_visib << " (BOP " << bop.px_count_visib << "), visib_fract "
              << visib_fract << " (BOP " << bop.visib_fract << ")\n";
    RecordProperty("visib_fract_obj_" + std::to_string(gt[k].obj_id), std::to_string(visib_fract));
    if (bop.visib_fract > 0.3) {
      // Measured: within 0.0035 of BOP's for every object compared (objects 5 and 8); guard 0.004.
      EXPECT_NEAR(visib_fract, bop.visib_fract, 0.004) << "object " << gt[k].obj_id;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 7u);  // all but the ape (object 1, visib_fract 0.20)
}
