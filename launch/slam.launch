<!-- The SLAM graph node with its parameters (config/slam.yaml); included by the other launch files. -->
<launch>
  <arg name="config" default="$(find lifelong_mapping)/config/slam.yaml"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="store" default=""/>  <!-- a map store (SQLite file) to load and, for local_maps_node, save -->
  <arg name="session" default="-1"/>  <!-- -1: the one after the store's sessions (0 without a store) -->
  <node pkg="lifelong_mapping" type="slam_graph_node" name="slam_graph_node" output="screen">
    <rosparam file="$(arg config)" command="load"/>
    <param name="session" value="$(arg session)"/>
    <param name="store" value="$(arg store)"/>
    <param name="map_frame" value="map"/>
    <param name="odom_frame" value="odom"/>
    <param name="base_frame" value="base_link"/>
    <param name="map_resolution" value="0.05"/>
    <param name="map_publish_period" value="5.0"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
