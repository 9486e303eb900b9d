// The ROS adapters' message conversions that need no ROS master: a laser mount from a TF
// transform (level, upside down, tilted), and a pose graph through its message and back (the
// fixed flags as they were, a merged island's released gauge included; every edge type, its
// measurement and information), and bags written and read
// back, with odometry from /odom or from /tf; the nodes' user paths made absolute.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lifelong_mapping_ros/bag_scan_reader.h"
#include "lifelong_mapping_ros/conversions.h"
#include "lifelong_mapping_ros/node_paths.h"
#include "lifelong_mapping_ros/scan_bag_writer.h"
#include "../core/temp_dir.h"

namespace lifelong_mapping {
namespace ros_conversions {
namespace {

geometry_msgs::Transform Rotation(double x, double y, double z, double w) {
  geometry_msgs::Transform t;
  t.translation.x = 0.1;
  t.translation.z = 0.4;
  t.rotation.x = x, t.rotation.y = y, t.rotation.z = z, t.rotation.w = w;
  return t;
}

TEST(RosConversions, ALaserMountFromTfIsLevelUpsideDownOrRefused) {
  const sensor::LaserMount level = LaserMountFromTransform(Rotation(0, 0, std::sin(0.25), std::cos(0.25)), "laser");
  EXPECT_FALSE(level.upside_down);
  EXPECT_NEAR(level.pose.theta, 0.5, 1e-12);
  EXPECT_NEAR(level.pose.x, 0.1, 1e-12);
  // Rolled over about x (q = (1, 0, 0, 0)): hung upside down, facing forward.
  const sensor::LaserMount flipped = LaserMountFromTransform(Rotation(1, 0, 0, 0), "laser");
  EXPECT_TRUE(flipped.upside_down);
  EXPECT_NEAR(flipped.pose.theta, 0.0, 1e-12);
  // Its beam at +30° in its own frame lies at -30° in base_link.
  sensor::LaserScan scan;
  scan.angle_min = static_cast<float>(M_PI / 6);
  scan.angle_increment = 0.01f;
  scan.range_max = 10.0f;
  scan.ranges = {2.0f};
  sensor::ApplyMount(flipped, &scan);
  const auto points = sensor::ScanToRobotFramePoints(scan, 10.0);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_NEAR(points[0].x(), 0.1 + 2.0 * std::cos(M_PI / 6), 1e-5);
  EXPECT_NEAR(points[0].y(), -2.0 * std::sin(M_PI / 6), 1e-5);
  // Pitched 45° down: refused, naming the frame.
  EXPECT_THROW(LaserMountFromTransform(Rotation(0, std::sin(M_PI / 8), 0, std::cos(M_PI / 8)), "laser"), std::invalid_argument);
  EXPECT_THROW(LaserMountFromTransform(Rotation(0, 0, 0, 0), "laser"), std::invalid_argument);
}

TEST(RosConversions, AGraphMessageKeepsNodesEdgesAndFixedFlagsAsTheyWere) {
  pose_graph::PoseGraph graph;
  for (int i = 0; i < 3; ++i) {
    pose_graph::Node node;
    node.id = 10 + i;
    node.pose = geometry::Pose2(i, 0.5 * i, 0.1 * i);
    node.session = 2 * i;
    node.stamp = 1137834225.71 + 0.25 * i;  // a real log's epoch: the message's ros::Time keeps it
    graph.AddNode(node);
  }
  graph.mutable_node(10).fixed = false;  // released when its island merged into another component
  graph.mutable_node(12).fixed = true;
  // One edge of each type, each with an information matrix of its own (correlated terms too):
  // the message carries covariances, so the information comes back through two inversions.
  const pose_graph::EdgeType types[] = {pose_graph::EdgeType::kOdometry,     pose_graph::EdgeType::kScanMatch,
                                        pose_graph::EdgeType::kLoopClosure,  pose_graph::EdgeType::kPrior,
                                        pose_graph::EdgeType::kReducedChain, pose_graph::EdgeType::kReducedLoop};
  for (int k = 0; k < 6; ++k) {
    pose_graph::Edge edge;
    edge.from = 10 + k % 3;
    edge.to = 10 + (k + 1) % 3;
    edge.measurement = geometry::Pose2(0.5 + k, -0.25 * k, 0.05 * k - 0.1);
    Eigen::Matrix3d a;
    a << 1.0 + k, 0.1, 0.0, 0.2 * k, 2.0, 0.3, 0.0, -0.1, 0.5 + 0.1 * k;
    edge.information = a * a.transpose() + Eigen::Matrix3d::Identity() * 10.0 * (k + 1);
    edge.type = types[k];
    graph.AddEdge(edge);
  }
  const pose_graph::PoseGraph back = FromPoseGraphMsg(ToPoseGraphMsg(graph, "map", ros::Time(5.0)));
  EXPECT_FALSE(back.node(10).fixed);
  EXPECT_FALSE(back.node(11).fixed);
  EXPECT_TRUE(back.node(12).fixed);
  for (const auto& [id, node] : graph.nodes()) {
    EXPECT_NEAR(back.node(id).pose.x, node.pose.x, 1e-12) << id;
    EXPECT_NEAR(back.node(id).pose.y, node.pose.y, 1e-12) << id;
    EXPECT_NEAR(back.node(id).pose.theta, node.pose.theta, 1e-12) << id;
    EXPECT_EQ(back.node(id).session, node.session) << id;
    EXPECT_NEAR(back.node(id).stamp, node.stamp, 1e-6) << id;
  }
  ASSERT_EQ(back.edges().size(), graph.edges().size());
  for (size_t k = 0; k < graph.edges().size(); ++k) {
    const pose_graph::Edge &in = graph.edges()[k], &out = back.edges()[k];
    EXPECT_EQ(out.type, in.type) << "edge " << k;
    EXPECT_EQ(out.from, in.from) << "edge " << k;
    EXPECT_EQ(out.to, in.to) << "edge " << k;
    EXPECT_NEAR((out.measurement.vector() - in.measurement.vector()).norm(), 0.0, 1e-12) << "edge " << k;
    EXPECT_LT((out.information - in.information).norm(), 1e-9 * in.information.norm()) << "edge " << k;
  }
}

// Ten scans along a line, odometry 0.1 m apart, each with ranges of its own.
std::vector<sensor::LaserScan> LineOfScans() {
  std::vector<sensor::LaserScan> scans(10);
  for (size_t i = 0; i < scans.size(); ++i) {
    sensor::LaserScan& scan = scans[i];
    scan.stamp = 100.0 + 0.1 * static_cast<double>(i);
    scan.angle_min = -1.0f, scan.angle_increment = 0.1f;
    scan.range_min = 0.1f, scan.range_max = 30.0f;
    for (int k = 0; k < 21; ++k) scan.ranges.push_back(3.0f + 0.01f * static_cast<float>(i) + 0.001f * static_cast<float>(k));
    scan.sensor_pose = geometry::Pose2(0.2, 0.0, 0.0);
    scan.odometry = geometry::Pose2(0.1 * static_cast<double>(i), 0.03 * static_cast<double>(i), 0.02 * static_cast<double>(i));
    scan.has_odometry = true;
  }
  return scans;
}

// A converted bag is read back with each scan's odometry; a bag without /odom (a robot that
// publishes odometry as TF only) gives the same odometry from /tf; a log with no valid scan
// leaves no bag, nor a partial one.
TEST(RosConversions, BagsAreReadWithOdometryFromOdomOrFromTf) {
  const testing_files::ScopedTempDir temp_dir("lm_bag_test_");
  const std::string dir = temp_dir.path().string();
  ConverterArgs args;
  args.output = dir + "/full.bag";
  size_t skipped = 0;
  const std::vector<sensor::LaserScan> scans = LineOfScans();
  ASSERT_EQ(WriteScanBag(scans, args, "test", &skipped), 10);
  EXPECT_FALSE(std::filesystem::exists(args.output + ".part"));
  // The same bag without /odom.
  {
    rosbag::Bag full(args.output, rosbag::bagmode::Read), tf_only(dir + "/tf_only.bag", rosbag::bagmode::Write);
    for (const rosbag::MessageInstance& m : rosbag::View(full, rosbag::TopicQuery({"/scan", "/tf", "/tf_static"}))) {
      tf_only.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    }
  }
  for (const std::string& name : {std::string("/full.bag"), std::string("/tf_only.bag")}) {
    std::vector<std::string> warnings;
    const std::vector<sensor::LaserScan> back = ReadBagScans(dir + name, BagScanReaderOptions{}, &warnings);
    ASSERT_EQ(back.size(), scans.size()) << name << (warnings.empty() ? "" : ": " + warnings.front());
    for (size_t i = 0; i < scans.size(); ++i) {
      EXPECT_NEAR(back[i].stamp, scans[i].stamp, 1e-6) << name << " scan " << i;
      EXPECT_NEAR(back[i].odometry.x, scans[i].odometry.x, 1e-9) << name << " scan " << i;
      EXPECT_NEAR(back[i].odometry.y, scans[i].odometry.y, 1e-9) << name << " scan " << i;
      EXPECT_NEAR(back[i].odometry.theta, scans[i].odometry.theta, 1e-9) << name << " scan " << i;
      EXPECT_NEAR(back[i].sensor_pose.x, 0.2, 1e-9) << name;
      EXPECT_FLOAT_EQ(back[i].angle_min, scans[i].angle_min) << name << " scan " << i;
      EXPECT_FLOAT_EQ(back[i].angle_increment, scans[i].angle_increment) << name << " scan " << i;
      EXPECT_EQ(back[i].ranges, scans[i].ranges) << name << " scan " << i;
    }
  }
  // No valid scan (every range NaN): exit status 2, and no bag under either name.
  std::vector<sensor::LaserScan> invalid = scans;
  for (auto& scan : invalid) scan.ranges.assign(21, std::numeric_limits<float>::quiet_NaN());
  args.output = dir + "/none.bag";
  EXPECT_EQ(WriteScanBagAndReport(invalid, args, "test", "scans", ""), 2);
  EXPECT_FALSE(std::filesystem::exists(args.output));
  EXPECT_FALSE(std::filesystem::exists(args.output + ".part"));
  // Stamps ROS time cannot hold (before 0, after 2^32 s) are skipped, not clamped to its ends.
  std::vector<sensor::LaserScan> out_of_time = scans;
  out_of_time[2].stamp = -5.0;
  out_of_time[5].stamp = 1e12;
  args.output = dir + "/out_of_time.bag";
  skipped = 0;
  ASSERT_EQ(WriteScanBag(out_of_time, args, "test", &skipped), 8);
  EXPECT_EQ(skipped, 2u);
  std::vector<std::string> warnings;
  const std::vector<sensor::LaserScan> kept = ReadBagScans(args.output, BagScanReaderOptions{}, &warnings);
  ASSERT_EQ(kept.size(), 8u);
  for (const sensor::LaserScan& scan : kept) {
    EXPECT_GE(scan.stamp, 100.0);
    EXPECT_LT(scan.stamp, 101.0);
  }
}

// roslaunch runs the nodes in ROS_HOME: a relative ~store or service path is resolved against the
// node's working directory, as the warning says, and an absolute or empty one is kept.
TEST(NodePaths, RelativePathsAreMadeAbsoluteAgainstTheWorkingDirectory) {
  const std::string cwd = std::filesystem::current_path().string();
  EXPECT_EQ(AbsoluteNodePath("map.db", "store"), cwd + "/map.db");
  EXPECT_EQ(AbsoluteNodePath("./maps/../run/map.db", "store"), cwd + "/run/map.db");
  EXPECT_EQ(AbsoluteNodePath("/data/map.db", "store"), "/data/map.db");
  EXPECT_EQ(AbsoluteNodePath("", "store"), "");
}

}  // namespace
}  // namespace ros_conversions
}  // namespace lifelong_mapping
