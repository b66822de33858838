<!-- pose6d/PoseNodelet for pluginlib: package.xml exports this file; the library path is relative to
     the package folder (build/ros1, or the install's share/pose6d/ros1). -->
<library path="libpose6d_nodelet">
  <class name="pose6d/PoseNodelet" type="pose6d::ros1::PoseNodelet" base_class_type="nodelet::Nodelet">
    <description>pose6d_node as a nodelet: object poses from a depth stream (docs/ros.md).</description>
  </class>
</library>
