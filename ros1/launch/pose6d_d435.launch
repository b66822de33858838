<!-- pose6d_node on an Intel RealSense D435 driven by realsense2_camera
     (roslaunch realsense2_camera rs_camera.launch align_depth:=true): its aligned depth (16UC1, mm),
     that depth's camera_info and the colour image. docs/ros.md.
       ROS_PACKAGE_PATH=build/ros1 roslaunch ros1/launch/pose6d_d435.launch [rviz:=true] [world_frame:=base_link] -->
<launch>
  <arg name="camera" default="camera" doc="realsense2_camera's namespace"/>
  <arg name="method" default="locate" doc="the estimator (pose6d estimate --method)"/>
  <arg name="preset" default="standard" doc="locate: fast, standard or accurate"/>
  <arg name="world_frame" default="" doc="a tf frame for T_world_cam (empty: the support plane's frame)"/>
  <arg name="use_color" default="false" doc="read the colour image (locate's colour_breaks)"/>
  <arg name="filter_window" default="15" doc="frames in the moving average of ~filtered_pose"/>
  <arg name="rviz" default="false" doc="start RViz with ros1/rviz/pose6d.rviz"/>

  <node pkg="pose6d" type="pose6d_node" name="pose6d_node" output="screen">
    <remap from="depth/image_raw" to="/$(arg camera)/aligned_depth_to_color/image_raw"/>
    <remap from="depth/camera_info" to="/$(arg camera)/aligned_depth_to_color/camera_info"/>
    <remap from="color/image_raw" to="/$(arg camera)/color/image_raw"/>
    <param name="method" value="$(arg method)"/>
    <param name="preset" value="$(arg preset)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="use_color" value="$(arg use_color)"/>
    <param name="filter_window" value="$(arg filter_window)"/>
    <!-- Any other parameter of the method by its CLI name with underscores, e.g.
         <param name="size" value="0.2,0.12"/>, <param name="eps" value="0.015"/> (pose6d locate -help). -->
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="pose6d_rviz" args="-d $(dirname)/../rviz/pose6d.rviz"/>
</launch>
