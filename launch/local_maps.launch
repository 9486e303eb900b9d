<!-- The adaptive local maps node with its parameters (config/local_maps.yaml); it needs slam_graph_node. -->
<launch>
  <arg name="config" default="$(find lifelong_mapping)/config/local_maps.yaml"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="store" default=""/>  <!-- a map store (SQLite file) to load and, for local_maps_node, save -->
  <arg name="session" default="-1"/>  <!-- -1: the one after the store's sessions (0 without a store) -->
  <arg name="map_frame" default="map"/>        <!-- as slam_graph_node's (launch/slam.launch) -->
  <arg name="base_frame" default="base_link"/>
  <node pkg="lifelong_mapping" type="local_maps_node" name="local_maps_node" output="screen" clear_params="true">
    <rosparam file="$(arg config)" command="load"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="session" value="$(arg session)"/>
    <param name="store" value="$(arg store)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
