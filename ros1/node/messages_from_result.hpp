#pragma once
// The ROS messages of one frame's result: poses, per-object poses with covariance, RViz boxes, the
// label image and the JSON line. Free functions, so that the node only calls and publishes.
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/estimate/detection.hpp"

namespace pose6d::ros1 {

// position = T's translation, orientation = Eigen::Quaterniond(T's rotation) (w >= 0 is not
// forced: the same conversion as any Eigen user of the CLI's matrix gets).
geometry_msgs::Pose pose_msg(const Eigen::Isometry3d& T);

// Every detection's T_cam_obj, best first; no detection: no poses (the message is still sent).
geometry_msgs::PoseArray pose_array(const std_msgs::Header& header, const estimate::EstimateResult& result);

// One detection's pose with its covariance. geometry_msgs orders the covariance (x, y, z, rot x,
// rot y, rot z); the library's is (rotation vector, translation), so the blocks are swapped. A
// detection without a covariance (the plane locator has none) gets all zeros: unknown.
geometry_msgs::PoseWithCovarianceStamped pose_with_covariance(const std_msgs::Header& header,
                                                              const estimate::Detection& detection);

// The tf frame of detection k: object_<obj_id>_<k> (k from 0, best first; obj_id 0 = an
// unidentified box of the plane locator).
std::string object_frame(const estimate::Detection& detection, std::size_t k);
geometry_msgs::TransformStamped object_transform(const std_msgs::Header& header, const estimate::Detection& detection,
                                                 std::size_t k);

// RViz: a DELETEALL (the last frame's boxes go) and one CUBE per detection (pose T_cam_obj, the box
// centre; scale = extents), in the overlay's colour of object k (io::object_colour).
visualization_msgs::MarkerArray box_markers(const std_msgs::Header& header, const estimate::EstimateResult& result);

// estimate::label_image as a 16UC1 image (0 nothing, 1 the support plane, k + 2 detection k).
sensor_msgs::Image label_image_msg(const std_msgs::Header& header, const estimate::EstimateResult& result, int width,
                                   int height);

// The frame's JSON: {stamp, frame_id, status, message, objects: [{k, frame, obj_id, score, points,
// extents_m [3], truncated, occluded, T_cam_obj (4x4 rows), T_world_obj (4x4 or absent),
// covariance (6x6 rows in the library's order, or null)}], timings_ms}. Doubles are written so
// that they read back bit for bit (nlohmann::json), as the CLI's --json does.
nlohmann::json result_json(const std_msgs::Header& header, const estimate::EstimateResult& result);

}  // namespace pose6d::ros1
