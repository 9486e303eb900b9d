<!-- Playback of a recorded run: roslaunch lifelong_mapping bag.launch bag:=/path/run.bag [rate:=1] [rviz:=true]
     The bag holds /scan, /tf (odom -> base_link) and /tf_static (base_link -> laser), as tools/*_to_bag write them. -->
<launch>
  <arg name="bag"/>
  <arg name="rate" default="1.0"/>
  <arg name="start_delay" default="2.0"/>
  <arg name="rviz" default="false"/>
  <arg name="store" default=""/>  <!-- a map store to continue: loaded at start, saved on shutdown -->
  <arg name="config" default="$(find lifelong_mapping)/config/slam.yaml"/>
  <arg name="scan_topic" default="/scan"/>  <!-- the bag's scan topic, absolute as `rosbag info` shows it -->
  <arg name="map_frame" default="map"/>          <!-- the robot's frames (REP-105), given to both nodes -->
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <param name="/use_sim_time" value="true"/>  <!-- absolute: roscpp reads only /use_sim_time, also in a namespace -->
  <include file="$(find lifelong_mapping)/launch/slam.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
  <include file="$(find lifelong_mapping)/launch/local_maps.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
  <include file="$(find lifelong_mapping)/launch/pruning.launch"/>
  <node pkg="rosbag" type="play" name="player" output="log"
        args="--clock --quiet -r $(arg rate) -d $(arg start_delay) $(arg bag)">
    <remap from="$(arg scan_topic)" to="scan"/>  <!-- into this launch's namespace, where the nodes listen -->
    <remap from="clock" to="/clock"/>  <!-- rosbag names its clock relatively; roscpp's time reads /clock -->
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find lifelong_mapping)/rviz/lifelong_mapping.rviz -f $(arg map_frame)"/>
</launch>
