#pragma once
// RGB hypotheses for registration, as [MixedDL] sec. 4.3 (fig. 4) poses textured objects: SIFT keypoints on the
// colour image, each lifted to 3D with the depth, matched to the model's keypoints by descriptor,
// and a rigid transform from the 3D-3D matches by [RANSAC] (refine::ransac_rigid, [Kabsch] with
// [Umeyama]'s sign correction). The poses join the point-pair hypotheses before ICP and the score
// (register_object.hpp, RegisterParams::hypotheses).
//
// Model side (make_sift_model): views of the coloured model rendered by our own renderer
// (synth::Renderer, vertex colours with Lambert shading, black background) from viewpoints spread
// evenly over a sphere around the object, SIFT on each, every keypoint lifted to the model frame
// with the rendered depth, which is exact. Computed once per model and cached on disk
// (sift_cache.hpp). Frame side (sift_frame_features): SIFT on the frame's colour, lifted with the
// measured depth (holes and depth edges skipped). Matching and RANSAC: sift_hypotheses.
//
// The detector is OpenCV's cv::SIFT (features2d, [Lowe04]); OpenCV stays inside this stage's .cpp
// files: descriptors travel as plain floats.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/refine/ransac.hpp"

namespace pose6d::registration {

// SIFT's descriptor length (4 x 4 cells x 8 orientations, [Lowe04] sec. 6.1).
inline constexpr int kSiftDescriptorLength = 128;

// cv::SIFT's detector settings, the same on the model's views and on the frame.
struct SiftParams {
  // Keypoints kept per image, the strongest first; 0 = all. 0 ... 100000.
  int max_keypoints = 0;
  // Lowe's contrast threshold: weaker extrema are dropped. (0, 1). 0.01, not OpenCV's 0.04: the
  // LM-O models are nearly texture-less scans with vertex colours, and at 0.04 a rendered view of
  // the driller held 9 keypoints; at 0.01 the can was found from colour alone in 5 of 6 rendered
  // frames at random poses (0.02: 1 of 6; docs/benchmarks.md, "RGB hypotheses").
  double contrast_threshold = 0.01;
  // Lowe's edge threshold (OpenCV's default 10): extrema on edges, by the ratio of principal
  // curvatures, are dropped. > 1.
  double edge_threshold = 10.0;
  // Throws InvalidArgument naming SiftParams, the field and its allowed range.
  void validate() const;
};

// Keypoints with 3D points and descriptors, parallel arrays.
struct SiftFeatures {
  std::vector<Eigen::Vector3f> points;  // the lifted keypoints, metres (model frame for a model, camera frame for a frame)
  std::vector<Eigen::Vector2f> pixels;  // where each was found in its image (u, v)
  std::vector<int> views;               // the model view each came from (a model's only; empty for a frame)
  std::vector<float> descriptors;       // size() x kSiftDescriptorLength, row-major
  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

// Lifting a keypoint with a depth image: the depth at the keypoint's nearest pixel, skipped where
// that pixel or any pixel within `edge_radius_px` has no depth or differs from it by more than
// max_depth_step_m (a keypoint on a silhouette or a depth edge: its descriptor straddles two
// surfaces and its pixel's depth may be either).
struct SiftLiftParams {
  int edge_radius_px = 2;           // 0 ... 10
  double max_depth_step_m = 0.01;   // > 0
  void validate() const;            // throws InvalidArgument naming SiftLiftParams and the field
};

struct SiftModelParams {
  // Viewpoints on a sphere around the model's origin (a Fibonacci lattice: evenly spread, the
  // first view on +z); 1 ... 500. 42: about 32 degrees between neighbours, within the
  // 30-40 degrees of viewpoint change over which SIFT keypoints still match ([Lowe04] sec. 7.1).
  int views = 42;
  // Camera distance from the model's origin, metres: LM-O's typical 0.9 m (the frames are 0.6-1.2 m).
  // > 0.
  double distance_m = 0.9;
  // The rendered views' camera: LM-O's Kinect (572.4 / 573.6 px, 640 x 480); the object fills
  // the same pixels as in a frame at that distance.
  int width = 640, height = 480;  // 16 ... 4096
  double focal_px = 573.0;        // > 0
  // The renderer's ambient share (synth::RenderParams::ambient), [0, 1]. 1: the vertex colours as
  // they are, unshaded: a scanned model's colours already hold the light of its scan, and shading
  // them again darkened the LM-O models' views far below the real frames' brightness.
  double ambient = 1.0;
  SiftParams sift;
  SiftLiftParams lift;
  // Throws InvalidArgument naming SiftModelParams, the field and its allowed range.
  void validate() const;
};

struct SiftModel {
  int obj_id = 0;
  int views = 0;          // views rendered
  SiftFeatures features;  // model frame
};

// The SIFT keypoints of a coloured mesh model. Throws InvalidArgument naming the model for one
// without faces or without vertex colours (not textured: nothing to see in its views), or bad params.
SiftModel make_sift_model(const model::ObjectModel& model, const SiftModelParams& params = {});

// The camera pose of view k of n (T_cam_obj: the model's origin straight ahead at `distance_m`),
// as make_sift_model renders it. Throws InvalidArgument for k outside [0, n) or distance <= 0.
Eigen::Isometry3d sift_view_pose(int k, int n, double distance_m);

struct SiftFrameParams {
  // The frame's detector: at most 4000 keypoints (the strongest), which keeps the matching at a
  // few ms per object on a 640 x 480 frame.
  SiftParams sift{4000, 0.01, 10.0};
  SiftLiftParams lift;
  void validate() const;  // throws InvalidArgument naming SiftFrameParams and the field
};

// SIFT on a colour frame (R, G, B), each keypoint lifted with the registered depth (raw units,
// camera.depth_scale) into the camera frame. Throws InvalidArgument naming the image for an empty
// colour image, a colour image not of 3 channels, or a colour, depth and camera of different sizes.
SiftFeatures sift_frame_features(const ColorImage& color, const DepthImage& depth, const CameraIntrinsics& camera,
                                 const SiftFrameParams& params = {});

struct SiftMatchParams {
  // Lowe's ratio test: a frame keypoint matches its nearest model descriptor (L2) when that is
  // nearer than this times the second nearest. (0, 1]. 0.8: [Lowe04] sec. 7.1's, which drops 90 % of the
  // false matches and 5 % of the right ones.
  double ratio = 0.8;
  // Poses drawn from the matches: RANSAC, then again on the matches that were not its inliers, up
  // to this many times (an object seen twice, or a first pose on a wrong cluster of matches). 1 ... 20.
  int max_hypotheses = 3;
  // A pose needs at least this many inlier matches; >= 3. 5: a texture-less object gives few
  // matches (the LM-O can 4-20 per rendered frame), and ICP and the score judge each pose after.
  int min_inliers = 5;
  // The 3D-3D RANSAC; its inlier threshold 1.5 cm: the Kinect's depth noise at 1 m, a LINEMOD
  // model's few-mm offset and the lifted keypoint's pixel rounding together.
  refine::RansacParams ransac = default_ransac();
  // Throws InvalidArgument naming SiftMatchParams, the field and its allowed range (and RansacParams').
  void validate() const;
  static refine::RansacParams default_ransac() {
    refine::RansacParams r;
    r.inlier_threshold_m = 0.015;
    r.max_iterations = 2000;
    return r;
  }
};

// One descriptor match: a model keypoint and a frame keypoint (indices into their SiftFeatures).
struct SiftMatch {
  std::uint32_t model = 0;
  std::uint32_t frame = 0;
  float distance = 0.0f;  // L2 between the descriptors
};

// Each frame keypoint's nearest model descriptor (brute-force L2, exact) when it passes the ratio
// test (nearer than `ratio` times the second nearest), in frame keypoint order. Empty when the
// model has fewer than 2 keypoints. Throws InvalidArgument for a ratio outside (0, 1].
std::vector<SiftMatch> match_sift(const SiftModel& model, const SiftFeatures& frame, double ratio);

struct SiftHypothesis {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  int inliers = 0;           // matches within the RANSAC threshold of the pose
  double inlier_rms_m = 0.0;
};

struct SiftMatchStats {
  std::size_t frame_keypoints = 0;  // the frame's lifted keypoints
  std::size_t model_keypoints = 0;
  std::size_t matches = 0;          // passing the ratio test
};

// Pose hypotheses of `model` in the frame (match_sift, then sequential RANSAC), most inliers first (empty when fewer than min_inliers
// matches agree on a pose, or either side has no keypoints). Throws InvalidArgument for bad params.
std::vector<SiftHypothesis> sift_hypotheses(const SiftModel& model, const SiftFeatures& frame,
                                            const SiftMatchParams& params = {}, SiftMatchStats* stats = nullptr);

}  // namespace pose6d::registration
