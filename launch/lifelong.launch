<!-- One mission of a lifelong run through the nodes: the bag is played into slam_graph_node and
     local_maps_node on the map store, which relocalize against it; at shutdown (Ctrl-C, or the end
     of the bag with required player) the local maps are pruned and the store is saved.
     N missions in a row:  for i in $(seq 50); do roslaunch lifelong_mapping lifelong.launch bag:=$PWD/run.bag store:=$PWD/map.db; done -->
<launch>
  <arg name="bag"/>
  <arg name="store"/>
  <arg name="rate" default="1.0"/>
  <arg name="relocalization" default="true"/>   <!-- false: a mission that cannot relocalize (dropout) -->
  <arg name="epsilon_q_pct" default="0.0"/>   <!-- seed 000 Sec. IV: 0, no occupied cell lost -->
  <arg name="scan_topic" default="/scan"/>  <!-- the bag's scan topic, absolute as `rosbag info` shows it -->
  <arg name="map_frame" default="map"/>          <!-- the robot's frames (REP-105), given to both nodes -->
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <param name="/use_sim_time" value="true"/>  <!-- absolute: roscpp reads only /use_sim_time, also in a namespace -->
  <include file="$(find lifelong_mapping)/launch/slam.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
  <param name="slam_graph_node/relocalization" value="$(arg relocalization)"/>
  <include file="$(find lifelong_mapping)/launch/local_maps.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
  <param name="local_maps_node/prune_at_end" value="true"/>
  <param name="local_maps_node/prune_epsilon_q_pct" value="$(arg epsilon_q_pct)"/>
  <include file="$(find lifelong_mapping)/launch/pruning.launch"/>
  <!-- The mission ends with the bag: the player is required, so roslaunch then stops every node. -->
  <node pkg="rosbag" type="play" name="player" required="true" output="log"
        args="--clock --quiet -r $(arg rate) -d 2 $(arg bag)">
    <remap from="$(arg scan_topic)" to="scan"/>  <!-- into this launch's namespace, where the nodes listen -->
    <remap from="clock" to="/clock"/>  <!-- rosbag names its clock relatively; roscpp's time reads /clock -->
  </node>
</launch>
