#pragma once
// Our own CPU rasteriser: triangle meshes at poses T_cam_obj seen through a pinhole camera, into a
// depth image, an instance image and a simply shaded colour image. No GPU, no display, no OpenCV.
//
// Conventions (DESIGN.md): metres, OpenCV camera frame (x right, y down, z forward), T_cam_obj maps
// model points into the camera frame. A point p projects to u = fx p.x / p.z + cx,
// v = fy p.y / p.z + cy (pose6d::project); pixel (u, v) covers [u - 0.5, u + 0.5) x [v - 0.5, v + 0.5)
// and is sampled once, at its centre, the integer point (u, v).
//
// How it draws, and the rules a caller can rely on:
// - Depth is z along the optical axis (not the length of the ray), interpolated perspective-correctly
//   (1/z is linear in screen space), and the nearest surface wins (z-buffer).
// - Vertices are snapped to 1/256 pixel and coverage is decided with exact integer edge functions
//   and the top-left fill rule: a sample exactly on an edge belongs to the triangle whose top or left
//   edge it is. Triangles sharing an edge therefore cover every sample along it exactly once.
// - Both sides of a triangle are drawn unless RenderParams::cull_back_faces: BOP models are not
//   always closed, so a back face can be the only surface there is. An object marked
//   RenderObject::closed (is_closed_outward) has its back faces skipped whenever no part of it is
//   nearer than near_m: the camera is then outside it and every back face lies behind a front face,
//   so the image is the same (up to which of two faces meeting at a silhouette takes a sample there)
//   for half the rasterising.
// - Triangles are clipped exactly against the near plane z = near_m (the new vertices lie on the
//   plane), and against a guard band far outside the image so that the integer arithmetic cannot
//   overflow. Nothing nearer than near_m or farther than far_m is drawn.
// - Colour: per-vertex colours interpolated perspective-correctly (or a flat colour per object),
//   times Lambert shading with the light at the camera centre: ambient + (1 - ambient) |cos a|, a
//   the angle between the surface normal and the ray to the camera (both sides lit alike); each
//   channel is round(colour x gain), at most 255. Shading is deferred: the z-test keeps the face
//   nearest at each pixel and only that face is shaded, once, at the point where the pixel's ray
//   meets it (barycentric weights of that 3D point, clamped to the face). A hidden surface never
//   contributes to a pixel's colour.
// - Normals (RenderParams::normals): the unit normal of the surface each pixel sees, in the camera
//   frame, turned towards the camera (n . r <= 0 for the pixel's ray r): a face's geometric normal
//   (flat per face, not interpolated), the plane's normal.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/mesh.hpp"

namespace pose6d::synth {

using Rgb = std::array<std::uint8_t, 3>;

// Instance-image value of the support plane (objects are 1 .. 65534).
inline constexpr std::uint16_t kPlaneInstanceId = 65535;

struct RenderObject {
  const TriangleMesh* mesh = nullptr;  // not owned; metres in the model frame
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  // Flat colour for the whole object; unset = the mesh's vertex colours, or kDefaultColor without.
  std::optional<Rgb> color;
  // The mesh is closed with its fronts outwards (is_closed_outward(*mesh)): its back faces may be
  // skipped. The caller computes it once per mesh; wrongly set, the object shows holes.
  bool closed = false;
  static constexpr Rgb kDefaultColor{180, 180, 180};
};

// An infinite plane in the camera frame, {p : normal . p + offset_m = 0}: a floor or a table top,
// in the z-buffer like any other surface, where it lies in front of the camera (z >= near_m). Its
// pixels get the instance id kPlaneInstanceId. normal need not be unit length; its sign is free.
struct SupportPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // default: a floor 1 m below the camera
  double offset_m = -1.0;
  Rgb color{120, 120, 120};
};

struct RenderParams {
  double near_m = 0.01;  // near clipping plane, metres (> 0)
  double far_m = std::numeric_limits<double>::infinity();  // farther surfaces are not drawn, metres
  bool cull_back_faces = false;  // true: skip faces whose counter-clockwise side faces away
  bool shade = true;             // false: leave RenderedFrame::color untouched (depth and ids only)
  double ambient = 0.3;          // share of the light that does not depend on the angle, in [0, 1]
  bool normals = false;          // true: fill RenderedFrame::normal (render() only, not render_depth)

  // Throws InvalidArgument naming the field: near_m finite and > 0, far_m > near_m (may be
  // infinite), ambient in [0, 1].
  void validate() const;
};

struct RenderedFrame {
  Image<float> depth;   // z in metres, 0 = nothing drawn
  LabelImage instance;  // 0 = background, k + 1 = objects[k], kPlaneInstanceId = the plane
  ColorImage color;     // RGB, black background; only written when RenderParams::shade
  // Unit surface normals (x, y, z: 3 channels, camera frame, facing the camera), 0 0 0 where nothing
  // was drawn; only written when RenderParams::normals. For a sensor model's grazing-angle effects:
  // the cosine of the incidence angle at pixel (u, v) is -n . r / |r|, r = ((u - cx)/fx, (v - cy)/fy, 1).
  Image<float> normal;
};

// Holds the per-frame scratch memory, so rendering frame after frame allocates nothing once the
// buffers have grown to size. Not thread-safe: use one Renderer per thread.
class Renderer {
 public:
  // Throws what params.validate() throws.
  explicit Renderer(const RenderParams& params = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  const RenderParams& params() const { return params_; }

  // Draws the objects (their instance ids are their positions in `objects` + 1) and the optional
  // plane into `frame`, resizing its images to the camera's size and reusing their memory.
  // Throws InvalidArgument, before drawing anything, for: a camera that is invalid, of unknown size
  // (width or height 0) or wider or taller than kMaxImageSide; more than 65534 objects; a null mesh;
  // a face index out of range; a non-finite vertex; a colour count different from the vertex count;
  // a pose whose linear part is not a rotation (within 0.02, the tolerance of the BOP ground truth
  // it renders, see io::kBopRotationTolerance) or whose translation is not finite; a plane normal
  // that is zero or not finite, or a plane offset that is not finite.
  void render(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects,
              const std::optional<SupportPlane>& plane, RenderedFrame& frame);

  // One object alone, depth only (its silhouette is depth > 0): what the BOP ground-truth masks
  // (mask/, px_count_all, visib_fract) are made of. Same checks as render().
  void render_depth(const CameraIntrinsics& camera, const RenderObject& object, Image<float>& depth);

  static constexpr int kMaxImageSide = 16384;  // pixels; keeps the fixed-point edge functions exact

 private:
  struct Scratch;  // per-object vertices in the camera frame and on screen, per-pixel face ids
  RenderParams params_;
  std::unique_ptr<Scratch> scratch_;
};

// The camera with `margin_x` / `margin_y` pixels added on each side (principal point shifted to
// match), so that a silhouette cut off by the image border is drawn whole. The BOP toolkit's
// calc_gt_info renders on such a canvas (margins = the image size, 3x the image) to count
// px_count_all including the truncated part. A 3x canvas costs 9x the clearing of the image: draw on
// the image's own camera first and pad only for silhouettes that touch the border.
// Throws InvalidArgument for a negative margin.
CameraIntrinsics padded_camera(const CameraIntrinsics& camera, int margin_x, int margin_y);

}  // namespace pose6d::synth
