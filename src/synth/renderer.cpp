#include "pose6d/synth/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>

#include "pose6d/core/error.hpp"
#include "pose6d/core/param_check.hpp"
#include "pose6d/core/rotation.hpp"
#include "pose6d/geometry/ray_table.hpp"
#include "pose6d/io/bop.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace pose6d::synth {

namespace {

// Screen positions are fixed point with 8 fractional bits (1/256 pixel). Snapping every vertex to
// this grid once makes the edge functions exact integers, which is what makes the fill rule exact:
// the two triangles beside an edge see the same integers with opposite signs.
constexpr std::int32_t kSubpixel = 256;

// Triangles are clipped to the image plus this margin on each side, in pixels. With kMaxImageSide
// it keeps |coordinate| < 2^15 pixels = 2^23 fixed-point units, so an edge function (a product of two
// coordinate differences) stays below 2^48: int64 holds it exactly. The margin is wide so that
// clipping against it is rare; pixels outside the image are never visited anyway.
constexpr double kGuardBandPx = 8192.0;

struct ScreenVertex {
  std::int32_t x = 0;          // u * kSubpixel
  std::int32_t y = 0;          // v * kSubpixel
  float inverse_depth = 0.0f;  // 1 / z, 1/metres
};

// A vertex in the camera frame, projected when it lies inside all the clip planes.
struct ProjectedVertex {
  ScreenVertex screen;        // meaningful only when outside == 0
  std::uint32_t outside = 0;  // bit j set: outside clip plane j
};

// Clip plane j keeps the points with a x + b y + c z + d >= 0 (camera frame): 0 is the near plane,
// 1 to 4 the guard band (left, right, top, bottom).
using ClipPlanes = std::array<Eigen::Vector4d, 5>;

ClipPlanes make_clip_planes(const CameraIntrinsics& c, double near_m) {
  // u >= -G  <=>  fx x / z + cx >= -G  <=>  fx x + (cx + G) z >= 0 for z > 0, and so on: planes
  // through the camera centre, so clipping against them is exact in the camera frame.
  const double g = kGuardBandPx;
  const double u_max = c.width - 1 + g;
  const double v_max = c.height - 1 + g;
  return {Eigen::Vector4d(0.0, 0.0, 1.0, -near_m), Eigen::Vector4d(c.fx, 0.0, c.cx + g, 0.0),
          Eigen::Vector4d(-c.fx, 0.0, u_max - c.cx, 0.0), Eigen::Vector4d(0.0, c.fy, c.cy + g, 0.0),
          Eigen::Vector4d(0.0, -c.fy, v_max - c.cy, 0.0)};
}

double plane_distance(const Eigen::Vector4d& plane, const Eigen::Vector3d& p) {
  return plane.head<3>().dot(p) + plane.w();
}

// floor(x) for |x| < 2^31, exactly: a conversion and a compare (std::floor is a sequence of a dozen
// instructions on baseline x86-64, which lacks SSE4.1's roundsd).
inline std::int32_t floor_to_int(double x) {
  const auto i = static_cast<std::int32_t>(x);  // rounds towards zero
  return i - (static_cast<double>(i) > x ? 1 : 0);
}

// The projection of pose6d::project, snapped to the fixed-point grid. p must be inside the clip
// planes (z >= near > 0, within the guard band).
ScreenVertex to_screen(const CameraIntrinsics& c, const Eigen::Vector3d& p) {
  const double inverse_z = 1.0 / p.z();
  const double u = c.fx * p.x() * inverse_z + c.cx;
  const double v = c.fy * p.y() * inverse_z + c.cy;
  ScreenVertex s;
  s.x = floor_to_int(u * kSubpixel + 0.5);  // |u| < 2^15 px inside the guard band
  s.y = floor_to_int(v * kSubpixel + 0.5);
  s.inverse_depth = static_cast<float>(inverse_z);
  return s;
}

// floor(x / kSubpixel) and ceil(x / kSubpixel): the last and first pixel centre a fixed-point
// interval can contain. Clipped coordinates are > -2^23 (see kGuardBandPx), so x + 2^24 is positive
// and a shift rounds it down without a branch.
constexpr std::int32_t kShiftBias = 1 << 24;
int floor_px(std::int32_t x) { return ((x + kShiftBias) >> 8) - kShiftBias / kSubpixel; }
int ceil_px(std::int32_t x) { return ((x + kShiftBias + kSubpixel - 1) >> 8) - kShiftBias / kSubpixel; }

// Twice the signed area of (a, b, p): > 0 when p is on the inside of the edge a -> b of a triangle
// with positive area.
std::int64_t edge_function(const ScreenVertex& a, const ScreenVertex& b, std::int64_t px, std::int64_t py) {
  return std::int64_t{b.x - a.x} * (py - a.y) - std::int64_t{b.y - a.y} * (px - a.x);
}

// Where the rasteriser writes.
struct Target {
  int width = 0;
  int height = 0;
  float* inverse_depth = nullptr;     // the z-buffer: 1/z per pixel (larger = nearer), starts at 1/far
  std::uint16_t* instance = nullptr;  // null: depth only
  std::uint32_t* face = nullptr;      // with instance: the face drawn there (for shading)
  std::uint16_t id = 0;               // instance id written for this object
  bool cull_back_faces = false;
};

// The pixel centres a triangle's bounding box contains, within the image.
struct SampleBox {
  int u_min, u_max, v_min, v_max;
  bool empty() const { return (u_min > u_max) | (v_min > v_max); }  // one branch, not two
};

inline std::int32_t min3(std::int32_t a, std::int32_t b, std::int32_t c) { return std::min(std::min(a, b), c); }
inline std::int32_t max3(std::int32_t a, std::int32_t b, std::int32_t c) { return std::max(std::max(a, b), c); }

inline SampleBox sample_box(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, const Target& t) {
  return {std::max(0, ceil_px(min3(a.x, b.x, c.x))), std::min(t.width - 1, floor_px(max3(a.x, b.x, c.x))),
          std::max(0, ceil_px(min3(a.y, b.y, c.y))), std::min(t.height - 1, floor_px(max3(a.y, b.y, c.y)))};
}

inline std::int32_t float_bits(float f) {
  std::int32_t i;
  std::memcpy(&i, &f, sizeof i);
  return i;
}

inline float bits_float(std::int32_t i) {
  float f;
  std::memcpy(&f, &i, sizeof f);
  return f;
}

// Draws one triangle whose corners are inside the clip planes and whose sample box is not empty.
// Most triangles here cover a pixel or two, in no pattern a branch predictor could learn (front and
// back faces of a detailed model, both drawn, half of them missing the one sample in their box), so
// the code has no data-dependent branches: the orientation, the fill rule and the z-test are
// arithmetic, and every sample in the box is written, with its old value where the triangle loses.
template <bool kWithIds>
void rasterise_samples(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, const SampleBox& box,
                       std::uint32_t face, const Target& t) {
  const std::int64_t signed_area = edge_function(a, b, c.x, c.y);
  if (signed_area == 0) return;  // degenerate: no inside
  // With y pointing down the screen, a face that is counter-clockwise seen from its front side
  // (mesh.hpp) has negative area. Back faces are drawn as they come; front faces are turned (b and c
  // swapped) so that the inside of every triangle has positive edge functions.
  const int back = signed_area > 0;
  if (t.cull_back_faces && back) return;
  const std::array<const ScreenVertex*, 3> corners{&a, &b, &c};
  const ScreenVertex& v0 = a;
  const ScreenVertex& v1 = *corners[static_cast<std::size_t>(2 - back)];  // an index, not a branch
  const ScreenVertex& v2 = *corners[static_cast<std::size_t>(1 + back)];
  const std::int64_t area = std::abs(signed_area);  // = back ? signed_area : -signed_area

  // Edge functions at the first pixel centre and their steps per pixel. The top-left fill rule: a
  // sample exactly on an edge (value 0) belongs to this triangle only if the edge is a left edge
  // (going up the screen) or a top edge (horizontal, inside below); on any other edge the bias of -1
  // makes 0 fail the >= 0 test. The neighbour across a shared edge, also turned to positive area,
  // lies on the other side and so traverses the edge the other way round (whatever the winding in
  // the mesh): exactly one of the two takes the sample. The three unbiased edge functions sum to the
  // area everywhere, so the third is the area less the other two, and its steps minus theirs.
  const std::int64_t px = std::int64_t{box.u_min} * kSubpixel;
  const std::int64_t py = std::int64_t{box.v_min} * kSubpixel;
  // from -> to is a top or left edge when to.y < from.y, or to.y == from.y and to.x > from.x: when
  // key(to) < key(from) for key = y 2^32 - x (|x| < 2^24). The bias is 1 on the other edges.
  const auto key = [](const ScreenVertex& p) { return std::int64_t{p.y} * (std::int64_t{1} << 32) - p.x; };
  const std::int64_t key0 = key(v0);
  const std::int64_t key1 = key(v1);
  const std::int64_t key2 = key(v2);
  const std::int64_t f0 = edge_function(v1, v2, px, py);  // weight of v0, unbiased
  const std::int64_t f1 = edge_function(v2, v0, px, py);  // weight of v1
  std::int64_t row0 = f0 - (key2 >= key1);
  std::int64_t row1 = f1 - (key0 >= key2);
  std::int64_t row2 = area - f0 - f1 - (key1 >= key0);  // weight of v2
  const std::int64_t step0_u = -std::int64_t{v2.y - v1.y} * kSubpixel;
  const std::int64_t step1_u = -std::int64_t{v0.y - v2.y} * kSubpixel;
  const std::int64_t step2_u = -step0_u - step1_u;
  const std::int64_t step0_v = std::int64_t{v2.x - v1.x} * kSubpixel;
  const std::int64_t step1_v = std::int64_t{v0.x - v2.x} * kSubpixel;
  const std::int64_t step2_v = -step0_v - step1_v;

  // 1/z is linear in screen space (perspective-correct depth): with the barycentric weights
  // w_i = e_i / area, 1/z = 1/z0 + (1/z1 - 1/z0) w1 + (1/z2 - 1/z0) w2. In double: a triangle cut at
  // the near plane can span 1/z from 1/near_m down to ~0, and float terms that large would cost the
  // far end its precision (it costs nothing more here: the loop is scalar either way). Outside the
  // triangle the formula extrapolates, to values that are computed and thrown away.
  const double inverse_area = 1.0 / static_cast<double>(area);
  const double iz0 = v0.inverse_depth;
  const double k1 = (v1.inverse_depth - iz0) * inverse_area;
  const double k2 = (v2.inverse_depth - iz0) * inverse_area;

  // The z-buffer holds values >= 0 (1/far, or a 1/z that beat it), and non-negative floats order
  // like their bit patterns; an extrapolated iz < 0 has a negative pattern and never wins. So the
  // z-test and the selects are integer operations, which the compiler does not turn into branches.
  const auto width = static_cast<std::size_t>(t.width);
  const int columns = box.u_max - box.u_min + 1;
  const std::int32_t id = t.id;
  const auto face_bits = static_cast<std::int32_t>(face);  // the same 32 bits
  const std::size_t first = static_cast<std::size_t>(box.v_min) * width + static_cast<std::size_t>(box.u_min);
  float* depth_row = t.inverse_depth + first;
  std::uint16_t* instance_row = kWithIds ? t.instance + first : nullptr;
  std::uint32_t* face_row = kWithIds ? t.face + first : nullptr;
  for (int v = box.v_min; v <= box.v_max; ++v) {
    std::int64_t w0 = row0;
    std::int64_t w1 = row1;
    std::int64_t w2 = row2;
    for (int i = 0; i < columns; ++i) {
      const auto iz = static_cast<float>(iz0 + k1 * static_cast<double>(w1) + k2 * static_cast<double>(w2));
      const std::int32_t iz_bits = float_bits(iz);
      const std::int32_t old_bits = float_bits(depth_row[i]);
      const std::int32_t take = -static_cast<std::int32_t>(((w0 | w1 | w2) >= 0) & (iz_bits > old_bits));
      depth_row[i] = bits_float((iz_bits & take) | (old_bits & ~take));
      if constexpr (kWithIds) {
        instance_row[i] = static_cast<std::uint16_t>((id & take) | (instance_row[i] & ~take));
        const auto old_face = static_cast<std::int32_t>(face_row[i]);
        face_row[i] = static_cast<std::uint32_t>((face_bits & take) | (old_face & ~take));
      }
      w0 += step0_u;
      w1 += step1_u;
      w2 += step2_u;
    }
    row0 += step0_v;
    row1 += step1_v;
    row2 += step2_v;
    depth_row += width;
    if constexpr (kWithIds) {
      instance_row += width;
      face_row += width;
    }
  }
}

void rasterise(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c, const SampleBox& box,
               std::uint32_t face, const Target& t) {
  if (t.instance != nullptr) {
    rasterise_samples<true>(a, b, c, box, face, t);
  } else {
    rasterise_samples<false>(a, b, c, box, face, t);
  }
}

// A triangle with corners outside some of the clip planes (`crossed`, the union of its corners'
// outside bits): Sutherland-Hodgman in the camera frame, then a fan of triangles.
void draw_clipped(const std::array<Eigen::Vector3d, 3>& corners, std::uint32_t crossed, std::uint32_t face,
                  const ClipPlanes& planes, const CameraIntrinsics& camera, const Target& t) {
  // Each plane adds at most one corner to a convex polygon: 3 + 5.
  std::array<Eigen::Vector3d, 8> polygon{corners[0], corners[1], corners[2]};
  std::array<Eigen::Vector3d, 8> clipped;
  std::size_t n = 3;
  for (std::size_t j = 0; j < planes.size(); ++j) {
    if ((crossed & (1u << j)) == 0) continue;
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d& p = polygon[i];
      const Eigen::Vector3d& q = polygon[(i + 1) % n];
      const double dp = plane_distance(planes[j], p);
      const double dq = plane_distance(planes[j], q);
      if (dp >= 0.0) clipped[m++] = p;
      if ((dp >= 0.0) != (dq >= 0.0)) {
        // Always interpolated from the inside corner, so that the neighbour sharing this edge (which
        // walks it the other way) computes the very same point and no crack opens between them.
        const Eigen::Vector3d& in = dp >= 0.0 ? p : q;
        const Eigen::Vector3d& out = dp >= 0.0 ? q : p;
        const double d_in = dp >= 0.0 ? dp : dq;
        const double d_out = dp >= 0.0 ? dq : dp;
        clipped[m++] = in + (d_in / (d_in - d_out)) * (out - in);
      }
    }
    std::swap(polygon, clipped);
    n = m;
    if (n < 3) return;
  }
  std::array<ScreenVertex, 8> screen;
  for (std::size_t i = 0; i < n; ++i) screen[i] = to_screen(camera, polygon[i]);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const SampleBox box = sample_box(screen[0], screen[i], screen[i + 1], t);
    if (!box.empty()) rasterise(screen[0], screen[i], screen[i + 1], box, face, t);
  }
}

// A hint that *p will be read soon (no effect on results; nothing where the compiler has no hint).
// A macro, not a function: GCC finds a function that only prefetches free of side effects and
// deletes the calls.
#if defined(__GNUC__) || defined(__clang__)
#define POSE6D_PREFETCH(p) __builtin_prefetch(p)
#else
#define POSE6D_PREFETCH(p) static_cast<void>(p)
#endif

// How many faces ahead draw() asks for the corners it will need.
constexpr std::size_t kPrefetchFaces = 16;

[[noreturn]] void fail(const std::string& what) { throw InvalidArgument("Renderer: " + what); }

// Gives the image this shape, reallocating only when it changes; the content is left to the caller.
template <typename T>
void reshape(Image<T>& image, int width, int height, int channels = 1) {
  if (image.width != width || image.height != height || image.channels != channels) {
    image = Image<T>(width, height, channels);
  }
}

// The z-buffer's start value: a sample is drawn only where its 1/z is larger, i.e. nearer than far.
float inverse_far(const RenderParams& params) {
  return std::isinf(params.far_m) ? 0.0f : static_cast<float>(1.0 / params.far_m);
}

// 1/z buffer -> depth in metres, 0 where nothing was drawn.
// The buffer holds 1/far or 1/z > 1/far, all >= 0, and non-negative floats order like their bit
// patterns: the selects are on integers, which lets the compiler vectorise the loop (it will not
// if-convert float compares, which may trap), and the division never sees a zero.
void inverse_to_depth(std::vector<float>& buffer, float iz_far) {
  float* const values = buffer.data();
  const std::size_t n = buffer.size();
  std::int32_t far_bits;
  std::memcpy(&far_bits, &iz_far, sizeof far_bits);
  constexpr std::int32_t kOneBits = 0x3f800000;  // 1.0f
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t bits;
    std::memcpy(&bits, values + i, sizeof bits);
    const std::int32_t drawn = -static_cast<std::int32_t>(bits > far_bits);  // all ones where drawn
    const std::int32_t denominator_bits = (bits & drawn) | (kOneBits & ~drawn);
    float denominator;
    std::memcpy(&denominator, &denominator_bits, sizeof denominator);
    const float inverse = 1.0f / denominator;
    std::int32_t depth_bits;
    std::memcpy(&depth_bits, &inverse, sizeof depth_bits);
    depth_bits &= drawn;  // 0.0f where nothing was drawn
    std::memcpy(values + i, &depth_bits, sizeof depth_bits);
  }
}

Eigen::Vector3f rgb_vector(const Rgb& c) {
  return {static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2])};
}

}  // namespace

struct Renderer::Scratch {
  ClipPlanes clip_planes;
  // Per object, reused across frames: its vertices in the camera frame and projected.
  std::vector<std::vector<Eigen::Vector3d>> camera_vertices;
  std::vector<std::vector<ProjectedVertex>> projected;
  std::vector<char> near_cut;  // per object: some vertex is nearer than near_m (RenderObject::closed)
  std::vector<std::uint32_t> face_ids;  // per pixel: the face that won the z-test

  // The ray (x[u], y[v], 1) through each pixel and its inverse length, kept while the camera stays
  // the same: shading needs them at every pixel, and a square root per pixel would cost more than
  // the shading itself.
  struct Rays {
    CameraIntrinsics camera;
    geometry::RayTable table;  // x[u] = table.x_per_z[u], y[v] = table.y_per_z[v]
    std::vector<float> inverse_length;

    void update(const CameraIntrinsics& c) {
      if (!inverse_length.empty() && c.fx == camera.fx && c.fy == camera.fy && c.cx == camera.cx && c.cy == camera.cy &&
          c.width == camera.width && c.height == camera.height) {
        return;
      }
      camera = c;
      geometry::fill_ray_table(c, c.width, c.height, table);
      inverse_length.resize(static_cast<std::size_t>(c.width) * c.height);
      std::size_t i = 0;
      for (const float ry : table.y_per_z) {
        for (const float rx : table.x_per_z) inverse_length[i++] = 1.0f / std::sqrt(rx * rx + ry * ry + 1.0f);
      }
    }
  } rays;

  // Checks the camera and sets up the clip planes.
  void set_camera(const CameraIntrinsics& camera, const RenderParams& params) {
    camera.validate();
    if (camera.width <= 0 || camera.height <= 0 || camera.width > kMaxImageSide || camera.height > kMaxImageSide) {
      fail("camera size must be 1.." + std::to_string(kMaxImageSide) + " pixels a side, got " +
           std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
    clip_planes = make_clip_planes(camera, params.near_m);
  }

  // Checks object `slot` and moves its vertices into the camera frame and onto the screen.
  void prepare(std::size_t slot, const RenderObject& object, const CameraIntrinsics& camera) {
    const auto name = [slot] { return "object " + std::to_string(slot) + ": "; };
    if (object.mesh == nullptr) fail(name() + "mesh is null");
    const TriangleMesh& mesh = *object.mesh;
    const std::size_t n = mesh.vertices.size();
    if (mesh.has_colors() && mesh.colors.size() != n) {
      fail(name() + "mesh has " + std::to_string(mesh.colors.size()) + " colours for " + std::to_string(n) +
           " vertices");
    }
    std::uint32_t max0 = 0, max1 = 0, max2 = 0;  // one per corner: the loop vectorises
    for (const auto& f : mesh.faces) {
      max0 = std::max(max0, f[0]);
      max1 = std::max(max1, f[1]);
      max2 = std::max(max2, f[2]);
    }
    const std::uint32_t max_index = std::max(std::max(max0, max1), max2);
    if (!mesh.faces.empty() && max_index >= n) {
      for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
        for (const std::uint32_t index : mesh.faces[f]) {
          if (index >= n) {
            fail(name() + "face " + std::to_string(f) + " has vertex index " + std::to_string(index) +
                 " but the mesh has " + std::to_string(n) + " vertices");
          }
        }
      }
    }
    const Eigen::Matrix3d R = object.T_cam_obj.linear();
    const Eigen::Vector3d t = object.T_cam_obj.translation();
    if (!R.allFinite() || !is_rotation(R, io::kBopRotationTolerance)) {
      fail(name() + "T_cam_obj's linear part is not a rotation (orthonormal within " +
           std::to_string(io::kBopRotationTolerance) + ", det +1)");
    }
    if (!t.allFinite()) fail(name() + "T_cam_obj's translation is not finite");

    if (camera_vertices.size() <= slot) {
      camera_vertices.resize(slot + 1);
      projected.resize(slot + 1);
      near_cut.resize(slot + 1);
    }
    std::vector<Eigen::Vector3d>& cam = camera_vertices[slot];
    std::vector<ProjectedVertex>& proj = projected[slot];
    cam.resize(n);
    proj.resize(n);
    // Which clip planes a vertex is outside of (bit j: plane_distance(clip_planes[j], p) < 0), with
    // only the two non-zero coefficients each plane has: the general dot product's other terms are
    // exact zeros, so the signs, and the bits, are the same.
    const double near_w = clip_planes[0].w();
    const double left_x = clip_planes[1].x(), left_z = clip_planes[1].z();
    const double right_x = clip_planes[2].x(), right_z = clip_planes[2].z();
    const double top_y = clip_planes[3].y(), top_z = clip_planes[3].z();
    const double bottom_y = clip_planes[4].y(), bottom_z = clip_planes[4].z();
    std::uint32_t any_outside = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f& q = mesh.vertices[i];
      // Three floats cannot overflow a double: the sum is finite exactly when all three are.
      if (!std::isfinite(static_cast<double>(q.x()) + static_cast<double>(q.y()) + static_cast<double>(q.z()))) {
        fail(name() + "vertex " + std::to_string(i) + " is not finite");
      }
      const Eigen::Vector3d p = R * q.cast<double>() + t;
      cam[i] = p;
      const std::uint32_t outside = static_cast<std::uint32_t>(p.z() + near_w < 0.0) |
                                    static_cast<std::uint32_t>(left_x * p.x() + left_z * p.z() < 0.0) << 1 |
                                    static_cast<std::uint32_t>(right_x * p.x() + right_z * p.z() < 0.0) << 2 |
                                    static_cast<std::uint32_t>(top_y * p.y() + top_z * p.z() < 0.0) << 3 |
                                    static_cast<std::uint32_t>(bottom_y * p.y() + bottom_z * p.z() < 0.0) << 4;
      proj[i].outside = outside;
      any_outside |= outside;
      if (outside == 0) proj[i].screen = to_screen(camera, p);
    }
    near_cut[slot] = (any_outside & 1u) != 0;
  }

  // Whether object `slot` (after prepare) may skip its back faces.
  bool cull(std::size_t slot, const RenderObject& object, const RenderParams& params) const {
    return params.cull_back_faces || (object.closed && !near_cut[slot]);
  }

  void draw(std::size_t slot, const TriangleMesh& mesh, const CameraIntrinsics& camera, const Target& target) const {
    const std::vector<Eigen::Vector3d>& cam = camera_vertices[slot];
    const ProjectedVertex* proj = projected[slot].data();
    const std::size_t faces = mesh.faces.size();
    for (std::size_t f = 0; f < faces; ++f) {
      if (f + kPrefetchFaces < faces) {
        // The corners of a face a little ahead: the projected vertices of an LM-O object (~1 MB
        // together) do not stay in the L2 cache, and this loop waits on them otherwise.
        const auto& ahead = mesh.faces[f + kPrefetchFaces];
        POSE6D_PREFETCH(proj + ahead[0]);
        POSE6D_PREFETCH(proj + ahead[1]);
        POSE6D_PREFETCH(proj + ahead[2]);
      }
      const auto& idx = mesh.faces[f];
      const ProjectedVertex& a = proj[idx[0]];
      const ProjectedVertex& b = proj[idx[1]];
      const ProjectedVertex& c = proj[idx[2]];
      const std::uint32_t crossed = a.outside | b.outside | c.outside;
      const auto face = static_cast<std::uint32_t>(f);
      if (crossed == 0) {
        // Most faces of a detailed model are smaller than a pixel and contain no pixel centre: this
        // test, inline, is all they cost.
        const SampleBox box = sample_box(a.screen, b.screen, c.screen, target);
        if (!box.empty()) rasterise(a.screen, b.screen, c.screen, box, face, target);
      } else if ((a.outside & b.outside & c.outside) == 0) {  // else wholly outside one plane
        draw_clipped({cam[idx[0]], cam[idx[1]], cam[idx[2]]}, crossed, face, clip_planes, camera, target);
      }
    }
  }

  // What shading needs of one object, looked up once per frame rather than once per pixel.
  struct ObjectShading {
    const Eigen::Vector3d* vertices = nullptr;  // camera frame
    const std::array<std::uint32_t, 3>* faces = nullptr;
    const Rgb* vertex_colors = nullptr;  // null: flat
    Eigen::Vector3f flat_color = Eigen::Vector3f::Zero();
  };
  std::vector<ObjectShading> shading;
  std::array<std::vector<int>, 2> object_columns;  // prefetch_rows(): where a row's object pixels are

  // Fills `shading` for the objects prepare() has moved into the camera frame.
  void set_up_shading(const std::vector<RenderObject>& objects) {
    shading.resize(objects.size());
    for (std::size_t k = 0; k < objects.size(); ++k) {
      const RenderObject& o = objects[k];
      ObjectShading& s = shading[k];
      s.vertices = camera_vertices[k].data();
      s.faces = o.mesh->faces.data();
      const bool flat = o.color || !o.mesh->has_colors();
      s.vertex_colors = flat ? nullptr : o.mesh->colors.data();
      s.flat_color = flat ? rgb_vector(o.color ? *o.color : RenderObject::kDefaultColor) : Eigen::Vector3f::Zero();
    }
  }

  // An object pixel reads its face's corner indices, then the corners' camera-frame positions and
  // colours: two dependent loads from a few MB of mesh data, which wait for memory more than the
  // arithmetic takes. So before a pass works on row v, this asks for row v + 1's face records (and
  // notes where its object pixels are) and for row v's corners (whose face records were asked for a
  // row earlier): the loads are under way together. v = -1 starts a pass (row 0's face records).
  // Needs set_up_shading(). (Not a function that only prefetches: GCC deletes calls to those.)
  void prefetch_rows(const LabelImage& instance, int v) {
    const int w = instance.width;
    const int h = instance.height;
    const std::uint16_t* const all_ids = instance.data.data();
    const std::uint32_t* const all_faces = face_ids.data();
    if (v + 1 < h) {
      const std::size_t next = static_cast<std::size_t>(v + 1) * w;
      std::vector<int>& columns = object_columns[static_cast<std::size_t>(v + 1) & 1u];
      columns.clear();
      for (int u = 0; u < w; u += 4) {
        const int end = std::min(u + 4, w);
        if (end - u == 4) {  // four plane or four background pixels are skipped at once
          std::uint64_t four_ids;
          std::memcpy(&four_ids, all_ids + next + u, sizeof four_ids);
          if (four_ids == 0 || four_ids == ~std::uint64_t{0}) continue;
        }
        for (int k = u; k < end; ++k) {
          const unsigned object = all_ids[next + k] - 1u;  // plane and background: >= kPlaneInstanceId - 1
          if (object < kPlaneInstanceId - 1u) {
            POSE6D_PREFETCH(shading[object].faces + all_faces[next + k]);
            columns.push_back(k);
          }
        }
      }
    }
    if (v < 0) return;
    const std::size_t row = static_cast<std::size_t>(v) * w;
    for (const int u : object_columns[static_cast<std::size_t>(v) & 1u]) {
      const ObjectShading& o = shading[all_ids[row + u] - 1u];
      const auto& face = o.faces[all_faces[row + u]];
      POSE6D_PREFETCH(o.vertices + face[0]);
      POSE6D_PREFETCH(o.vertices + face[1]);
      POSE6D_PREFETCH(o.vertices + face[2]);
      if (o.vertex_colors != nullptr) POSE6D_PREFETCH(o.vertex_colors + face[0]);
    }
  }

  // Colours the pixels that render() drew, once each, from the face ids the z-test left behind
  // (deferred shading: hidden fragments cost nothing here).
  void shade(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects,
             const std::optional<SupportPlane>& plane, double ambient, RenderedFrame& frame) {
    const int w = camera.width;
    const int h = camera.height;
    reshape(frame.color, w, h, 3);
    rays.update(camera);
    set_up_shading(objects);
    Eigen::Vector3f plane_normal = Eigen::Vector3f::Zero();
    Eigen::Vector3f plane_color = Eigen::Vector3f::Zero();
    if (plane) {
      plane_normal = plane->normal.normalized().cast<float>();
      plane_color = rgb_vector(plane->color);
    }
    const float ambient_f = static_cast<float>(ambient);
    const float diffuse = static_cast<float>(1.0 - ambient);
    const float* ray_x = rays.table.x_per_z.data();

    prefetch_rows(frame.instance, -1);
    for (int v = 0; v < h; ++v) {
      prefetch_rows(frame.instance, v);
      const std::size_t row = static_cast<std::size_t>(v) * w;
      const float ry = rays.table.y_per_z[static_cast<std::size_t>(v)];
      const std::uint16_t* ids = frame.instance.data.data() + row;
      const std::uint32_t* faces = face_ids.data() + row;
      const float* inverse_length = rays.inverse_length.data() + row;
      std::uint8_t* out = frame.color.data.data() + 3 * row;
      // The plane's n . r without its x term, summed in the order n.x x + n.y y + n.z.
      const float plane_y = plane_normal.y() * ry;
      const auto shade_pixel = [&](int u) {
        std::uint8_t* rgb = out + 3 * u;
        const std::uint16_t id = ids[u];
        if (id == 0) {
          rgb[0] = rgb[1] = rgb[2] = 0;
          return;
        }
        // Lambert with the light at the camera centre: the light arrives along the ray, so the
        // cosine is that between the surface normal and the ray, whatever the depth.
        float cosine;  // |cos| without the ray's 1/|r|
        Eigen::Vector3f color;
        if (id == kPlaneInstanceId) {
          cosine = std::abs(plane_normal.x() * ray_x[u] + plane_y + plane_normal.z());
          color = plane_color;
        } else {
          cosine = surface(shading[id - 1u], faces[u], ray_x[u], ry, color);
        }
        const float gain = ambient_f + diffuse * (cosine * inverse_length[u]);
        for (int ch = 0; ch < 3; ++ch) rgb[ch] = static_cast<std::uint8_t>(std::min(255.0f, color[ch] * gain + 0.5f));
      };
      int u = 0;
#if defined(__SSE2__)
      // The plane fills most of a tabletop frame: four plane pixels at a time, with the very
      // operations of shade_pixel in the same order (so the same bytes); packus saturates at 255
      // where shade_pixel takes the minimum first, which gives the same byte for values >= 0.
      const __m128 nx4 = _mm_set1_ps(plane_normal.x());
      const __m128 plane_y4 = _mm_set1_ps(plane_y);
      const __m128 nz4 = _mm_set1_ps(plane_normal.z());
      const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
      const __m128 ambient4 = _mm_set1_ps(ambient_f);
      const __m128 diffuse4 = _mm_set1_ps(diffuse);
      const __m128 half = _mm_set1_ps(0.5f);
      // Channels of four interleaved RGB pixels, r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3.
      const __m128 rgbr = _mm_setr_ps(plane_color[0], plane_color[1], plane_color[2], plane_color[0]);
      const __m128 gbrg = _mm_setr_ps(plane_color[1], plane_color[2], plane_color[0], plane_color[1]);
      const __m128 brgb = _mm_setr_ps(plane_color[2], plane_color[0], plane_color[1], plane_color[2]);
      for (; u + 4 <= w; u += 4) {
        std::uint64_t four_ids;
        std::memcpy(&four_ids, ids + u, sizeof four_ids);
        if (four_ids == 0) {  // background
          std::memset(out + 3 * u, 0, 12);
          continue;
        }
        if (four_ids != ~std::uint64_t{0}) {  // not all plane (kPlaneInstanceId is 0xffff)
          for (int k = 0; k < 4; ++k) shade_pixel(u + k);
          continue;
        }
        const __m128 dot = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx4, _mm_loadu_ps(ray_x + u)), plane_y4), nz4);
        const __m128 cosine = _mm_and_ps(dot, abs_mask);
        const __m128 gain = _mm_add_ps(ambient4, _mm_mul_ps(diffuse4, _mm_mul_ps(cosine, _mm_loadu_ps(inverse_length + u))));
        const __m128 g0 = _mm_shuffle_ps(gain, gain, _MM_SHUFFLE(1, 0, 0, 0));
        const __m128 g1 = _mm_shuffle_ps(gain, gain, _MM_SHUFFLE(2, 2, 1, 1));
        const __m128 g2 = _mm_shuffle_ps(gain, gain, _MM_SHUFFLE(3, 3, 3, 2));
        const __m128i q0 = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(rgbr, g0), half));
        const __m128i q1 = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(gbrg, g1), half));
        const __m128i q2 = _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(brgb, g2), half));
        const __m128i bytes = _mm_packus_epi16(_mm_packs_epi32(q0, q1), _mm_packs_epi32(q2, q2));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out + 3 * u), bytes);
        const auto last = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_srli_si128(bytes, 8)));
        std::memcpy(out + 3 * u + 8, &last, sizeof last);
      }
#endif
      for (; u < w; ++u) shade_pixel(u);
    }
  }

  // RenderedFrame::normal for the pixels render() drew: each face's geometric normal, the plane's,
  // turned towards the camera (n . r <= 0). The plane's side is the same at every pixel: on it
  // n . r = n . p / z = -offset / z.
  void compute_normals(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects,
                       const std::optional<SupportPlane>& plane, RenderedFrame& frame) {
    const int w = camera.width;
    const int h = camera.height;
    reshape(frame.normal, w, h, 3);
    rays.update(camera);
    set_up_shading(objects);
    Eigen::Vector3f plane_normal = Eigen::Vector3f::Zero();
    if (plane) {
      const Eigen::Vector3d n = plane->normal.normalized();
      plane_normal = (plane->offset_m < 0.0 ? -n : n).cast<float>();
    }
    prefetch_rows(frame.instance, -1);
    for (int v = 0; v < h; ++v) {
      prefetch_rows(frame.instance, v);
      const std::size_t row = static_cast<std::size_t>(v) * w;
      const std::uint16_t* ids = frame.instance.data.data() + row;
      const std::uint32_t* faces = face_ids.data() + row;
      float* out = frame.normal.data.data() + 3 * row;
      const double ry = rays.table.y_per_z[static_cast<std::size_t>(v)];
      for (int u = 0; u < w; ++u, out += 3) {
        const std::uint16_t id = ids[u];
        if (id == kPlaneInstanceId || id == 0) {
          const Eigen::Vector3f n = id == 0 ? Eigen::Vector3f::Zero() : plane_normal;
          out[0] = n.x();
          out[1] = n.y();
          out[2] = n.z();
          continue;
        }
        const ObjectShading& o = shading[id - 1u];
        const auto& face = o.faces[faces[u]];
        const Eigen::Vector3d& p0 = o.vertices[face[0]];
        const Eigen::Vector3d n = (o.vertices[face[1]] - p0).cross(o.vertices[face[2]] - p0);
        const double length = n.norm();
        const double n_dot_r = n.x() * rays.table.x_per_z[static_cast<std::size_t>(u)] + n.y() * ry + n.z();
        // Unit length, towards the camera; a degenerate face has none.
        const double scale = length > 0.0 ? (n_dot_r > 0.0 ? -1.0 : 1.0) / length : 0.0;
        for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<float>(n[ch] * scale);
      }
    }
  }

  // The unshaded colour of an object's face where the ray r = (rx, ry, 1) through a pixel meets it,
  // and |n . r| / |n| for its normal n. No depth is needed: for p on the face's plane, the
  // barycentric weight of corner 1 is det(p0, p, p2) / det(p0, p1, p2), which is linear in p, so at
  // p = t r it is det(r, e2, p0) / (n . r) (the t cancels), with e1 = p1 - p0, e2 = p2 - p0,
  // n = e1 x e2; corner 2's is det(r, p0, e1) / (n . r). These are the 3D point's weights
  // (perspective-correct). In double, with edges rather than corners in the products: the corners are
  // ~1 m from the camera, the faces ~1 mm across.
  static float surface(const ObjectShading& o, std::uint32_t face_id, double rx, double ry, Eigen::Vector3f& color) {
    const auto& face = o.faces[face_id];
    const Eigen::Vector3d& p0 = o.vertices[face[0]];
    const Eigen::Vector3d& p1 = o.vertices[face[1]];
    const Eigen::Vector3d& p2 = o.vertices[face[2]];
    const double e1x = p1.x() - p0.x(), e1y = p1.y() - p0.y(), e1z = p1.z() - p0.z();
    const double e2x = p2.x() - p0.x(), e2y = p2.y() - p0.y(), e2z = p2.z() - p0.z();
    const double nx = e1y * e2z - e1z * e2y;
    const double ny = e1z * e2x - e1x * e2z;
    const double nz = e1x * e2y - e1y * e2x;
    const double n_dot_r = nx * rx + ny * ry + nz;
    const double nn = nx * nx + ny * ny + nz * nz;
    const float cosine = nn > 0.0 ? static_cast<float>(std::abs(n_dot_r) / std::sqrt(nn)) : 0.0f;
    if (o.vertex_colors == nullptr) {
      color = o.flat_color;
      return cosine;
    }
    double b1 = 1.0 / 3.0;
    double b2 = 1.0 / 3.0;
    if (n_dot_r != 0.0) {  // else seen edge-on (or degenerate): any mix will do
      // m = p0 x r; det(r, e2, p0) = e2 . m and det(r, p0, e1) = -e1 . m.
      const double mx = p0.y() - p0.z() * ry;
      const double my = p0.z() * rx - p0.x();
      const double mz = p0.x() * ry - p0.y() * rx;
      const double inverse = 1.0 / n_dot_r;
      b1 = (e2x * mx + e2y * my + e2z * mz) * inverse;
      b2 = -(e1x * mx + e1y * my + e1z * mz) * inverse;
    }
    double b0 = 1.0 - b1 - b2;
    if (!(b0 >= 0.0 && b1 >= 0.0 && b2 >= 0.0)) {
      // The 1/256-px snap can leave a pixel centre a hair outside its face: clamp to the face.
      b0 = std::max(0.0, b0);
      b1 = std::max(0.0, b1);
      b2 = std::max(0.0, b2);
      const double sum = b0 + b1 + b2;
      if (sum > 0.0 && std::isfinite(sum)) {
        b0 /= sum;
        b1 /= sum;
        b2 /= sum;
      } else {
        b0 = b1 = b2 = 1.0 / 3.0;
      }
    }
    const Rgb& c0 = o.vertex_colors[face[0]];
    const Rgb& c1 = o.vertex_colors[face[1]];
    const Rgb& c2 = o.vertex_colors[face[2]];
    const auto w0 = static_cast<float>(b0);
    const auto w1 = static_cast<float>(b1);
    const auto w2 = static_cast<float>(b2);
    for (int ch = 0; ch < 3; ++ch) {
      color[ch] = static_cast<float>(c0[ch]) * w0 + static_cast<float>(c1[ch]) * w1 + static_cast<float>(c2[ch]) * w2;
    }
    return cosine;
  }
};

void RenderParams::validate() const {
  require_param(std::isfinite(near_m) && near_m > 0.0, "RenderParams.near_m", "finite and > 0", near_m);
  if (!(far_m > near_m)) throw_bad_param("RenderParams.far_m", "> near_m = " + param_value_text(near_m), param_value_text(far_m));
  require_param(ambient >= 0.0 && ambient <= 1.0, "RenderParams.ambient", "in [0, 1]", ambient);
}

Renderer::Renderer(const RenderParams& params) : params_(params), scratch_(std::make_unique<Scratch>()) {
  params_.validate();
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

void Renderer::render(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects,
                      const std::optional<SupportPlane>& plane, RenderedFrame& frame) {
  // Every check first, so that bad input leaves the frame as it was.
  Scratch& s = *scratch_;
  s.set_camera(camera, params_);
  if (objects.size() >= kPlaneInstanceId) {
    fail("at most " + std::to_string(kPlaneInstanceId - 1) + " objects, got " + std::to_string(objects.size()));
  }
  for (std::size_t k = 0; k < objects.size(); ++k) s.prepare(k, objects[k], camera);
  if (plane) {
    if (!plane->normal.allFinite() || plane->normal.squaredNorm() == 0.0) {
      fail("plane normal must be finite and non-zero");
    }
    if (!std::isfinite(plane->offset_m)) fail("plane offset_m must be finite");
  }

  const int w = camera.width;
  const int h = camera.height;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const float iz_far = inverse_far(params_);
  reshape(frame.depth, w, h);
  reshape(frame.instance, w, h);
  s.face_ids.resize(pixels);

  // The z-buffer starts out holding the plane where it is in view, else 1/far (nothing). The plane's
  // 1/z = -(n . r) / offset is linear in (u, v) for the ray r = (x/z, y/z, 1). A plane through the
  // camera centre (offset 0) is seen edge-on and covers nothing.
  if (plane && plane->offset_m != 0.0) {
    const float iz_near = static_cast<float>(1.0 / params_.near_m);
    const Eigen::Vector3d n = plane->normal;
    const double a = -n.x() / (camera.fx * plane->offset_m);
    const double b = -n.y() / (camera.fy * plane->offset_m);
    const double c = -(n.z() - n.x() * camera.cx / camera.fx - n.y() * camera.cy / camera.fy) / plane->offset_m;
    for (int v = 0; v < h; ++v) {
      float* depth_row = frame.depth.data.data() + static_cast<std::size_t>(v) * w;
      std::uint16_t* id_row = frame.instance.data.data() + static_cast<std::size_t>(v) * w;
      const double row = b * v + c;
      // Two simple loops rather than one with two element sizes, so that both vectorise.
      for (int u = 0; u < w; ++u) {
        const float iz = static_cast<float>(row + a * u);
        depth_row[u] = iz > iz_far && iz <= iz_near ? iz : iz_far;
      }
      for (int u = 0; u < w; ++u) id_row[u] = depth_row[u] > iz_far ? kPlaneInstanceId : 0;
    }
  } else {
    std::fill(frame.depth.data.begin(), frame.depth.data.end(), iz_far);
    std::fill(frame.instance.data.begin(), frame.instance.data.end(), std::uint16_t{0});
  }

  Target target;
  target.width = w;
  target.height = h;
  target.inverse_depth = frame.depth.data.data();
  target.instance = frame.instance.data.data();
  target.face = s.face_ids.data();
  for (std::size_t k = 0; k < objects.size(); ++k) {
    target.id = static_cast<std::uint16_t>(k + 1);
    target.cull_back_faces = s.cull(k, objects[k], params_);
    s.draw(k, *objects[k].mesh, camera, target);
  }
  inverse_to_depth(frame.depth.data, iz_far);
  if (params_.shade) s.shade(camera, objects, plane, params_.ambient, frame);
  if (params_.normals) s.compute_normals(camera, objects, plane, frame);
}

void Renderer::render_depth(const CameraIntrinsics& camera, const RenderObject& object, Image<float>& depth) {
  Scratch& s = *scratch_;
  s.set_camera(camera, params_);
  s.prepare(0, object, camera);
  const float iz_far = inverse_far(params_);
  reshape(depth, camera.width, camera.height);
  std::fill(depth.data.begin(), depth.data.end(), iz_far);
  Target target;
  target.width = camera.width;
  target.height = camera.height;
  target.inverse_depth = depth.data.data();
  target.cull_back_faces = s.cull(0, object, params_);
  s.draw(0, *object.mesh, camera, target);
  inverse_to_depth(depth.data, iz_far);
}

CameraIntrinsics padded_camera(const CameraIntrinsics& camera, int margin_x, int margin_y) {
  if (margin_x < 0 || margin_y < 0) {
    throw InvalidArgument("padded_camera: margins must be >= 0, got " + std::to_string(margin_x) + ", " +
                          std::to_string(margin_y));
  }
  CameraIntrinsics padded = camera;
  padded.width = camera.width + 2 * margin_x;
  padded.height = camera.height + 2 * margin_y;
  padded.cx = camera.cx + margin_x;
  padded.cy = camera.cy + margin_y;
  return padded;
}

}  // namespace pose6d::synth
