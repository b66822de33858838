#pragma once
// Where the objects and the camera are.
//
// Tabletop (in the spirit of [PlaneIso]: objects on a floor or table seen from "a broader array of
// camera angles"): the world frame lies on the table, z up, origin at the centre of the area the
// objects are put in. Each object rests on the table in one of its stable poses (stable_poses.hpp),
// at a random position and yaw, without touching another: their footprints (the convex hulls of the
// objects' outlines seen from above) stay `min_gap_m` apart, which is sufficient for the solids not
// to interpenetrate, whatever their shapes. The arrangement is fixed per scene; each image of the
// scene has its own camera, aimed at the objects from a random distance, pitch and azimuth (its
// height above the table is distance * sin(pitch)).
//
// Single ([PointNetGrasp]'s dataset, section 3.6): one object at a random pose in the camera frame,
// X, Y uniform in [-0.5, 0.5] m, Z in [0.6, 1.0] m, Euler angles uniform in Table C.2's ranges for
// the primitives (a uniformly random rotation for any other model); no table, world frame = camera
// frame (or, with SingleParams::top_view, a camera looking straight down). Where [PointNetGrasp]
// cut half of a point cloud away to mimic one view, the renderer gives a true single view.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "pose6d/synth/renderer.hpp"

namespace pose6d::synth {

struct TabletopParams {
  int objects = 5;                  // per scene (>= 1): distinct models while they last, then repeats
  double area_half_extent_m = 0.15;  // object origins uniform in [-a, a]^2 on the table (> 0): a
                                     // 30 cm square holds five 10-20 cm objects close enough to occlude
  double min_gap_m = 0.005;         // clearance between footprints (>= 0)
  int max_tries = 500;              // positions tried per object before it is left out (>= 1)
  // The camera, per image: distance from the point it looks at, uniform in [min, max] (> 0); the
  // defaults span the D435's best range (Intel: 0.3 to 3 m ideal) where five objects fill the view.
  double distance_min_m = 0.6;
  double distance_max_m = 1.1;
  // Pitch: the angle of the optical axis below the horizontal, uniform in [min, max] within
  // (0, 90) degrees. 90 would look straight down (where "right" is undefined); 30 keeps the horizon
  // out of the D435's 42-degree vertical field of view.
  double pitch_min_rad = 0.5236;  // 30 degrees
  double pitch_max_rad = 1.3963;  // 80 degrees
  // The look-at point: the mean of the objects' positions plus a uniform offset in a disc of this
  // radius (>= 0), so the objects are not always in the image centre.
  double look_at_jitter_m = 0.05;

  // Throws InvalidArgument naming the field for a value outside the ranges above (all finite).
  void validate() const;
};

struct PlacedObject {
  std::size_t model = 0;  // index into the models given
  int obj_id = 0;
  Eigen::Isometry3d T_world_obj = Eigen::Isometry3d::Identity();
};

struct TabletopScene {
  std::vector<PlacedObject> objects;
  int left_out = 0;  // objects that found no free place within max_tries
};

// Throws InvalidArgument for bad parameters, no models, or a model without stable poses.
// Deterministic in (models, params, seed, scene_id).
TabletopScene make_tabletop_scene(const std::vector<SynthObject>& models, const TabletopParams& params,
                                  std::uint64_t seed, int scene_id);

// The camera of image im_id of a tabletop scene: T_world_cam (OpenCV axes: z along the line of sight,
// x to the right, parallel to the table, y down the image). Deterministic in its arguments.
Eigen::Isometry3d sample_tabletop_camera(const TabletopScene& scene, const TabletopParams& params, std::uint64_t seed,
                                         int scene_id, int im_id);

// The table z = 0 of the world as the renderer's plane in the camera frame.
SupportPlane table_in_camera(const Eigen::Isometry3d& T_world_cam);

struct SingleParams {
  double x_min_m = -0.5, x_max_m = 0.5;  // [PointNetGrasp] section 3.6; camera frame
  double y_min_m = -0.5, y_max_m = 0.5;
  double z_min_m = 0.6, z_max_m = 1.0;
  // [PointNetGrasp]'s X and Y range is wider than the camera's view at that Z (at Z = 0.6 m the D435 sees
  // X within +-0.31 m): with this set, poses whose origin projects outside the image are drawn again
  // (the object may still be cut by the border), so that every image shows its object.
  bool require_in_view = true;
  int max_tries = 1000;  // draws before giving up with InvalidArgument (>= 1)
  // false: the Euler angles are those of T_cam_obj (the object's "up", its z, points away from the
  // camera at angles 0: the camera sees its underside). true: they are the object's rotation in a
  // world frame whose z is up, seen by a camera looking straight down (T_world_cam = Rx(pi), the
  // world's origin at the camera), as [PointNetGrasp]'s camera above the workbench sees its parts:
  // T_cam_obj = Rx(pi) R(phi, theta, psi). A stacked part (two cuboids, ...) then shows its top part.
  bool top_view = false;

  // Throws InvalidArgument naming the field: finite ranges with min <= max, z_min_m > 0,
  // max_tries >= 1.
  void validate() const;
};

// T_world_cam of the single layout with top_view: Rx(pi), the camera at the world's origin looking
// down its -z (camera x = world x, camera y = -world y).
Eigen::Isometry3d single_top_view_world_from_camera();

// The pose T_cam_obj of the single object of image im_id. Throws InvalidArgument for bad ranges, an
// invalid camera, or no pose in view within max_tries.
Eigen::Isometry3d sample_single_pose(const SynthObject& object, const CameraIntrinsics& camera, const SingleParams& params,
                                     std::uint64_t seed, int scene_id, int im_id);

}  // namespace pose6d::synth
