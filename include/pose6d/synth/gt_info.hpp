#pragma once
// BOP ground-truth info and masks, computed as the BOP toolkit's scripts/calc_gt_info.py and
// scripts/calc_gt_masks.py compute them (visibility by bop_toolkit_lib/visibility.py,
// visib_mode "bop19"), from the object models at their poses and the image's measured depth:
// - each object is rendered alone; mask = its silhouette in the image (depth > 0);
// - distances along the rays (depth * sqrt(1 + x'^2 + y'^2), x' = (u - cx) / fx, y' = (v - cy) / fy,
//   misc.depth_im_to_dist_im_fast) are compared: a silhouette pixel is visible where
//   dist_object - dist_measured <= delta (15 mm) or where nothing was measured (bop19);
// - px_count_all: the whole silhouette, the part beyond the image border included, within the
//   toolkit's canvas of 3x the image size (the image plus its width and height on every side; here
//   cut down to the projection of the model's bounding box, so a small object renders a small
//   canvas), px_count_valid: silhouette pixels with a measurement,
//   px_count_visib: visible pixels, visib_fract = px_count_visib / px_count_all (0 when empty);
// - bbox_obj (whole silhouette, may extend beyond the image) and bbox_visib, as misc.calc_2d_bbox:
//   [x_min, y_min, x_max - x_min, y_max - y_min], and [-1, -1, -1, -1] unless px_count_visib > 0.
// Units as the toolkit's: the test is in millimetres on the depth as stored (raw * depth_scale).
#include <cstdint>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/io/bop.hpp"
#include "pose6d/synth/renderer.hpp"

namespace pose6d::synth {

struct GtInfoParams {
  double delta_mm = 15.0;  // calc_gt_info.py's 'delta': tolerance of the visibility test, mm (>= 0)

  // Throws InvalidArgument unless delta_mm is finite and >= 0.
  void validate() const;
};

// Per object, in the order given: the info and, when the pointers are set, the two masks (0 / 255,
// the image's size). Holds a renderer and scratch images; not thread-safe.
class GtInfoCalculator {
 public:
  // Throws what params.validate() and render.validate() throw.
  explicit GtInfoCalculator(const GtInfoParams& params = {}, const RenderParams& render = {});

  // `measured`: the image's depth in raw units of camera.depth_scale (what depth/ holds); `camera`:
  // its intrinsics with the image's size. Throws InvalidArgument for a size mismatch, an invalid
  // camera, or what Renderer::render_depth rejects.
  void compute(const CameraIntrinsics& camera, const std::vector<RenderObject>& objects, const DepthImage& measured,
               std::vector<io::GtInfo>& info, std::vector<Image<std::uint8_t>>* masks = nullptr,
               std::vector<Image<std::uint8_t>>* masks_visib = nullptr);

 private:
  GtInfoParams params_;
  Renderer renderer_;
  Image<float> depth_;
  std::vector<double> ray_scale_;  // sqrt(1 + x'^2 + y'^2) per pixel
  CameraIntrinsics ray_camera_;    // the camera ray_scale_ was made for
};

}  // namespace pose6d::synth
