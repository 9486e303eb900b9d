<!-- The adaptive local maps node with its parameters (config/local_maps.yaml); it needs slam_graph_node. -->
<launch>
  <arg name="config" default="$(find lifelong_mapping)/config/local_maps.yaml"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="store" default=""/>  <!-- a map store (SQLite file) to load and, for local_maps_node, save -->
  <arg name="session" default="-1"/>  <!-- -1: the one after the store's sessions (0 without a store) -->
  <node pkg="lifelong_mapping" type="local_maps_node" name="local_maps_node" output="screen">
    <rosparam file="$(arg config)" command="load"/>
    <param name="session" value="$(arg session)"/>
    <param name="store" value="$(arg store)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
