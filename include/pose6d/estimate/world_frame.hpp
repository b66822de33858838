#pragma once
// A world frame from the support plane alone: where the camera stands above the table (or floor)
// it looks at, when no T_world_cam is known.
//
// [PlaneIso] places the camera in the world by hand (the plane-background isometry needs the
// camera's pose above the plane); the fitted plane already fixes three of its six degrees of
// freedom (height, pitch, roll), and the frame below fixes the other three by convention:
//   z      the plane's normal, towards the camera (up);
//   origin the foot of the camera centre on the plane (so the camera sits at (0, 0, height));
//   x      the camera's optical axis projected onto the plane (forward); when the camera looks
//          straight down (the axis within 1e-9 of the normal) the image's up direction (-y)
//          projected instead;
//   y      z x x (to the left of forward).
// Angles of the camera (OpenCV axes: x right, y down, z along the optical axis):
//   height_m   distance of the camera centre from the plane (> 0);
//   pitch_rad  the optical axis below the horizontal (the plane), in [-pi/2, pi/2]: 0 looking
//              level, pi/2 straight down, negative looking up;
//   roll_rad   the camera's turn about its optical axis from level, right-handed about z (x turning
//              towards y: clockwise as seen from behind the camera), in (-pi, pi]:
//              atan2(-n_x, -n_y) for the unit normal n in the camera frame; 0 when the camera's x
//              axis is parallel to the plane. Undefined (0) when the camera looks straight down.
// For a camera made level (looking along the horizontal, x parallel to the plane), pitched down by
// p about its x axis, then turned by r about its z axis, these are pitch_rad = p and roll_rad = r.
#include <Eigen/Geometry>

namespace pose6d::estimate {

struct CameraOnPlane {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  // the frame above
  double height_m = 0;
  double pitch_rad = 0;
  double roll_rad = 0;
};

// The plane {p : normal . p + d = 0} in the camera frame (normal of any length and either sign: it is
// normalised and turned towards the camera). Throws InvalidArgument when the normal is zero or not
// finite, d is not finite, or the camera lies on the plane (|d| / |normal| below 1e-9 m).
CameraOnPlane camera_on_plane(const Eigen::Vector3d& normal, double d);

}  // namespace pose6d::estimate
