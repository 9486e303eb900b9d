cmake_minimum_required(VERSION 3.16)
project(lifelong_mapping CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

set(ROS_DEPS roscpp std_msgs geometry_msgs sensor_msgs nav_msgs visualization_msgs tf2 tf2_ros tf2_msgs rosbag)
find_package(catkin REQUIRED COMPONENTS ${ROS_DEPS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(BZip2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)  # the map store's row checksums (crc32)
find_package(mrpt-obs QUIET)

add_message_files(FILES PoseGraphNode.msg PoseGraphEdge.msg PoseGraph.msg PoseGraphUpdate.msg LocalMap.msg PruningResult.msg)
add_service_files(FILES RelativeCovariance.srv SaveMap.srv GetLocalMaps.srv RemoveLocalMaps.srv RenderLocalMaps.srv PruneLocalMaps.srv SaveStore.srv OptimizeGraph.srv GetPoseGraph.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs nav_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES lifelong_mapping_core
  CATKIN_DEPENDS ${ROS_DEPS} message_runtime)

# Where the shared datasets live (tests and benchmarks skip cleanly when it is absent).
get_filename_component(LM_PACKAGE_XML "${CMAKE_CURRENT_SOURCE_DIR}/package.xml" REALPATH)
get_filename_component(LM_REAL_SOURCE_DIR "${LM_PACKAGE_XML}" DIRECTORY)
get_filename_component(LM_SHARED_DIR "${LM_REAL_SOURCE_DIR}/../shared" ABSOLUTE)

# ---- core library: no ROS headers -------------------------------------------------------------
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cc)
add_library(lifelong_mapping_core ${CORE_SOURCES})
target_include_directories(lifelong_mapping_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(lifelong_mapping_core PUBLIC Ceres::ceres ${OpenCV_LIBS} BZip2::BZip2 SQLite::SQLite3 ZLIB::ZLIB)
target_compile_definitions(lifelong_mapping_core PUBLIC LM_DEFAULT_SHARED_DIR="${LM_SHARED_DIR}")

# MRPT rawlog reading (Debian's libmrpt-obs-dev) in its own small library.
if(mrpt-obs_FOUND)
  add_library(lifelong_mapping_mrpt src/mrpt/rawlog_reader.cc)
  target_include_directories(lifelong_mapping_mrpt PUBLIC include)
  target_link_libraries(lifelong_mapping_mrpt PUBLIC lifelong_mapping_core mrpt::obs)
endif()

# ---- ROS layer ------------------------------------------------------------------------------
include_directories(include ${catkin_INCLUDE_DIRS})
add_library(lifelong_mapping_ros src/ros/conversions.cc src/ros/bag_scan_reader.cc src/ros/scan_bag_writer.cc
  src/ros/scan_input.cc src/ros/huge_page_malloc.cc src/ros/shutdown_request.cc src/ros/graph_follower.cc
  src/ros/node_paths.cc)
target_include_directories(lifelong_mapping_ros PUBLIC src/ros/include)
target_link_libraries(lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
add_dependencies(lifelong_mapping_ros ${PROJECT_NAME}_generate_messages_cpp)

add_executable(slam_graph_node src/nodes/slam_graph_node.cc)
target_link_libraries(slam_graph_node lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
add_executable(local_maps_node src/nodes/local_maps_node.cc)
target_link_libraries(local_maps_node lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
add_executable(pruning_node src/nodes/pruning_node.cc)
target_link_libraries(pruning_node lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})

# ---- tools ------------------------------------------------------------------------------
add_executable(carmen_to_bag tools/carmen_to_bag.cc)
target_link_libraries(carmen_to_bag lifelong_mapping_ros ${catkin_LIBRARIES})
add_executable(offline_slam tools/offline_slam.cc)
target_link_libraries(offline_slam lifelong_mapping_ros lifelong_mapping_core yaml-cpp ${catkin_LIBRARIES})
add_executable(lifelong_missions tools/lifelong_missions.cc)
target_link_libraries(lifelong_missions lifelong_mapping_ros lifelong_mapping_core yaml-cpp ${catkin_LIBRARIES})
add_executable(lifelong_report tools/lifelong_report.cc)
target_link_libraries(lifelong_report lifelong_mapping_core yaml-cpp)
add_executable(store_info tools/store_info.cc)
target_link_libraries(store_info lifelong_mapping_core)
add_executable(eval_relations tools/eval_relations.cc)
target_link_libraries(eval_relations lifelong_mapping_core)
add_executable(bench_maps tools/bench_maps.cc)
target_link_libraries(bench_maps lifelong_mapping_core)
add_executable(bench_graph tools/bench_graph.cc)
target_link_libraries(bench_graph lifelong_mapping_core)
add_executable(bench_graph_messages tools/bench_graph_messages.cc)
target_link_libraries(bench_graph_messages lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
if(mrpt-obs_FOUND)
  add_executable(rawlog_to_bag tools/rawlog_to_bag.cc)
  target_link_libraries(rawlog_to_bag lifelong_mapping_mrpt lifelong_mapping_ros ${catkin_LIBRARIES})
  target_link_libraries(offline_slam lifelong_mapping_mrpt)
  target_compile_definitions(offline_slam PRIVATE LM_HAVE_MRPT=1)
  target_link_libraries(lifelong_missions lifelong_mapping_mrpt)
  target_compile_definitions(lifelong_missions PRIVATE LM_HAVE_MRPT=1)
  add_executable(carmen_to_rawlog tools/carmen_to_rawlog.cc)
  target_link_libraries(carmen_to_rawlog lifelong_mapping_mrpt)
endif()

install(TARGETS slam_graph_node local_maps_node pruning_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---- tests ------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The node tests play a bag converted from mrpt-common's rawlog, and core tests read real scans
  # through MRPT: without it they would be left out, not skipped.
  if(NOT mrpt-obs_FOUND)
    message(FATAL_ERROR "the tests need MRPT's libmrpt-obs-dev and mrpt-common (make test installs them); "
                        "configure with -DCATKIN_ENABLE_TESTING=OFF to build without tests")
  endif()
  file(GLOB CORE_TESTS CONFIGURE_DEPENDS test/core/*_test.cc)
  catkin_add_gtest(core_tests ${CORE_TESTS})
  target_link_libraries(core_tests lifelong_mapping_core yaml-cpp gtest_main)
  target_compile_definitions(core_tests PRIVATE LM_SOURCE_DIR="${LM_REAL_SOURCE_DIR}")
  target_link_libraries(core_tests lifelong_mapping_mrpt)
  target_compile_definitions(core_tests PRIVATE LM_HAVE_MRPT=1)
  # The offline tools, run as a user runs them.
  file(GLOB TOOLS_TESTS CONFIGURE_DEPENDS test/tools/*_test.cc)
  catkin_add_gtest(tools_tests ${TOOLS_TESTS})
  target_link_libraries(tools_tests lifelong_mapping_core gtest_main)
  target_compile_definitions(tools_tests PRIVATE LM_SOURCE_DIR="${LM_REAL_SOURCE_DIR}"
                             LM_LIFELONG_MISSIONS="$<TARGET_FILE:lifelong_missions>"
                             LM_LIFELONG_REPORT="$<TARGET_FILE:lifelong_report>")
  add_dependencies(tools_tests lifelong_missions lifelong_report)
  # The ROS adapters' conversions that need no master.
  file(GLOB ROS_TESTS CONFIGURE_DEPENDS test/ros/*_test.cc)
  catkin_add_gtest(ros_conversions_test ${ROS_TESTS})
  target_link_libraries(ros_conversions_test lifelong_mapping_ros gtest_main)
  # The real bag the node tests play: Debian mrpt-common's SENA log, converted at build time.
  set(LM_SENA_RAWLOG "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog")
  set(LM_SENA_BAG "${CMAKE_CURRENT_BINARY_DIR}/test_data/sena.bag")
  add_custom_command(OUTPUT ${LM_SENA_BAG}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/test_data
    COMMAND rawlog_to_bag ${LM_SENA_RAWLOG} ${LM_SENA_BAG}
    DEPENDS rawlog_to_bag COMMENT "Converting the mrpt-common SENA rawlog into a test bag")
  add_custom_target(lifelong_mapping_test_bags DEPENDS ${LM_SENA_BAG})
  catkin_add_executable_with_gtest(slam_graph_node_test test/nodes/slam_graph_node_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(slam_graph_node_test lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
  add_dependencies(slam_graph_node_test slam_graph_node lifelong_mapping_test_bags ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/slam_graph_node.test ARGS bag:=${LM_SENA_BAG} DEPENDENCIES slam_graph_node_test)
  catkin_add_executable_with_gtest(local_maps_node_test test/nodes/local_maps_node_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(local_maps_node_test lifelong_mapping_ros ${catkin_LIBRARIES})
  add_dependencies(local_maps_node_test local_maps_node slam_graph_node lifelong_mapping_test_bags ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/local_maps_node.test ARGS bag:=${LM_SENA_BAG} DEPENDENCIES local_maps_node_test)
  catkin_add_executable_with_gtest(pruning_node_test test/nodes/pruning_node_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(pruning_node_test ${catkin_LIBRARIES})
  add_dependencies(pruning_node_test pruning_node local_maps_node slam_graph_node lifelong_mapping_test_bags ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/pruning_node.test ARGS bag:=${LM_SENA_BAG} DEPENDENCIES pruning_node_test)
  catkin_add_executable_with_gtest(pruning_node_unplaced_test test/nodes/pruning_node_unplaced_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(pruning_node_unplaced_test lifelong_mapping_ros ${catkin_LIBRARIES})
  add_dependencies(pruning_node_unplaced_test pruning_node ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/pruning_node_unplaced.test DEPENDENCIES pruning_node_unplaced_test)
  catkin_add_executable_with_gtest(node_parameters_test test/nodes/node_parameters_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(node_parameters_test lifelong_mapping_ros ${catkin_LIBRARIES})
  add_rostest(test/nodes/node_parameters.test DEPENDENCIES node_parameters_test)
  catkin_add_executable_with_gtest(node_defaults_test test/nodes/node_defaults_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(node_defaults_test yaml-cpp ${catkin_LIBRARIES})
  target_compile_definitions(node_defaults_test PRIVATE LM_SOURCE_DIR="${LM_REAL_SOURCE_DIR}")
  add_dependencies(node_defaults_test slam_graph_node local_maps_node pruning_node)
  add_rostest(test/nodes/node_defaults.test DEPENDENCIES node_defaults_test)
  catkin_add_executable_with_gtest(two_missions_test test/nodes/two_missions_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(two_missions_test lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
  add_dependencies(two_missions_test pruning_node local_maps_node slam_graph_node lifelong_mapping_test_bags ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/two_missions.test ARGS bag:=${LM_SENA_BAG} DEPENDENCIES two_missions_test)
  catkin_add_executable_with_gtest(lifelong_launch_test test/nodes/lifelong_launch_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(lifelong_launch_test lifelong_mapping_core ${catkin_LIBRARIES})
  add_dependencies(lifelong_launch_test pruning_node local_maps_node slam_graph_node lifelong_mapping_test_bags)
  add_rostest(test/nodes/lifelong_launch.test ARGS bag:=${LM_SENA_BAG} DEPENDENCIES lifelong_launch_test)
  catkin_add_executable_with_gtest(slam_restart_test test/nodes/slam_restart_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(slam_restart_test lifelong_mapping_ros lifelong_mapping_core ${catkin_LIBRARIES})
  add_dependencies(slam_restart_test local_maps_node ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/slam_restart.test DEPENDENCIES slam_restart_test)
  catkin_add_executable_with_gtest(autosave_test test/nodes/autosave_test.cc EXCLUDE_FROM_ALL)
  target_link_libraries(autosave_test lifelong_mapping_core ${catkin_LIBRARIES})
  add_dependencies(autosave_test local_maps_node slam_graph_node lifelong_mapping_test_bags ${PROJECT_NAME}_generate_messages_cpp)
  add_rostest(test/nodes/autosave.test ARGS bag:=${LM_SENA_BAG} DEPENDENCIES autosave_test)
endif()
