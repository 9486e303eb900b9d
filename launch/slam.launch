<!-- The SLAM graph node with its parameters (config/slam.yaml); included by the other launch files. -->
<launch>
  <arg name="config" default="$(find lifelong_mapping)/config/slam.yaml"/>
  <arg name="scan_topic" default="scan"/>
  <arg name="store" default=""/>  <!-- a map store (SQLite file) to load and, for local_maps_node, save -->
  <arg name="session" default="-1"/>  <!-- -1: the one after the store's sessions (0 without a store) -->
  <arg name="map_frame" default="map"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <!-- clear_params: a parameter left on a roscore that outlives the launch (one since misspelt
       and mended, say) is not read again. -->
  <node pkg="lifelong_mapping" type="slam_graph_node" name="slam_graph_node" output="screen" clear_params="true">
    <rosparam file="$(arg config)" command="load"/>
    <param name="session" value="$(arg session)"/>
    <param name="store" value="$(arg store)"/>
    <!-- The node's own parameters (config/slam.yaml holds the SLAM core's), with their defaults. -->
    <param name="map_frame" value="$(arg map_frame)"/>    <!-- frame of the graph, ~map and the TF it publishes -->
    <param name="odom_frame" value="$(arg odom_frame)"/>  <!-- odometry frame: TF map -> odom is published -->
    <param name="base_frame" value="$(arg base_frame)"/>  <!-- robot frame; scans are turned into it through TF -->
    <param name="map_resolution" value="0.05"/>       <!-- m, cell size of ~map (the graph's keyframe scans) -->
    <param name="map_publish_period" value="5.0"/>    <!-- s (wall time) between renders of ~map -->
    <param name="tf_publish_period" value="0.05"/>    <!-- s (wall time) between TF map -> odom messages -->
    <param name="transform_tolerance" value="0.1"/>   <!-- s the TF map -> odom is stamped ahead, as amcl does -->
    <param name="tf_wait" value="0.2"/>               <!-- s to wait for a scan's odometry and laser transforms -->
    <param name="queue_size" value="1000"/>           <!-- scans queued for the SLAM thread; the oldest go beyond -->
    <param name="drain_seconds" value="5.0"/>         <!-- s (wall time) at SIGINT to map the queued scans before the final graph -->
    <param name="exact_covariance_max_nodes" value="20000"/>  <!-- ~relative_covariance with exact: true is refused for a larger component (sparse QR, about 0.6 s at 20,000 nodes; a component no fixed node holds is factored densely, and refused beyond 1,500 nodes; read at each call) -->
    <!-- With a store: where this session starts in the stored map's frame, before it relocalizes. -->
    <param name="start_x" value="0.0"/>
    <param name="start_y" value="0.0"/>
    <param name="start_theta" value="0.0"/>
    <remap from="scan" to="$(arg scan_topic)"/>
  </node>
</launch>
