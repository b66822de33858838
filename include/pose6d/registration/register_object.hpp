#pragma once
// A known object's pose in a frame by registration: point-pair-feature hypotheses (ppf.hpp) and/or
// SIFT hypotheses from the colour image (sift.hpp, RegisterParams::hypotheses), each of the best
// refined by the refine stage's point-to-plane ICP, scored, and the best kept (or several
// instances). The model side is built once per object (RegistrationModel), the scene side once per
// frame (RegistrationScene) and shared by every object searched in it.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"
#include "pose6d/geometry/kdtree.hpp"
#include "pose6d/geometry/normals.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/registration/depth_check.hpp"
#include "pose6d/registration/ppf.hpp"
#include "pose6d/registration/scene_planes.hpp"
#include "pose6d/registration/sift.hpp"
#include "pose6d/registration/verify.hpp"

namespace pose6d::registration {

// What registration needs of one object.
struct RegistrationModel {
  int obj_id = 0;
  double diameter_m = 0.0;
  PointCloud icp_points;  // surface points with unit normals (model frame) that ICP fits
  std::shared_ptr<const PpfModel> ppf;
  // The mesh model it was made from, which verification draws at each refined pose (not owned: it
  // must outlive this struct, as the model database does for the estimator). Null for a model made
  // from points: its hypotheses are scored by the ICP's inlier fraction.
  const model::ObjectModel* object = nullptr;
  // The SIFT keypoints of a textured model (sift_cache.hpp, cached_sift_model); null for a model
  // without vertex colours or when no SIFT hypotheses were asked for.
  std::shared_ptr<const SiftModel> sift;
};

struct RegistrationModelParams {
  PpfModelParams ppf;
  // Surface points sampled on a mesh for the PPF table before its sampling (model::sample_surface,
  // area-weighted), so that every voxel of the table's grid holds a few; >= 100. The model's own
  // ObjectModel::surface (2048 points) is what ICP fits.
  int mesh_samples = 20000;
  std::uint64_t seed = 1;
  // Throws InvalidArgument naming RegistrationModelParams, the field and its allowed range.
  void validate() const;
};

// From a mesh model (model::ObjectModel with faces and surface samples). Throws InvalidArgument
// naming the model for one without faces (a point model: use the overload below with its points
// and normals), without surface samples, or bad params.
RegistrationModel make_registration_model(const model::ObjectModel& model, const RegistrationModelParams& params = {});
// From points with unit normals in the model frame (a scanned model: geometry::estimate_normals),
// used both for the table and for ICP. Throws InvalidArgument for points without normals, too few of
// them, a diameter not finite and > 0, or bad params (PpfModel's messages).
RegistrationModel make_registration_model(int obj_id, const PointCloud& points_with_normals, double diameter_m,
                                          const RegistrationModelParams& params = {});

struct SceneParams {
  // Normals of an organised scene from a pixel window (geometry::estimate_normals_organised) on the
  // frame decimated by this step (every step-th pixel, geometry::decimate_depth): the PPF sampling is
  // far coarser than a pixel, and the normals cost a quarter at 2. 1..8.
  int normal_decimation = 2;
  geometry::OrganisedNormalParams organised_normals;
  // Unorganised clouds: k-nearest normals (geometry::estimate_normals) facing the camera centre.
  geometry::NormalParams cloud_normals;
  // The dominant planes' points left out of the PPF scene, once per frame (scene_planes.hpp); ICP
  // still fits them.
  ScenePlaneParams planes;
  // Throws InvalidArgument naming SceneParams, the field and its allowed range.
  void validate() const;
};

// One frame, prepared once for every object searched in it (camera frame, metres).
struct RegistrationScene {
  PointCloud cloud;                         // every measured point (organised for a depth frame), what ICP fits
  std::optional<CameraIntrinsics> camera;  // set for a depth frame: ICP associates projectively
  std::unique_ptr<geometry::KdTree> tree;  // unorganised clouds: ICP's nearest-neighbour search
  PointCloud normals_cloud;                 // the points with normals that the PPF scene samples
  // normals_cloud's points the PPF scene samples: inside the search region and not on a removed
  // plane ("" = all).
  std::vector<std::uint8_t> keep;
  std::vector<segment::Plane> planes;       // the planes whose points were left out (SceneParams::planes)
  DepthImage depth;                         // a depth frame's depth (raw units), which verification compares; empty for a cloud
  // The frame's SIFT keypoints lifted to 3D (add_frame_sift); null when the frame's colour was not
  // given, which SIFT hypotheses need.
  std::shared_ptr<const SiftFeatures> sift;
};

// A depth frame (raw units, camera.depth_scale). `region_mask` (optional, the frame's size): only
// its non-zero pixels are searched by the point-pair features (ICP still sees the whole frame, so
// that an object cut by a box edge is fitted on all its points). Throws InvalidArgument for an empty
// depth, a camera of another size, a mask of another size or bad params.
RegistrationScene make_registration_scene(const DepthImage& depth, const CameraIntrinsics& camera,
                                          const LabelImage* region_mask = nullptr, const SceneParams& params = {});
// An unorganised (or organised) cloud without a camera: ICP by KD-tree. Throws InvalidArgument for a
// cloud without valid points or bad params.
RegistrationScene make_registration_scene(const PointCloud& cloud, const SceneParams& params = {});

// The frame's SIFT keypoints (sift_frame_features on `color` and the scene's depth) into
// scene.sift, for RegisterParams::hypotheses sift or both. Throws InvalidArgument for a scene that
// is not a depth frame (a cloud has no image to lift keypoints from) and what sift_frame_features
// throws (an empty colour image, one not of 3 channels or not of the depth's size, naming it).
void add_frame_sift(RegistrationScene& scene, const ColorImage& color, const SiftFrameParams& params = {});

// Where the pose hypotheses that ICP refines come from.
enum class HypothesisSource {
  ppf,   // point-pair features on the depth (ppf.hpp)
  sift,  // SIFT keypoints of the colour image matched to a textured model's (sift.hpp)
  both,  // the two sets together, refined and scored alike
};
const char* to_string(HypothesisSource source);  // "ppf", "sift", "both"
// "ppf", "sift" or "both"; throws InvalidArgument naming `what` and the allowed names otherwise.
HypothesisSource parse_hypothesis_source(const std::string& text, const std::string& what = "hypotheses");

struct RegisterParams {
  // Where the hypotheses come from. ppf: on the real LM-O frame SIFT found no pose for any object
  // (0-1 of each object's 26-51 matches right: texture-less models), so both gave ppf's poses at
  // 40-150 ms more CPU per object (docs/benchmarks.md, "RGB hypotheses: SIFT lifted to 3D"). sift or both need the scene's SIFT keypoints
  // (add_frame_sift; register_object throws without them); a model without vertex colours has no
  // SIFT keypoints, so `both` searches it by the point-pair features alone and `sift` finds nothing.
  HypothesisSource hypotheses = HypothesisSource::ppf;
  // SIFT matching and RANSAC; every pose it gives is refined (at most sift.max_hypotheses).
  SiftMatchParams sift;
  // The PPF scene's voxel, a multiple of the model table's (PpfModelParams::sampling_rel x the
  // diameter); [1, 4]. A coarser scene than model keeps the table's resolution for the features
  // while the scene pairs fall with the square of the factor. 1: on the real LM-O frame 1.5-2.5
  // lost one to four of the five objects found at 1 (the voxel-averaged scene normals match the
  // model's less; docs/benchmarks.md, "Speed: the scene without its planes").
  double scene_sampling_factor = 1.0;
  PpfMatchParams match;
  // The best PPF hypotheses refined by ICP; >= 1. 10: on the real LM-O frame the duck's right
  // hypothesis was 7th to 10th by votes (6 lost it); an ICP costs 3-5 ms.
  int refine_hypotheses = 10;
  // ICP: the refine stage's defaults (three levels, 4 cm to 1 cm) for both associations.
  refine::IcpParams icp;
  int instances = 1;  // poses kept, best first; >= 1 (a pose within a tenth of the diameter of a kept one is the same instance)
  // A refined pose scoring below this is not reported; [0, 1].
  double min_score = 0.0;
  // Score each refined pose by rendering the model there and comparing it with the depth
  // (verify.hpp) when the scene is a depth frame and the model a mesh; off (the default): the score
  // of score_hypothesis below. Off because on the real LM-O frame the ICP fraction ranked the refined
  // hypotheses better: the right pose came first for 5 of the 5 objects whose right pose was among
  // them, against 2 of 5 by verification, whose wrong poses hide behind measured surfaces (occluded
  // pixels count neither way) while the right ones lose pixels at their outlines (docs/benchmarks.md,
  // "Registration"); the depth check of the default score leaves the outlines out.
  bool verify = false;
  VerifyParams verification;
  // The ICP term: the inlier fraction weighted by its residual, fraction x (1 - rms / the last
  // level's max_distance_m) (on), or the fraction alone (off). On the real LM-O frame a wrong pose
  // lying on clutter matched as many of its visible points as the right one (the holepuncher 0.861
  // against 0.859, the duck 0.883 against 0.885), but at a larger RMS: for each of the five found
  // objects the right pose had the lowest RMS of its refined poses (1.56-2.51 mm; the wrong ones
  // 1.84-3.9 mm). docs/benchmarks.md, "Speed: the scene without its planes".
  bool score_residual = true;
  // On a depth frame (without verify) the score also checks the model's points against the depth
  // (depth_check.hpp) and weighs the PPF votes (score_hypothesis); off: the ICP term alone, as for
  // clouds.
  bool depth_score = true;
  DepthCheckParams depth_check;
  // The depth score's exponents (each >= 0, finite; 0 leaves its term out; score_hypothesis), chosen
  // on the clutter benchmark's tuning seed 8 with the real LM-O frame's five found objects kept
  // (docs/benchmarks.md, "The score: free space, the ICP fit and the votes"): the free-space share
  // to the 8th, the ICP term to the 1st, the votes' share of the best cluster's to the 0.5th.
  // Higher free-space powers (16) ranked seed 8 as well but lost the real frame's can, whose right
  // pose leaves 7 % of its judged points in front of the Kinect's depth.
  double free_space_power = 8.0;
  double icp_power = 1.0;
  double votes_power = 0.5;
  // Throws InvalidArgument naming RegisterParams, the field and its allowed range.
  void validate() const;
};

struct ObjectPose {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  double score = 0.0;      // score_hypothesis of the refined pose, in [0, 1]
  HypothesisSource source = HypothesisSource::ppf;  // where its hypothesis came from (ppf or sift)
  double votes = 0.0;      // the PPF cluster's votes; for a SIFT hypothesis its RANSAC inliers
  refine::IcpResult icp;   // the refinement's report (covariance included)
  bool verified = false;   // the score is verification's (verification holds its counts), not the ICP's
  VerifyResult verification;
  bool depth_checked = false;  // the score holds the depth check (its counts in `depth`)
  DepthCheck depth;
};

struct RegisterStats {
  PpfMatchStats match;
  std::size_t hypotheses = 0;  // PPF hypotheses refined
  SiftMatchStats sift;             // the frame's and model's keypoints and the ratio test's matches
  std::size_t sift_hypotheses = 0; // SIFT hypotheses refined
  double sift_ms = 0.0;            // matching and RANSAC
  double scene_ms = 0.0;       // the PPF scene sampling for this object
  double match_ms = 0.0;
  double refine_ms = 0.0;      // ICP of every hypothesis
  double verify_ms = 0.0;      // scoring every refined hypothesis
};

// The one place that turns a refined hypothesis into its score in [0, 1] (ObjectPose::score):
// - verification by rendering (verify.hpp: the model drawn at the pose against the measured depth,
//   free-space violations counting against it) when params.verify, the scene has its depth and the
//   model its mesh; `pose.verification` and `pose.verified` are then set;
// - on a depth frame (params.depth_score, the default), the product of three terms,
//       score = free^free_space_power * icp^icp_power * votes^votes_power   (8, 1, 0.5)
//     free  = agree / (agree + violation) of the model's points checked against the depth
//             (check_depth with params.depth_check; 0 when none can be judged): a correct pose
//             leaves almost no point where the camera saw through it (a median 0 of about 1000
//             front points on the tuning frames, the wrong ones a median 94); points hidden by
//             nearer surfaces and points at the depth's outlines count neither way, so that the
//             neighbours' occlusion and the Kinect's outline pixels do not count against a right
//             pose. Each 1 % of violating points costs about 8 % of the score;
//     icp   = the ICP term below: among poses free of violations (a pose lying hidden behind its
//             neighbours has few points to judge, all agreeing) the one that fits more of its
//             points more closely;
//     votes = pose.votes / top_votes (1 when top_votes is 0): the PPF cluster's votes against the
//             object's best cluster's; a wrong pose that slides over its neighbours is rarely the
//             best-voted (the top cluster was right in 45 of 59 earlier misses of the ICP score);
//   `pose.depth` and `pose.depth_checked` are then set. On the clutter benchmark's tuning frames
//   (seed 8, 60 frames, docs/benchmarks.md "The score: free space, the ICP fit and the votes") the
//   recall of the targets more than half visible rose from 0.810 (the ICP term alone) to 0.884 and
//   the winners' ROC AUC from 0.858 to 0.912; free alone ranks best (0.903) but means little across
//   objects (AUC 0.78) and lost three of the real LM-O frame's five objects;
// - otherwise (clouds, or depth_score off) the ICP term alone: its inlier fraction of the visible
//   model points (pairs within the last level's distance / model points facing the camera inside
//   the image), with params.score_residual times (1 - the final RMS / the last level's distance).
// A failed ICP scores 0. `top_votes`: the votes of the object's best PPF cluster (0: no vote term,
// as for a tracked pose or a SIFT hypothesis, which have no PPF votes).
void score_hypothesis(const RegistrationModel& model, const RegistrationScene& scene, const RegisterParams& params,
                      PoseVerifier& verifier, ObjectPose& pose, double top_votes = 0.0);

// The object's poses in the scene, best first (empty when no hypothesis refined: ICP found too few
// pairs for each). Throws InvalidArgument for bad params, and for hypotheses sift or both on a scene
// without SIFT keypoints (no colour: add_frame_sift).
std::vector<ObjectPose> register_object(const RegistrationModel& model, const RegistrationScene& scene,
                                        const RegisterParams& params = {}, RegisterStats* stats = nullptr);

}  // namespace pose6d::registration
