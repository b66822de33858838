#pragma once
// The smallest synthetic scene with exact ground truth: one box standing on a floor plane, seen by
// a pinhole camera, ray-cast analytically (no meshes). It is the embedded default that
// `pose6d demo` runs on, so the demo needs no files; the mesh renderer handles everything richer.
//
// Frames: world z is up, the floor is z = 0, the box's frame sits at the centre of its bottom face
// with x along its length, y along its width, z up.
#include <Eigen/Geometry>
#include <cstdint>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"

namespace pose6d::synth {

struct BoxSceneParams {
  double length_m = 0.20;        // box extent along its x axis
  double width_m = 0.12;         // along y
  double height_m = 0.08;        // along z (up)
  double box_x_m = 0.0;          // position of the box's bottom centre on the floor
  double box_y_m = 0.0;
  double box_yaw_rad = 0.5;      // rotation of the box about the world z axis
  double camera_distance_m = 0.9;  // from the box's bottom centre to the camera centre
  double camera_pitch_rad = 1.0;   // elevation of the camera above the floor (pi/2 = straight down)
  double camera_azimuth_rad = -1.9;  // direction from the box to the camera, about world z
  CameraIntrinsics camera;       // D435 defaults

  // Throws InvalidArgument naming the field: sizes and camera_distance_m finite and > 0,
  // camera_pitch_rad in (0, pi/2], positions and angles finite; or what camera.validate() rejects.
  void validate() const;
};

struct BoxScene {
  DepthImage depth;                 // raw units of camera.depth_scale (mm by default); 0 = no hit
  Eigen::Isometry3d T_world_cam;    // camera pose in the world
  Eigen::Isometry3d T_world_box;    // box pose (bottom-face centre) in the world
  Eigen::Isometry3d T_cam_box;      // = T_world_cam^-1 * T_world_box
  std::uint32_t box_pixels = 0;     // pixels whose ray hits the box first
  std::uint32_t floor_pixels = 0;   // pixels whose ray hits the floor first
};

// Deterministic (no randomness). Throws what params.validate() throws.
BoxScene make_box_scene(const BoxSceneParams& params = {});

}  // namespace pose6d::synth
