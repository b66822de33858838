#pragma once
// Training, validation and test samples for the networks: [PointNetGrasp]'s primitives dataset
// (section 3.6: seven classes, sizes per Table C.1, rotations per Table C.2, X, Y in [-0.5, 0.5] m,
// Z in [0.6, 1.0] m), made by the synth stage's single-object layout (`pose6d synth --layout
// single`: one object per image, a true single view where the source cut half of a cloud away),
// with the D435 noise, then the source's preprocessing of section 3.3 on the deprojected frame:
// radius outlier filter (Alg. 2), DBSCAN (Alg. 3), the largest cluster, FPS and the unit-sphere
// normalisation (object_points.hpp).
//
// The single layout has no table (the object floats in front of the camera), so the chain has no
// plane to remove: fitting one anyway would take a face of the object away. On frames with a
// table the plane step comes first (segment::preprocess); see docs/learn.md.
//
// Splits: each split has its own seed, derived from (seed, split), for the models' sizes and for
// the synthetic frames, so that no validation or test object or pose is seen in training.
// Deterministic: the same parameters give the same samples, whatever the thread count.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose6d/learn/object_points.hpp"
#include "pose6d/model/object_model.hpp"
#include "pose6d/segment/cluster.hpp"
#include "pose6d/segment/filter.hpp"
#include "pose6d/synth/sensor.hpp"

namespace pose6d::learn {

enum class Split { train, validation, test };
const char* split_name(Split split);  // "train", "validation", "test"

struct SampleSourceParams {
  int points = 256;    // points per sample (FPS), >= 16
  int variants = 16;   // models per class, each with its own Table C.1 sizes, >= 1
  // The sensor model of the frames: the D435's (synth::SensorKind::d435) by default.
  synth::SensorParams sensor = d435_sensor();
  // The preprocessing of [PointNetGrasp] section 3.3, on the frame's points.
  bool use_radius_filter = true;
  segment::RadiusFilterParams filter;
  segment::DbscanParams dbscan;
  std::uint64_t seed = 0;
  // The camera looks down at the object's top (synth::SingleParams::top_view), as [PointNetGrasp]'s
  // camera above the workbench does; false: the single layout's Euler angles in the camera frame,
  // where the camera sees each part's underside and a stacked part looks like its bottom part alone.
  bool top_view = true;
  // Keep each sample's whole cluster (PrimitiveSample::cluster: every point the preprocessing kept,
  // not only the N the networks take), for refining the networks' pose against it (refine_pose.hpp).
  bool keep_cluster = false;
  int threads = 1;     // frames made in parallel, one generator per thread (>= 1); same samples

  // Throws InvalidArgument naming the field: points >= 16, variants >= 1, threads >= 1, and what
  // the nested structs reject.
  void validate() const;
  static synth::SensorParams d435_sensor();
};

struct PrimitiveSample {
  ObjectPoints points;
  int label = 0;      // index in synth::kPrimitiveKinds (0 cube ... 6 cuboid_cylinder)
  int obj_id = 0;     // the synthetic model it shows
  std::shared_ptr<const model::ObjectModel> model;  // that model (its symmetries, for the pose errors)
  int image = 0;      // the frame it was cut from (its im_id in the split)
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();  // ground truth
  // The frame's world (z up; synth::single_top_view_world_from_camera with top_view, else the
  // camera's own): the Euler angles of T_world_cam * T_cam_obj are Table C.2's, the pose networks' targets.
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_world_obj() const { return T_world_cam * T_cam_obj; }
  // With SampleSourceParams::keep_cluster: the object's cluster at full resolution (camera frame,
  // metres, unorganised), the points the locator would hand on; empty otherwise.
  PointCloud cluster;
};

struct SampleSet {
  std::vector<PrimitiveSample> samples;  // in frame order
  int frames = 0;   // frames made
  int skipped = 0;  // frames whose object gave fewer than `points` points after the preprocessing
  double seconds = 0.0;
};

// The samples of `frames` consecutive frames of a split (frame i shows class i mod 7; a frame
// whose object is mostly outside the image or too small leaves no sample, counted in `skipped`).
// Throws InvalidArgument for bad parameters or frames < 1.
SampleSet make_primitive_samples(const SampleSourceParams& params, Split split, int frames);

}  // namespace pose6d::learn
