<?xml version="1.0"?>
<package format="3">
  <name>lifelong_mapping</name>
  <version>0.1.0</version>
  <description>
    Lifelong 2D laser mapping: a pose-graph SLAM with relative uncertainty between any two nodes,
    adaptive local maps, pruning, and topological-metric localization and navigation.
  </description>
  <maintainer email="dev@lifelong-mapping.invalid">lifelong_mapping developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>rosbag</depend>
  <test_depend>rosgraph_msgs</test_depend>
  <depend>eigen</depend>
  <depend>ceres-solver</depend>
  <depend>libopencv-dev</depend>
  <depend>sqlite3</depend>
  <depend>zlib</depend>
  <depend>mrpt2</depend>

  <exec_depend>rviz</exec_depend>
  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
</package>
