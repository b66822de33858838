#pragma once
// Verification of pose hypotheses by rendering: is the model, at this pose, what the depth camera saw?
//
// The model is drawn at T_cam_obj with the synth stage's renderer (synth/renderer.hpp), into a
// z-buffer the size of the model's bounding rectangle in the image only (a crop: the projection of
// its box's eight corners, clamped to the image), and each drawn pixel's rendered depth z_r is
// compared with the measured depth z_m of the frame there. With the tolerance
//   tol(z_r) = max(min_tolerance_m, tolerance_sigmas * noise_at_1m_m * z_r^2,
//                  tolerance_diameter_fraction * diameter)
// (structured-light and stereo depth noise grows with the square of the distance, e.g. Khoshelham &
// Oude Elberink 2012 for the Kinect; the last term makes a pose off by a small share of the object's
// size, which ADD(-S) < 0.1 d calls correct, agree), each drawn pixel is one of:
//   no measurement  z_m = 0                  unknown: counted nowhere else
//   agrees          |z_m - z_r| <= tol       the model explains the measurement
//   violation       z_r < z_m - tol          free-space violation: the camera saw through where the
//                                            model would stand, impossible for a correct pose
//   occluded        z_m < z_r - tol          a nearer surface hides it: neither for nor against
// The visible pixels are those that agree or violate (measured, not hidden). The score in [0, 1]:
//   fit     = (1 / visible) * sum over agreeing pixels of (1 - (e / tol)^2),  e = z_m - z_r
//             (a truncated quadratic: exact agreement counts 1, agreement at the tolerance 0;
//             violations count 0)
//   support = min(1, (drawn - occluded) / (min_visible_fraction * drawn)), drawn = all drawn pixels
//             in the image (a pose whose model lies behind measured surfaces everywhere has nothing
//             to agree with, and is not trusted; a true pose 10 % visible, as [BOP]'s targets, keeps
//             support 1; unmeasured pixels count as visible, as in [BOP]'s visib_fract)
//   score   = fit * support * silhouette, silhouette = the IoU of the visible pixels with the mask
//             when a mask is given, else 1.
// This is [MixedDL]'s check of a registered model against the depth made per pixel, in the spirit
// of [BOP]'s VSD (which compares rendered and measured distances within a tolerance, counting
// hidden parts as neither).
//
// Point-cloud models (a mesh without faces) are drawn as square splats facing the camera, one per
// vertex, splat_half_size_m a side's half (0: from the point density, see VerifyParams).
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/synth/renderer.hpp"

namespace pose6d::registration {

struct VerifyParams {
  // Depth noise at 1 m, metres (> 0): the standard deviation sigma(z) = noise_at_1m_m * z^2. 1.5 mm:
  // the Kinect v1's 1.4 mm at 1 m (Khoshelham & Oude Elberink 2012), about the D435's at 1 m.
  double noise_at_1m_m = 0.0015;
  double tolerance_sigmas = 3.0;    // the tolerance in sigmas (> 0)
  // A floor on the tolerance, metres (>= 0): model and calibration errors a depth noise model does
  // not cover (BOP's meshes are scans with mm errors; pixels at a silhouette mix two depths).
  double min_tolerance_m = 0.004;
  // A floor on the tolerance as a fraction of the model's diameter (>= 0): 0.1 d, ADD(-S)'s
  // threshold of a correct pose. On the clutter benchmark (bench/eval_verify_score.cpp, tuned on seed
  // 2) the ROC AUC of correct against wrong rises from 0.86 (0) over 0.88 (0.05) to 0.89 (0.1) with
  // ADD-S labels, 0.93 (0.05) to 0.94 (0.1) with ADD(-S) labels; above 0.1 it gains < 0.01. A larger
  // object thus forgives a larger offset: a 2 cm error of the 26 cm driller (0.08 d) is a correct
  // pose by ADD(-S), and agrees.
  double tolerance_diameter_fraction = 0.1;
  // Visible pixels needed, as a fraction of the drawn pixels, for full support (in (0, 1]).
  double min_visible_fraction = 0.1;
  // Point-cloud models: half the side of each square splat, metres (>= 0). 0: half the point
  // spacing sqrt(A / n) for n points on the area A of the model's bounding box's surface (which
  // overestimates the spacing, as the box's surface exceeds the object's: the splats then touch).
  // Larger splats close more holes but grow the silhouette by their half side: on the LM-O cat
  // (15736 points, 1 mm splats) a true pose scores 0.83, with 0.5 mm splats 0.91.
  double splat_half_size_m = 0.0;
  double near_m = 0.01;  // nothing nearer than this is drawn, metres (> 0); a model wholly nearer is an error
  int threads = 1;       // verify_poses: hypotheses verified at once (>= 1), one renderer each

  // Throws InvalidArgument naming VerifyParams, the field and its allowed range.
  void validate() const;
};

// The pixel rectangle a hypothesis was drawn in: columns [u0, u0 + width), rows [v0, v0 + height).
struct PixelRect {
  int u0 = 0, v0 = 0, width = 0, height = 0;
};

struct VerifyResult {
  PixelRect crop;           // where the model was drawn (empty: it projects outside the image)
  int drawn_pixels = 0;     // pixels the model covers in the image
  int measured_pixels = 0;  // of those, with a depth measurement
  int agree_pixels = 0, violation_pixels = 0, occluded_pixels = 0;  // see the header comment
  double agree_fraction = 0.0;      // agree / visible: the visible model pixels that agree with the depth
  double violation_fraction = 0.0;  // violation / visible (= 1 - agree_fraction when visible > 0)
  double occluded_fraction = 0.0;   // occluded / measured
  double fit = 0.0, support = 0.0;  // the score's factors
  double silhouette_iou = 1.0;      // visible pixels against the mask (1 without a mask)
  bool has_mask = false;
  double score = 0.0;  // in [0, 1]; 0 for a model that covers no pixel of the image
};

// One hypothesis of a batch: a model (not owned; must outlive the call), its pose, and the mask of
// the object in the frame, if any (not owned; nonzero = the object, the frame's size).
struct PoseHypothesis {
  const model::ObjectModel* model = nullptr;
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  const Image<std::uint8_t>* mask = nullptr;
};

// Holds a renderer and a crop-sized z-buffer, so verifying hypothesis after hypothesis allocates
// nothing once the buffers have grown. Not thread-safe: one per thread.
class PoseVerifier {
 public:
  // Throws what params.validate() throws.
  explicit PoseVerifier(const VerifyParams& params = {});
  ~PoseVerifier();
  PoseVerifier(PoseVerifier&&) noexcept;
  PoseVerifier& operator=(PoseVerifier&&) noexcept;

  // `depth`: the frame's depth in raw units of camera.depth_scale (0 = no measurement), of the
  // camera's size; `mask`: optional, the frame's size, nonzero = the object.
  // Throws InvalidArgument for: an invalid camera; a depth image whose size is not the camera's
  // (or a camera of unknown size); a mask of another size; a model without vertices; a pose that is
  // not rigid or not finite; a model wholly behind the camera (nearer than near_m).
  VerifyResult verify(const CameraIntrinsics& camera, const DepthImage& depth, const model::ObjectModel& model,
                      const Eigen::Isometry3d& T_cam_obj, const Image<std::uint8_t>* mask = nullptr);

  const VerifyParams& params() const { return params_; }

 private:
  struct Scratch;
  VerifyParams params_;
  std::unique_ptr<Scratch> scratch_;
};

// verify() of a PoseVerifier made for the call.
VerifyResult verify_pose(const CameraIntrinsics& camera, const DepthImage& depth, const model::ObjectModel& model,
                         const Eigen::Isometry3d& T_cam_obj, const VerifyParams& params = {},
                         const Image<std::uint8_t>* mask = nullptr);

// Many hypotheses, of one or several objects, in one frame: results in the order given, each with
// its own crop-sized z-buffer (hypotheses do not hide one another), on params.threads threads. The
// results do not depend on the thread count. Throws what verify() throws (the first failing
// hypothesis, naming its index), and for a null model.
std::vector<VerifyResult> verify_poses(const CameraIntrinsics& camera, const DepthImage& depth,
                                       const std::vector<PoseHypothesis>& hypotheses, const VerifyParams& params = {});

}  // namespace pose6d::registration
