#pragma once
// Pictures of located objects: each object's axes and 3D box drawn on the colour image (or on a
// greyscale rendering of the depth), and orthographic side and top views of the cloud with the
// boxes, like [PlaneIso]'s Figures 2-4. Plain functions on images, cameras and boxes, independent of
// any estimator: whatever gives a pose and a box can be drawn.
//
// A box is centred at its pose's origin with its edges along the pose's axes: length along x,
// width along y, height along z (the plane locator's object frame; a BOP model's bounding box
// centred on its origin is the same thing).
//
// Colours: axes x red, y green, z blue; object k (0-based, in the order given) gets
// object_colour(k), the same in the overlay and the views, so a picture and a label image agree.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pose6d/core/camera.hpp"
#include "pose6d/core/image.hpp"
#include "pose6d/core/point_cloud.hpp"

namespace pose6d::io {

using Rgb = std::array<std::uint8_t, 3>;

struct OverlayBox {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();  // box centre and axes, camera frame
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();             // length (x), width (y), height (z), metres
  // Edges drawn dashed (draw_boxes): the locator marks an object seen only in part (truncated or
  // occluded) so, its box a lower bound.
  bool dashed = false;
};

// The 8 corners in the camera frame: corner i has x = +L/2 if bit 0 of i is set (else -L/2), y from
// bit 1, z from bit 2; so corners 0-3 are the bottom face (z = -H/2) and 4-7 the top.
std::array<Eigen::Vector3d, 8> box_corners(const OverlayBox& box);

// A distinct colour per object index (Okabe-Ito's colour-blind-safe set without black, then
// golden-ratio hues); none is pure red, green or blue, which the axes use.
Rgb object_colour(std::size_t k);

struct OverlayStyle {
  int thickness_px = 2;        // box edges and axes
  double axis_length_m = 0.0;  // <= 0: 0.75 x the box's largest extent (at least 2 cm)
  bool number_boxes = true;    // write k + 1 above box k
  // Written after box k's number when there is a k-th entry (e.g. its class and probability); "" for none.
  std::vector<std::string> captions;
};

// Draws every box (12 edges in object_colour(k), dashed for OverlayBox::dashed), then its axes from the box centre, onto an RGB
// image in place, projecting with the pinhole camera; edges are clipped at 1 cm in front of the
// camera and at the image border, so boxes partly behind the camera or outside the frame are safe.
// Throws InvalidArgument if the image is not 3-channel, the camera is invalid, or the camera
// states a size other than the image's.
void draw_boxes(ColorImage& image, const CameraIntrinsics& camera, const std::vector<OverlayBox>& boxes,
                const OverlayStyle& style = {});

// A greyscale RGB rendering of raw depth, near bright and far dark between the 2nd and 98th
// percentiles of the measured values; pixels without a measurement are black.
ColorImage depth_to_grey(const DepthImage& depth);

// The view frame of a support plane n . p + d = 0 (camera frame, |n| = 1): origin at the foot of the
// camera on the plane, z = n, x = the camera's x projected onto the plane (the camera's z when the
// camera's x is along n), y = z x x (roughly the camera's forward direction). Returns T_view_cam.
// Throws InvalidArgument if n is not finite and non-zero.
Eigen::Isometry3d view_frame_from_plane(const Eigen::Vector3d& normal, double d);

enum class CloudView {
  side,  // looking along -x of the view frame: y to the right, z (up) up
  top,   // looking down z: x to the right, y up
};

struct CloudViewParams {
  int width = 800, height = 600;  // pixels
  int margin_px = 24;
  Eigen::Isometry3d T_view_cam = Eigen::Isometry3d::Identity();  // e.g. view_frame_from_plane, or T_world_cam
  Rgb background{24, 24, 24};
  Rgb rest{80, 80, 80};      // label 0
  Rgb plane{150, 150, 150};  // label 1
  Rgb box{255, 255, 255};    // box edges
  int object_point_px = 2;   // objects' points are drawn as squares this wide (others: 1 pixel)
  bool draw_axes = true;     // each box's axes, as in draw_boxes
  bool scale_bar = true;     // a 10 cm (or 1 m) bar at the bottom left

  // Throws InvalidArgument naming the field: margin_px >= 0, width and height > 2 margin_px + 1
  // (room for the margins and a point), object_point_px >= 1, T_view_cam finite.
  void validate() const;
};

// An orthographic view of a cloud (camera frame, invalid points skipped) with the boxes. labels is
// empty (every point "rest") or one per point: 0 = rest, 1 = plane, k + 1 = object k (as the
// locator's label image). The picture is fitted, one scale for both axes, to the points labelled
// non-zero and the boxes (to every point when nothing is labelled); where several points fall on
// one pixel the one nearest the viewer is drawn. Throws InvalidArgument if labels has another size
// than the cloud, or what params.validate() rejects.
ColorImage render_cloud_view(const PointCloud& cloud, const std::vector<std::uint16_t>& labels,
                             const std::vector<OverlayBox>& boxes, CloudView view, const CloudViewParams& params = {});

}  // namespace pose6d::io
