<?xml version="1.0"?>
<!-- Makes the build's ros1 folder the ROS package "pose6d" for roslaunch (ROS_PACKAGE_PATH=build/ros1,
     docs/ros.md): CMake copies this file next to pose6d_node. There is no catkin workspace. -->
<package format="2">
  <name>pose6d</name>
  <version>0.1.0</version>
  <description>6-DoF object poses from RGB-D frames: the pose6d_node adapter.</description>
  <maintainer email="pose6d@example.invalid">pose6d</maintainer>
  <license>see the pose6d repository</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>message_filters</depend>
  <depend>nodelet</depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
