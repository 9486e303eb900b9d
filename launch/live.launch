<!-- On a robot: a laser on scan_topic and odometry as TF odom -> base_link (REP-105). -->
<launch>
  <arg name="scan_topic" default="scan"/>
  <arg name="rviz" default="false"/>
  <arg name="store" default=""/>  <!-- a map store to continue: loaded at start, saved on shutdown -->
  <arg name="map_frame" default="map"/>          <!-- the robot's frames (REP-105), given to both nodes -->
  <arg name="odom_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <!-- false on a robot (and after a bag played on the same roscore set it true); true in a
       simulator that publishes /clock (Gazebo). -->
  <arg name="use_sim_time" default="false"/>
  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <include file="$(find lifelong_mapping)/launch/slam.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="odom_frame" value="$(arg odom_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
  <include file="$(find lifelong_mapping)/launch/local_maps.launch">
    <arg name="store" value="$(arg store)"/>
    <arg name="scan_topic" value="$(arg scan_topic)"/>
    <arg name="map_frame" value="$(arg map_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
  </include>
  <include file="$(find lifelong_mapping)/launch/pruning.launch"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find lifelong_mapping)/rviz/lifelong_mapping.rviz -f $(arg map_frame)"/>
</launch>
