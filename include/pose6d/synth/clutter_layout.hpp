#pragma once
// A cluttered tabletop, as LM-O's scenes are: 5-8 objects in a tight group on a table, touching and
// hiding one another (LM-O's targets are 70 % visible on average), some lying on their sides.
//
// The world frame lies on the table, z up. The objects are put down one after the other, each in a
// stable pose (stable_poses.hpp) at a random yaw: the first at the origin, each next one coming in
// from a random direction towards the origin and stopping where its footprint (the convex hull of
// its outline seen from above) would come within gap_m of one already placed. Footprints that keep
// a gap keep the solids apart whatever their shapes, so the objects touch (within the search step
// of 0.5 mm plus the gap) without interpenetrating, and every object rests on the table with its
// lowest vertex at z = 0. With side_probability an object rests on a stable pose other than its
// most probable one (a can on its side, a box on an end).
//
// Distractors are objects that are not targets: [PointNetGrasp]'s primitive workpieces (boxes,
// cylinders, ... of Table C.1's sizes) put into the group the same way, drawn in every image and
// hiding the targets as any object does, but left out of scene_gt.json, scene_gt_info.json, the
// masks and the targets file (as the room layout leaves out its furniture): a method must not report
// them. The camera, per image, looks at the group from a random distance, pitch and azimuth, as the
// tabletop layout's (scene_layout.hpp), but lower by default, where the objects hide one another
// as in LM-O.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "pose6d/synth/scene_layout.hpp"
#include "pose6d/synth/synth_object.hpp"

namespace pose6d::synth {

struct ClutterParams {
  int objects_min = 5;  // targets per scene, uniform in [objects_min, objects_max] (>= 1); distinct
  int objects_max = 8;  // models while they last, then repeats (LM-O: 8 objects of 8 models)
  int distractors = 0;  // non-target primitives per scene (>= 0), left out of the ground truth
  // Chance that an object rests on a stable pose other than its most probable one, chosen among
  // those by their probability (in [0, 1]); objects with one stable pose always take it.
  double side_probability = 0.35;
  double gap_m = 0.001;   // clearance between the footprints of touching objects, metres (>= 0)
  int max_tries = 50;     // directions tried per object before it is left out (>= 1)
  // The camera per image (as TabletopParams): distance to the look-at point (> 0, min <= max),
  // pitch below the horizontal within (0, pi/2), look-at jitter (>= 0). A low camera, as a robot's
  // looking across its table: with the LM-O models the targets are then 0.70 visible on average
  // (tests/synth/test_clutter_layout.cpp: 20 frames of seed 21, checked to lie in [0.6, 0.8]; LM-O:
  // about 0.7); at a pitch of 25-50 degrees they were 0.88 visible.
  double distance_min_m = 0.8;  // the near objects stay beyond the Kinect's 0.5 m
  double distance_max_m = 1.2;
  double pitch_min_rad = 0.0873;  // 5 degrees
  double pitch_max_rad = 0.4363;  // 25 degrees
  double look_at_jitter_m = 0.03;

  // Throws InvalidArgument naming ClutterParams, the field and its allowed range.
  void validate() const;
};

struct ClutterScene {
  std::vector<PlacedObject> objects;      // the targets; PlacedObject::model indexes the models
  std::vector<PlacedObject> distractors;  // PlacedObject::model indexes the distractor models
  int left_out = 0;                       // objects (targets or distractors) that found no place
};

// Throws InvalidArgument for bad parameters, no models, a model without stable poses, or
// params.distractors > 0 with no distractor models. Deterministic in (models, distractor models,
// params, seed, scene_id).
ClutterScene make_clutter_scene(const std::vector<SynthObject>& models, const std::vector<SynthObject>& distractor_models,
                                const ClutterParams& params, std::uint64_t seed, int scene_id);

// The camera of image im_id of a clutter scene: T_world_cam (OpenCV axes), aimed at the targets'
// mean position. Deterministic in its arguments.
Eigen::Isometry3d sample_clutter_camera(const ClutterScene& scene, const ClutterParams& params, std::uint64_t seed,
                                        int scene_id, int im_id);

}  // namespace pose6d::synth
