<!-- On a robot: a laser on scan_topic and odometry as TF odom -> base_link (REP-105). -->
<launch>
  <arg name="scan_topic" default="scan"/>
  <arg name="rviz" default="false"/>
  <arg name="store" default=""/>  <!-- a map store to continue: loaded at start, saved on shutdown -->
  <param name="use_sim_time" value="false"/>
  <include file="$(find lifelong_mapping)/launch/slam.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
  </include>
  <include file="$(find lifelong_mapping)/launch/local_maps.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
  </include>
  <include file="$(find lifelong_mapping)/launch/pruning.launch"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find lifelong_mapping)/rviz/lifelong_mapping.rviz"/>
</launch>
