#include "messages_from_result.hpp"

#include <sensor_msgs/image_encodings.h>

#include <cstring>

#include "pose6d/estimate/labels.hpp"
#include "pose6d/io/overlay.hpp"

namespace pose6d::ros1 {

namespace {

nlohmann::json matrix_rows(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

geometry_msgs::Pose pose_msg(const Eigen::Isometry3d& T) {
  geometry_msgs::Pose p;
  p.position.x = T.translation().x();
  p.position.y = T.translation().y();
  p.position.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
  return p;
}

geometry_msgs::PoseArray pose_array(const std_msgs::Header& header, const estimate::EstimateResult& result) {
  geometry_msgs::PoseArray a;
  a.header = header;
  for (const estimate::Detection& d : result.detections) a.poses.push_back(pose_msg(d.T_cam_obj));
  return a;
}

geometry_msgs::PoseWithCovarianceStamped pose_with_covariance(const std_msgs::Header& header,
                                                              const estimate::Detection& detection) {
  geometry_msgs::PoseWithCovarianceStamped m;
  m.header = header;
  m.pose.pose = pose_msg(detection.T_cam_obj);
  m.pose.covariance.fill(0.0);
  if (detection.covariance) {
    // Library index i (0-2 rotation, 3-5 translation) -> ROS index (i + 3) % 6.
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        m.pose.covariance[static_cast<std::size_t>(((r + 3) % 6) * 6 + (c + 3) % 6)] = (*detection.covariance)(r, c);
  }
  return m;
}

std::string object_frame(const estimate::Detection& detection, std::size_t k) {
  return "object_" + std::to_string(detection.obj_id) + "_" + std::to_string(k);
}

geometry_msgs::TransformStamped object_transform(const std_msgs::Header& header, const estimate::Detection& detection,
                                                 std::size_t k) {
  geometry_msgs::TransformStamped t;
  t.header = header;
  t.child_frame_id = object_frame(detection, k);
  const geometry_msgs::Pose p = pose_msg(detection.T_cam_obj);
  t.transform.translation.x = p.position.x;
  t.transform.translation.y = p.position.y;
  t.transform.translation.z = p.position.z;
  t.transform.rotation = p.orientation;
  return t;
}

visualization_msgs::MarkerArray box_markers(const std_msgs::Header& header, const estimate::EstimateResult& result) {
  visualization_msgs::MarkerArray a;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.ns = "pose6d";
  clear.action = visualization_msgs::Marker::DELETEALL;
  a.markers.push_back(clear);
  for (std::size_t k = 0; k < result.detections.size(); ++k) {
    const estimate::Detection& d = result.detections[k];
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "pose6d";
    m.id = static_cast<int>(k);
    m.type = visualization_msgs::Marker::CUBE;
    m.action = visualization_msgs::Marker::ADD;
    m.pose = pose_msg(d.T_cam_obj);
    m.scale.x = d.extents_m.x();
    m.scale.y = d.extents_m.y();
    m.scale.z = d.extents_m.z();
    const io::Rgb c = io::object_colour(k);
    m.color.r = static_cast<float>(c[0]) / 255.0f;
    m.color.g = static_cast<float>(c[1]) / 255.0f;
    m.color.b = static_cast<float>(c[2]) / 255.0f;
    m.color.a = 0.6f;
    a.markers.push_back(m);
  }
  return a;
}

sensor_msgs::Image label_image_msg(const std_msgs::Header& header, const estimate::EstimateResult& result, int width,
                                   int height) {
  const LabelImage labels = estimate::label_image(result, width, height);
  sensor_msgs::Image m;
  m.header = header;
  m.width = static_cast<std::uint32_t>(width);
  m.height = static_cast<std::uint32_t>(height);
  m.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
  m.is_bigendian = 0;
  m.step = static_cast<std::uint32_t>(width) * 2;
  m.data.resize(labels.data.size() * 2);
  std::memcpy(m.data.data(), labels.data.data(), m.data.size());
  return m;
}

nlohmann::json result_json(const std_msgs::Header& header, const estimate::EstimateResult& result) {
  nlohmann::json objects = nlohmann::json::array();
  for (std::size_t k = 0; k < result.detections.size(); ++k) {
    const estimate::Detection& d = result.detections[k];
    nlohmann::json o = {{"k", k},
                        {"frame", object_frame(d, k)},
                        {"obj_id", d.obj_id},
                        {"score", d.score},
                        {"points", d.point_count},
                        {"extents_m", {d.extents_m.x(), d.extents_m.y(), d.extents_m.z()}},
                        {"truncated", d.truncated},
                        {"occluded", d.occluded},
                        {"T_cam_obj", matrix_rows(d.T_cam_obj.matrix())},
                        {"covariance", d.covariance ? matrix_rows(*d.covariance) : nlohmann::json(nullptr)}};
    if (d.T_world_obj) o["T_world_obj"] = matrix_rows(d.T_world_obj->matrix());
    objects.push_back(std::move(o));
  }
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [stage, ms] : result.timings.stages) timings[stage] = ms;
  timings["total"] = result.timings.total_ms;
  return {{"stamp", header.stamp.toSec()},
          {"stamp_ns", header.stamp.toNSec()},
          {"frame_id", header.frame_id},
          {"status", result.ok() ? "ok" : segment::to_string(result.reason)},
          {"message", result.message},
          {"objects", objects},
          {"timings_ms", timings}};
}

}  // namespace pose6d::ros1
