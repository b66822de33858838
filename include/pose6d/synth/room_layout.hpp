#pragma once
// A room: a table standing on a floor, furniture around it, and the objects on the table top.
//
// What a RealSense sees in a room ([PlaneIso]'s objects on a table, seen from where a person or a
// robot stands): the floor is the largest plane in view, the table top a smaller one above it with
// edges, and furniture stands about. This layout makes such frames with exact ground truth, so that a
// locator that must pick the table top (not the floor) and report the objects on it (not the
// furniture) can be measured (bench/eval_locate_rooms.cpp).
//
// The world frame lies on the table top, z up, origin at the top's centre, x along its length. Per
// scene (deterministic in models, params, seed, scene_id):
// - the table: a top of length x width x thickness (drawn in the ranges below) whose upper surface
//   is z = 0, on four square legs set in from the corners down to the floor z = -height;
// - the floor: the renderer's infinite plane z = -height;
// - walls (each with wall_probability): one behind the table (y > 0, the side away from the camera)
//   and one to its left (x < 0), floor to wall_height_m, far wider than the view;
// - clutter on the floor, off the table: boxes, another table, chair-like shapes (seat, back, four
//   legs) and shelves (two sides, boards), each at a random position and yaw, their footprints at
//   least clutter_clearance_m from the table's and from each other, in front of the walls;
// - the target objects on the table top, in stable poses at random positions and yaws, without
//   touching each other (as the tabletop layout: footprints min_gap_m apart), each footprint inside
//   the top shrunk by edge_margin_m.
// Per image, a camera in front of the table (y < 0 side), aimed at the objects from a distance,
// pitch and azimuth in the ranges below: the table's front edge, the floor before and beside it and
// the clutter behind it are in view.
//
// scene_gt holds only the target objects; the table, walls and clutter are scenery.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/mesh.hpp"
#include "pose6d/synth/renderer.hpp"
#include "pose6d/synth/scene_layout.hpp"
#include "pose6d/synth/synth_object.hpp"

namespace pose6d::synth {

struct RoomParams {
  int objects = 5;            // target objects on the table top (>= 1)
  double min_gap_m = 0.005;   // clearance between the objects' footprints (>= 0)
  double edge_margin_m = 0.03;  // the objects' footprints stay this far inside the top's edges (>= 0)
  int max_tries = 500;        // positions tried per object or clutter piece before it is left out (>= 1)
  // The table, per scene, each uniform in [min, max] (metres, 0 < min <= max): a dining or desk
  // table. The top's length is along world x, its width along y.
  double table_length_min_m = 0.6, table_length_max_m = 1.2;
  double table_width_min_m = 0.5, table_width_max_m = 0.8;
  double table_height_min_m = 0.70, table_height_max_m = 0.78;  // floor to the top's upper surface
  double table_thickness_min_m = 0.02, table_thickness_max_m = 0.04;
  double leg_size_m = 0.05;   // square legs, this wide (> 0), set in by leg_inset_m (>= 0) from the corners
  double leg_inset_m = 0.03;
  // Walls: each of the two (behind, left) is there with this probability, in [0, 1]; its face is
  // wall_distance_[min, max]_m (uniform, > 0) from the table's edge on that side.
  double wall_probability = 0.7;
  double wall_distance_min_m = 1.0, wall_distance_max_m = 2.0;
  double wall_height_m = 2.5;  // (> 0)
  // Clutter on the floor: a count uniform in [min, max] (0 <= min <= max), kinds drawn uniformly
  // (box, table, chair, shelf), placed within clutter_range_m (> 0) of the table's edges, behind or
  // beside it (not between the table and the camera), at least clutter_clearance_m (>= 0) from the
  // table and from each other.
  int clutter_min = 2, clutter_max = 6;
  double clutter_range_m = 1.5;
  double clutter_clearance_m = 0.2;
  // The camera, per image: distance from its look-at point uniform in [min, max] (> 0), pitch (the
  // optical axis below the horizontal) in [min, max] within (0, pi/2), azimuth (where it stands,
  // seen from the look-at point) within azimuth_spread_rad (in [0, pi/2]) of straight in front of
  // the table (-y). With the D435's 42-degree vertical field of view, pitches of 25 to 40 degrees
  // show the top, its front edge, the floor before it and the room behind.
  double distance_min_m = 1.2, distance_max_m = 2.0;
  double pitch_min_rad = 0.4363;  // 25 degrees
  double pitch_max_rad = 0.6981;  // 40 degrees
  double azimuth_spread_rad = 0.6109;  // 35 degrees
  double look_at_jitter_m = 0.05;  // the look-at point: the objects' mean plus a disc of this radius (>= 0)

  // Throws InvalidArgument naming the field for a value outside the ranges above (all finite).
  void validate() const;
};

// What a piece of scenery is, for colours, tests and the scene file.
enum class RoomPart { table_top, table_leg, wall, clutter };
const char* room_part_name(RoomPart part);  // "table_top", "table_leg", "wall", "clutter"

// One solid box of the scenery: its centre pose in the world (a yaw about z only) and its extents
// along its own x, y, z.
struct RoomBox {
  RoomPart part = RoomPart::clutter;
  int item = 0;  // which clutter piece (0, 1, ...) or wall; 0 for the table's parts
  std::string kind;  // "table", "wall", or the clutter's kind: "box", "table", "chair", "shelf"
  Eigen::Isometry3d T_world_box = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
};

struct RoomTable {
  double length_m = 0, width_m = 0, height_m = 0, thickness_m = 0;
};

struct RoomScene {
  RoomTable table;
  std::vector<PlacedObject> objects;  // the targets, on the top (world z = 0)
  std::vector<RoomBox> boxes;         // table top, legs, walls, clutter: the scenery
  int clutter_pieces = 0;             // clutter placed
  int left_out = 0;                   // target objects that found no free place on the top
  int clutter_left_out = 0;           // clutter pieces that found no free place on the floor
};

// Throws InvalidArgument for bad parameters, no models, or a model without stable poses.
// Deterministic in (models, params, seed, scene_id).
RoomScene make_room_scene(const std::vector<SynthObject>& models, const RoomParams& params, std::uint64_t seed,
                          int scene_id);

// The camera of image im_id (OpenCV axes, x parallel to the floor). Deterministic in its arguments.
Eigen::Isometry3d sample_room_camera(const RoomScene& scene, const RoomParams& params, std::uint64_t seed, int scene_id,
                                     int im_id);

// The floor z = -table.height_m as the renderer's plane in the camera frame.
SupportPlane floor_in_camera(const RoomScene& scene, const Eigen::Isometry3d& T_world_cam);

// A closed box mesh (12 triangles, fronts outwards) centred at the origin with these extents.
TriangleMesh box_mesh(const Eigen::Vector3d& size_m);

}  // namespace pose6d::synth
