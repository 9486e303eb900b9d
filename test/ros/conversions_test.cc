// The ROS adapters' message conversions that need no ROS master: a laser mount from a TF
// transform (level, upside down, tilted), and a pose graph through its message and back (the
// fixed flags as they were, a merged island's released gauge included).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "lifelong_mapping_ros/conversions.h"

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

TEST(RosConversions, AGraphMessageKeepsTheFixedFlagsAsTheyWere) {
  pose_graph::PoseGraph graph;
  for (int i = 0; i < 3; ++i) {
    pose_graph::Node node;
    node.id = 10 + i;
    node.pose = geometry::Pose2(i, 0.5 * i, 0.1 * i);
    graph.AddNode(node);
  }
  graph.mutable_node(10).fixed = false;  // released when its island merged into another component
  graph.mutable_node(12).fixed = true;
  const pose_graph::PoseGraph back = FromPoseGraphMsg(ToPoseGraphMsg(graph, "map", ros::Time(5.0)));
  EXPECT_FALSE(back.node(10).fixed);
  EXPECT_FALSE(back.node(11).fixed);
  EXPECT_TRUE(back.node(12).fixed);
  EXPECT_NEAR(back.node(12).pose.y, 1.0, 1e-12);
}

}  // namespace
}  // namespace ros_conversions
}  // namespace lifelong_mapping
