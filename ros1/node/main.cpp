// pose6d_node: object poses from a live RGB-D stream (docs/ros.md). ROS 1, as Debian 12 ships it.
#include <ros/ros.h>

#include <cstdio>
#include <exception>

#include "pose_node.hpp"

int main(int argc, char** argv) {
  // Line-buffered: ROS_INFO lines reach a log file (roslaunch output="log") as they are written.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  ::ros::init(argc, argv, "pose6d_node");
  try {
    ::ros::NodeHandle nh;
    ::ros::NodeHandle pnh("~");
    pose6d::ros1::PoseNode node(nh, pnh);
    ::ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("pose6d_node: %s", e.what());
    return 1;
  }
  return 0;
}
