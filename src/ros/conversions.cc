#include "lifelong_mapping_ros/conversions.h"

#include <Eigen/Geometry>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <limits>

namespace lifelong_mapping {
namespace ros_conversions {

geometry_msgs::Pose2D ToPose2D(const geometry::Pose2& pose) {
  geometry_msgs::Pose2D msg;
  msg.x = pose.x;
  msg.y = pose.y;
  msg.theta = pose.theta;
  return msg;
}

geometry::Pose2 FromPose2D(const geometry_msgs::Pose2D& pose) { return {pose.x, pose.y, pose.theta}; }

namespace {
double YawOf(double x, double y, double z, double w) {
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}
}  // namespace

geometry_msgs::Pose ToPose(const geometry::Pose2& pose) {
  geometry_msgs::Pose msg;
  msg.position.x = pose.x;
  msg.position.y = pose.y;
  msg.orientation.z = std::sin(pose.theta / 2.0);
  msg.orientation.w = std::cos(pose.theta / 2.0);
  return msg;
}

geometry::Pose2 FromPose(const geometry_msgs::Pose& pose) {
  const auto& q = pose.orientation;
  return {pose.position.x, pose.position.y, YawOf(q.x, q.y, q.z, q.w)};
}

geometry_msgs::Transform ToTransform(const geometry::Pose2& pose) {
  geometry_msgs::Transform msg;
  msg.translation.x = pose.x;
  msg.translation.y = pose.y;
  msg.rotation.z = std::sin(pose.theta / 2.0);
  msg.rotation.w = std::cos(pose.theta / 2.0);
  return msg;
}

geometry::Pose2 FromTransform(const geometry_msgs::Transform& t) {
  const auto& q = t.rotation;
  return {t.translation.x, t.translation.y, YawOf(q.x, q.y, q.z, q.w)};
}

sensor::LaserMount LaserMountFromTransform(const geometry_msgs::Transform& t, const std::string& frame) {
  const Eigen::Quaterniond q(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z);
  if (!(q.norm() > 1e-9)) throw std::invalid_argument("laser frame '" + frame + "': its transform has a zero quaternion");
  return sensor::PlanarMount(q.normalized().toRotationMatrix(), {t.translation.x, t.translation.y, t.translation.z}, frame);
}

ros::Time ToRosTime(double seconds) {
  if (!(seconds > 1e-9)) return ros::Time(0, 1);
  if (seconds > static_cast<double>(std::numeric_limits<uint32_t>::max())) {
    return ros::Time(std::numeric_limits<uint32_t>::max(), 0);
  }
  return ros::Time(seconds);
}

sensor_msgs::LaserScan ToLaserScanMsg(const sensor::LaserScan& scan, const std::string& frame_id) {
  sensor_msgs::LaserScan msg;
  msg.header.stamp = ToRosTime(scan.stamp);
  msg.header.frame_id = frame_id;
  msg.angle_min = scan.angle_min;
  msg.angle_increment = scan.angle_increment;
  msg.angle_max = scan.angle_min + scan.angle_increment * static_cast<float>(scan.ranges.empty() ? 0 : scan.ranges.size() - 1);
  msg.range_min = scan.range_min;
  msg.range_max = scan.range_max;
  msg.ranges = scan.ranges;
  return msg;
}

sensor::LaserScan FromLaserScanMsg(const sensor_msgs::LaserScan& msg) {
  sensor::LaserScan scan;
  scan.stamp = msg.header.stamp.toSec();
  scan.frame_id = msg.header.frame_id;
  scan.angle_min = msg.angle_min;
  scan.angle_increment = msg.angle_increment;
  scan.range_min = msg.range_min;
  scan.range_max = msg.range_max;
  scan.ranges = msg.ranges;
  return scan;
}

nav_msgs::Odometry ToOdometryMsg(double stamp, const geometry::Pose2& pose, double v, double w,
                                 const std::string& odom_frame, const std::string& base_frame) {
  nav_msgs::Odometry msg;
  msg.header.stamp = ToRosTime(stamp);
  msg.header.frame_id = odom_frame;
  msg.child_frame_id = base_frame;
  msg.pose.pose = ToPose(pose);
  msg.twist.twist.linear.x = v;
  msg.twist.twist.angular.z = w;
  return msg;
}

namespace {

// Every element of `from` converted by `convert`, in order.
template <typename From, typename Convert>
auto ConvertAll(const std::vector<From>& from, Convert convert) {
  std::vector<decltype(convert(from.front()))> to;
  to.reserve(from.size());
  for (const From& element : from) to.push_back(convert(element));
  return to;
}

lifelong_mapping::PoseGraphNode ToNodeMsg(const pose_graph::Node& node) {
  lifelong_mapping::PoseGraphNode n;
  n.id = node.id;
  n.session = node.session;
  n.stamp = ToRosTime(node.stamp);
  n.pose = ToPose2D(node.pose);
  n.fixed = node.fixed;
  return n;
}

pose_graph::Node FromNodeMsg(const lifelong_mapping::PoseGraphNode& n) {
  pose_graph::Node node;
  node.id = n.id;
  node.session = n.session;
  node.stamp = n.stamp.toSec();
  node.pose = FromPose2D(n.pose);
  node.fixed = n.fixed;
  return node;
}

lifelong_mapping::PoseGraphEdge ToEdgeMsg(const pose_graph::Edge& edge) {
  lifelong_mapping::PoseGraphEdge e;
  e.from_id = edge.from;
  e.to_id = edge.to;
  e.relative_pose = ToPose2D(edge.measurement);
  const Eigen::Matrix3d cov = edge.Covariance();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) e.covariance[3 * r + c] = cov(r, c);
  e.type = static_cast<uint8_t>(edge.type);
  return e;
}

pose_graph::Edge FromEdgeMsg(const lifelong_mapping::PoseGraphEdge& e) {
  pose_graph::Edge edge;
  edge.from = e.from_id;
  edge.to = e.to_id;
  edge.measurement = FromPose2D(e.relative_pose);
  Eigen::Matrix3d cov;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) cov(r, c) = e.covariance[3 * r + c];
  edge.information = cov.inverse();
  edge.information = 0.5 * (edge.information + edge.information.transpose());
  edge.type = static_cast<pose_graph::EdgeType>(e.type);
  return edge;
}

}  // namespace

lifelong_mapping::PoseGraph ToPoseGraphMsg(const pose_graph::PoseGraph& graph, const std::string& frame_id,
                                           const ros::Time& stamp) {
  lifelong_mapping::PoseGraph msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp = stamp;
  // In the order the graph added them, so that the graph rebuilt from the message numbers its
  // nodes as this one does (a replica reset from ~get_graph then applies later deltas as they are).
  msg.nodes.reserve(graph.NumNodes());
  for (uint32_t n = 0; n < graph.NumNodes(); ++n) msg.nodes.push_back(ToNodeMsg(graph.node(graph.IdOf(n))));
  msg.edges = ConvertAll(graph.edges(), ToEdgeMsg);
  return msg;
}

pose_graph::PoseGraph FromPoseGraphMsg(const lifelong_mapping::PoseGraph& msg) {
  pose_graph::PoseGraph graph;
  for (const auto& n : msg.nodes) graph.RestoreNode(FromNodeMsg(n));
  for (const auto& e : msg.edges) graph.AddEdge(FromEdgeMsg(e));
  return graph;
}

lifelong_mapping::PoseGraphUpdate ToPoseGraphUpdateMsg(const pose_graph::GraphDelta& delta, const std::string& frame_id,
                                                       const ros::Time& stamp, bool is_final) {
  lifelong_mapping::PoseGraphUpdate msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp = stamp;
  msg.origin = delta.origin;
  msg.revision = delta.revision;
  msg.full = delta.full;
  msg.is_final = is_final;
  msg.nodes = ConvertAll(delta.nodes, ToNodeMsg);
  msg.edges = ConvertAll(delta.edges, ToEdgeMsg);
  msg.moved = ConvertAll(delta.moved, ToNodeMsg);
  return msg;
}

pose_graph::GraphDelta FromPoseGraphUpdateMsg(const lifelong_mapping::PoseGraphUpdate& msg) {
  pose_graph::GraphDelta delta;
  delta.origin = msg.origin;
  delta.revision = msg.revision;
  delta.full = msg.full;
  delta.nodes = ConvertAll(msg.nodes, FromNodeMsg);
  delta.edges = ConvertAll(msg.edges, FromEdgeMsg);
  delta.moved = ConvertAll(msg.moved, FromNodeMsg);
  return delta;
}

pose_graph::GraphDelta WholeGraphDelta(const lifelong_mapping::PoseGraph& graph, uint64_t origin, uint64_t revision) {
  pose_graph::GraphDelta delta;
  delta.origin = origin;
  delta.revision = revision;
  delta.full = true;
  delta.nodes = ConvertAll(graph.nodes, FromNodeMsg);
  delta.edges = ConvertAll(graph.edges, FromEdgeMsg);
  return delta;
}

lifelong_mapping::LocalMap ToLocalMapMsg(const local_maps::LocalMap& map, const geometry::Pose2& anchor_pose,
                                         double uncertainty, bool with_cells) {
  lifelong_mapping::LocalMap msg;
  msg.id = map.id();
  msg.anchor_id = map.anchor();
  msg.session = map.session();
  msg.created = ToRosTime(map.created_stamp());
  msg.version = map.version();
  msg.anchor_pose = ToPose2D(anchor_pose);
  msg.uncertainty = uncertainty;
  msg.resolution = static_cast<float>(map.resolution());
  msg.width = static_cast<uint32_t>(map.width());
  msg.height = static_cast<uint32_t>(map.height());
  msg.frame_in_anchor = ToPose2D(map.frame_in_anchor());
  msg.origin.x = map.origin().x();
  msg.origin.y = map.origin().y();
  const local_maps::LocalMap::StateCounts counts = map.CountStates();  // one decode of a packed map
  msg.occupied_cells = static_cast<uint32_t>(counts.occupied);
  msg.free_cells = static_cast<uint32_t>(counts.free);
  if (with_cells) msg.data = map.Serialize();
  return msg;
}

local_maps::LocalMap FromLocalMapMsg(const lifelong_mapping::LocalMap& msg, const local_maps::LocalMapOptions& options) {
  if (msg.data.empty()) {
    throw std::runtime_error("local map " + std::to_string(msg.id) + " carries no cell data (ask with with_cells: true)");
  }
  return local_maps::LocalMap::Deserialize(msg.data, options);
}

nav_msgs::OccupancyGrid ToOccupancyGridMsg(const local_maps::RenderedGrid& grid, const std::string& frame_id,
                                           const ros::Time& stamp) {
  nav_msgs::OccupancyGrid msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp = stamp;
  msg.info.map_load_time = stamp;
  msg.info.resolution = static_cast<float>(grid.resolution);
  msg.info.width = static_cast<uint32_t>(grid.width());
  msg.info.height = static_cast<uint32_t>(grid.height());
  msg.info.origin.position.x = grid.origin.x();
  msg.info.origin.position.y = grid.origin.y();
  msg.info.origin.orientation.w = 1.0;
  msg.data = grid.ToOccupancyData();
  return msg;
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
