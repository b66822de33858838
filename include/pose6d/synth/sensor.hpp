#pragma once
// Depth-sensor models: from the renderer's exact depth to what a real camera would measure, written
// as raw 16-bit depth in the camera's depth_scale (mm per unit, BOP convention). Each model is
// seeded: the same depth, parameters and seed give the same image.
//
// - none: the exact depth, quantised to the depth unit (and 0 beyond the 16-bit range).
// - d435 (Intel RealSense D435, active stereo; the depth camera aligned to this image):
//   axial noise: Gaussian disparity noise of `subpixel_rms_px` depth-imager pixels, so that the depth
//     RMS error is Intel's  RMS = z^2 * subpixel / (f * B)  with f = 0.5 Xres / tan(HFOV / 2)
//     (Grunnet-Jepsen, Sweetser & Woodfill, "Tuning depth cameras for best performance", Intel white
//     paper, rev. 2.0, "Depth RMS error"): 3.8 mm at 1 m, 15 mm at 2 m with the defaults;
//   quantisation: disparity in steps of 1/32 pixel, then the depth unit;
//   lateral noise: each pixel within 2 pixels of a depth edge reports the depth of a neighbour
//     displaced by a rounded Gaussian (clamped to 2 pixels), so edges wander; elsewhere the
//     neighbour would lie on the same smooth surface, whose noise the axial model already is;
//   holes at depth edges: the left-right consistency check drops what the right imager cannot see
//     (a band left of each foreground edge, fx B (1/z_near - 1/z_far) pixels wide), and pixels beside
//     a depth edge are dropped or become flying pixels (a depth between the two sides) at random;
//   grazing surfaces: the hole probability rises linearly from 0 at `grazing_start_rad` to 1 at
//     `grazing_full_rad` of incidence;
//   range: nothing nearer than min_depth_m or farther than max_depth_m.
// - kinect (Microsoft Kinect v1, structured light), after Khoshelham & Oude Elberink, "Accuracy and
//   resolution of Kinect depth data for indoor mapping applications", Sensors 12(2):1437-1454, 2012:
//   quantised disparity steps: 1/Z is measured in steps of m/(f b) = 2.85e-5 cm^-1 per disparity unit
//     (their calibration of 1/Z = (m / f b) d' + (1/Z0 + n / f b); OpenKinect's independent fit
//     1/z[m] = 3.33 - 0.00307 raw gives 3.07e-5), i.e. steps of 2.9 mm at 1 m and 7 cm at 5 m, the
//     depth resolution they report at the maximum range;
//   random error: sigma_Z = (m / f b) Z^2 sigma_d' with sigma_d' = 0.5 disparity units (rounding
//     included): 1.4 mm at 1 m, 3.6 cm at 5 m, their "from a few millimeters up to about 4 cm at the
//     maximum range of the sensor";
//   shadow holes beside edges: surfaces the projector, b = 7.5 cm to the right of the IR camera,
//     cannot light (a band left of each foreground edge);
//   lateral noise 0.8 pixel at depth edges, as for the D435 (Nguyen, Izadi & Lovell, "Modeling Kinect
//     sensor noise for improved 3D reconstruction and tracking", 3DIMPVT 2012: sigma_L about 0.8 px,
//     independent of distance);
//   range 0.5 to 5 m, the range their analysis covers.
#include <cstdint>
#include <memory>
#include <string>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"

namespace pose6d::synth {

enum class SensorKind { none, d435, kinect };
const char* sensor_name(SensorKind kind);  // "none", "d435", "kinect"

struct D435Params {
  double baseline_m = 0.050;       // D400 datasheet: D435 stereo baseline 50 mm
  double depth_hfov_rad = 1.5708;  // 90 degrees: the D435 HFOV in Intel's subpixel-linearity white paper
  int depth_xres_px = 848;         // Intel's tuning guide: the D435's optimal depth resolution 848x480
  double subpixel_rms_px = 0.08;   // tuning guide: typical subpixel RMS on a well-textured target
  double disparity_step_px = 1.0 / 32.0;  // Grunnet-Jepsen et al., "Subpixel linearity improvement
                                          // for Intel RealSense depth cameras": 1/32-pixel disparity
  double lateral_sigma_px = 0.5;   // our choice (no published D435 figure): edges wander by about
                                   // half a pixel, a third of the pixels report a neighbour's depth
  double edge_jump_rel = 0.02;     // our choice: a neighbour differing by more than 2 % of the pixel's
                                   // depth makes it a depth edge (a plane at 75 degrees incidence
                                   // differs by 0.6 % from pixel to pixel)
  double edge_hole_probability = 0.5;      // our choice: pixels beside an edge that are dropped
  double flying_pixel_probability = 0.25;  // our choice: of the others, those that mix both sides
  double grazing_start_rad = 1.2217;  // 70 degrees, our choice: holes start on steep surfaces
  double grazing_full_rad = 1.4835;   // 85 degrees, our choice: nothing is measured beyond
  bool occlusion_holes = true;        // the left-right check (right imager at +x, baseline_m away)
  double min_depth_m = 0.28;  // D435 datasheet: minimum depth distance ~28 cm at full resolution
  double max_depth_m = 10.0;  // D435 datasheet: maximum range ~10 m

  // Throws InvalidArgument naming the field: baseline_m, edge_jump_rel > 0; depth_hfov_rad in
  // (0, 3); depth_xres_px >= 1; subpixel_rms_px, disparity_step_px >= 0; lateral_sigma_px in [0, 1]
  // (the jitter is clamped to 2 pixels); the probabilities in [0, 1]; 0 <= grazing_start_rad <
  // grazing_full_rad <= pi/2; 0 <= min_depth_m < max_depth_m; all finite.
  void validate() const;
};

struct KinectParams {
  double inverse_depth_step_per_m = 2.85e-3;  // Khoshelham & Oude Elberink: m/(f b) = 2.85e-5 cm^-1
  double disparity_sigma_units = 0.5;         // their sigma_d', total (the rounding's 1/sqrt(12)
                                              // included: the Gaussian part is sqrt(1/4 - 1/12))
  double projector_offset_m = 0.075;  // their base length b = 7.5 cm; > 0: projector to the right
                                      // (+x), shadows left of foreground edges as in Kinect v1 images
  double lateral_sigma_px = 0.8;      // Nguyen, Izadi & Lovell 2012
  double edge_jump_rel = 0.02;        // depth edges (where the lateral noise acts), as D435Params
  double min_depth_m = 0.5;           // the range Khoshelham & Oude Elberink analyse, 0.5 to 5 m
  double max_depth_m = 5.0;

  // Throws InvalidArgument naming the field: inverse_depth_step_per_m, edge_jump_rel > 0;
  // disparity_sigma_units >= 0; lateral_sigma_px in [0, 1]; projector_offset_m any;
  // 0 <= min_depth_m < max_depth_m; all finite.
  void validate() const;
};

struct SensorParams {
  SensorKind kind = SensorKind::none;
  D435Params d435;
  KinectParams kinect;

  // Throws InvalidArgument for a kind that is none of the three, or what d435.validate() or
  // kinect.validate() reject (both are checked, whichever kind is chosen).
  void validate() const;
};

// Keeps scratch buffers, so frame after frame allocates nothing. Not thread-safe.
class SensorSimulator {
 public:
  // Throws what params.validate() throws.
  explicit SensorSimulator(const SensorParams& params = {});
  ~SensorSimulator();
  SensorSimulator(SensorSimulator&&) noexcept;
  SensorSimulator& operator=(SensorSimulator&&) noexcept;

  const SensorParams& params() const { return params_; }

  // depth_m: exact depth (z) in metres, 0 = nothing; `camera` its intrinsics (its size must match
  // the image, or be 0 x 0). Writes `out` in raw units of camera.depth_scale. Throws InvalidArgument
  // for a size mismatch, an invalid camera or a multi-channel image.
  void simulate(const Image<float>& depth_m, const CameraIntrinsics& camera, std::uint64_t seed, DepthImage& out);

 private:
  struct Scratch;
  SensorParams params_;
  std::unique_ptr<Scratch> scratch_;
};

// One frame with a fresh simulator.
DepthImage simulate_sensor(const Image<float>& depth_m, const CameraIntrinsics& camera, const SensorParams& params,
                           std::uint64_t seed);

// The exact depth in raw units: round(z * 1000 / depth_scale), 0 where z is 0, not finite, or beyond
// the 16-bit range. What SensorKind::none does.
void quantise_depth(const Image<float>& depth_m, const CameraIntrinsics& camera, DepthImage& out);

}  // namespace pose6d::synth
