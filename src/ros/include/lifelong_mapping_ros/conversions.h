// Conversions between the ROS messages and the core's types. The only place where both meet.
#ifndef LIFELONG_MAPPING_ROS_CONVERSIONS_H_
#define LIFELONG_MAPPING_ROS_CONVERSIONS_H_

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Pose2D.h>
#include <geometry_msgs/TransformStamped.h>
#include <lifelong_mapping/LocalMap.h>
#include <lifelong_mapping/PoseGraph.h>
#include <lifelong_mapping/PoseGraphUpdate.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/LaserScan.h>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/local_maps/local_map.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping/pose_graph/graph_delta.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"
#include "lifelong_mapping/sensor/laser_mount.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace ros_conversions {

geometry_msgs::Pose2D ToPose2D(const geometry::Pose2& pose);
geometry::Pose2 FromPose2D(const geometry_msgs::Pose2D& pose);
geometry_msgs::Pose ToPose(const geometry::Pose2& pose);
// Projects a 3D pose onto the plane (yaw only).
geometry::Pose2 FromPose(const geometry_msgs::Pose& pose);
geometry_msgs::Transform ToTransform(const geometry::Pose2& pose);
geometry::Pose2 FromTransform(const geometry_msgs::Transform& transform);
// A laser's mount from the transform base ← laser (sensor::PlanarMount: upside down is mirrored,
// tilted is refused with std::invalid_argument naming `frame`).
sensor::LaserMount LaserMountFromTransform(const geometry_msgs::Transform& transform, const std::string& frame);

// ROS time from seconds, clamped to ROS's valid range (stamps of 0 become 1 ns).
ros::Time ToRosTime(double seconds);

// The scan fields only; sensor_pose and odometry are not part of the message.
sensor_msgs::LaserScan ToLaserScanMsg(const sensor::LaserScan& scan, const std::string& frame_id);
sensor::LaserScan FromLaserScanMsg(const sensor_msgs::LaserScan& msg);

nav_msgs::Odometry ToOdometryMsg(double stamp, const geometry::Pose2& pose, double v, double w,
                                 const std::string& odom_frame, const std::string& base_frame);

lifelong_mapping::PoseGraph ToPoseGraphMsg(const pose_graph::PoseGraph& graph, const std::string& frame_id,
                                           const ros::Time& stamp);
pose_graph::PoseGraph FromPoseGraphMsg(const lifelong_mapping::PoseGraph& msg);
// A graph delta (pose_graph/graph_delta.h) as ~graph_updates sends it, and back; a whole graph
// from ~get_graph as the full delta a replica is reset to.
lifelong_mapping::PoseGraphUpdate ToPoseGraphUpdateMsg(const pose_graph::GraphDelta& delta, const std::string& frame_id,
                                                       const ros::Time& stamp, bool is_final);
pose_graph::GraphDelta FromPoseGraphUpdateMsg(const lifelong_mapping::PoseGraphUpdate& msg);
pose_graph::GraphDelta WholeGraphDelta(const lifelong_mapping::PoseGraph& graph, uint64_t origin, uint64_t revision);

// A local map with its anchor's current pose and uncertainty; the cells (lossless, compressed)
// only when `with_cells`.
lifelong_mapping::LocalMap ToLocalMapMsg(const local_maps::LocalMap& map, const geometry::Pose2& anchor_pose,
                                         double uncertainty, bool with_cells);
// Back to the core type from the cell data; throws std::runtime_error when it is missing or corrupt.
local_maps::LocalMap FromLocalMapMsg(const lifelong_mapping::LocalMap& msg, const local_maps::LocalMapOptions& options);

nav_msgs::OccupancyGrid ToOccupancyGridMsg(const local_maps::RenderedGrid& grid, const std::string& frame_id,
                                           const ros::Time& stamp);

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_CONVERSIONS_H_
