<!-- The adaptive local maps node with its parameters (config/local_maps.yaml); it needs slam_graph_node. -->
<launch>
  <arg name="config" default="$(find lifelong_mapping)/config/local_maps.yaml"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="session" default="0"/>
  <node pkg="lifelong_mapping" type="local_maps_node" name="local_maps_node" output="screen">
    <rosparam file="$(arg config)" command="load"/>
    <param name="session" value="$(arg session)"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
