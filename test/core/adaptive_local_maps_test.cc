// The nearby test of seed 000 (tr Σ < σ_min): maps are picked, created and refused as σ_min and
// their extent say; the least uncertain candidate wins; removal keeps the index consistent.
#include <gtest/gtest.h>

#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/pose_graph/relative_covariance.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace local_maps {
namespace {

using geometry::Pose2;

// A straight chain of nodes 0.5 m apart, each edge σ = 0.05 m / 0.01 rad.
pose_graph::PoseGraph Chain(int n) {
  pose_graph::PoseGraph g;
  for (int i = 0; i < n; ++i) {
    pose_graph::Node node;
    node.id = i;
    node.pose = Pose2(0.5 * i, 0.0, 0.0);
    g.AddNode(node);
    if (i > 0) {
      pose_graph::Edge e;
      e.from = i - 1;
      e.to = i;
      e.measurement = Pose2(0.5, 0.0, 0.0);
      e.information = Eigen::Vector3d(400.0, 400.0, 10000.0).asDiagonal();
      g.AddEdge(e);
    }
  }
  return g;
}

sensor::LaserScan RoomScan(const Pose2& robot_in_world) {
  testing_data::SyntheticWorld world;
  world.AddBox(-2.0, -2.5, 4.0, 2.5);
  return world.Scan(robot_in_world, 181, M_PI, 8.0);
}

// A 2 m x 2 m room around node 3 (x = 1.5) of Chain().
sensor::LaserScan SmallRoomScan(const Pose2& robot_in_world) {
  testing_data::SyntheticWorld world;
  world.AddBox(0.5, -1.0, 2.5, 1.0);
  return world.Scan(robot_in_world, 361, 2 * M_PI - 0.02, 8.0);
}

TEST(AdaptiveLocalMaps, SigmaMinDecidesBetweenUsingAndCreating) {
  const pose_graph::PoseGraph g = Chain(6);
  // tr Σ from node k to node 0 grows with k: 2·0.05²·k + 0.01²·k + the rotation's lever arm.
  const double trace2 = pose_graph::PathCovariance(g, 2, 0)->trace;
  const double trace3 = pose_graph::PathCovariance(g, 3, 0)->trace;
  ASSERT_LT(trace2, trace3);
  AdaptiveLocalMapsOptions options;
  options.sigma_min = 0.5 * (trace2 + trace3);
  options.map.size = 12.0;
  AdaptiveLocalMaps maps(options);
  const IntegrationResult first = maps.Integrate(g, 0, Pose2(), RoomScan(g.node(0).pose), 1.0, 0);
  EXPECT_TRUE(first.created);
  const IntegrationResult at2 = maps.Integrate(g, 2, Pose2(), RoomScan(g.node(2).pose), 2.0, 0);
  EXPECT_FALSE(at2.created);  // node 2 is nearby node 0
  EXPECT_EQ(at2.map, first.map);
  EXPECT_NEAR(at2.trace, trace2, 1e-12);
  const IntegrationResult at3 = maps.Integrate(g, 3, Pose2(), RoomScan(g.node(3).pose), 3.0, 0);
  EXPECT_TRUE(at3.created);  // too uncertain: a new map anchored at node 3
  EXPECT_EQ(maps.maps().at(at3.map).anchor(), 3);
  // Node 4 is beyond σ_min of anchor 0 but one edge from anchor 3: the map of node 3 takes it.
  const IntegrationResult at4 = maps.Integrate(g, 4, Pose2(), RoomScan(g.node(4).pose), 4.0, 0);
  EXPECT_EQ(at4.map, at3.map);
  EXPECT_EQ(maps.maps().size(), 2u);
  EXPECT_EQ(maps.maps().at(first.map).version(), 2u);
}

TEST(AdaptiveLocalMaps, TheLeastUncertainCandidateWins) {
  const pose_graph::PoseGraph g = Chain(4);
  AdaptiveLocalMapsOptions options;
  options.sigma_min = 1.0;  // every anchor of this chain is nearby
  options.map.size = 12.0;
  AdaptiveLocalMaps maps(options);
  const LocalMapId a = maps.Integrate(g, 0, Pose2(), RoomScan(g.node(0).pose), 1.0, 0).map;
  maps.Insert(LocalMap(100, 2, 0, 2.0, options.map));  // a second map, anchored at node 2
  // From node 3, anchor 2 is one edge away and anchor 0 three: map 100 takes the scan.
  const IntegrationResult at3 = maps.Integrate(g, 3, Pose2(), RoomScan(g.node(3).pose), 3.0, 0);
  EXPECT_EQ(at3.map, 100);
  EXPECT_FALSE(at3.created);
  EXPECT_NEAR(at3.trace, pose_graph::PathCovariance(g, 3, 2)->trace, 1e-12);
  // From node 0 itself, map a (trace 0) wins.
  EXPECT_EQ(maps.Integrate(g, 0, Pose2(), RoomScan(g.node(0).pose), 4.0, 0).map, a);
  EXPECT_EQ(maps.Placed(g).size(), 2u);
  EXPECT_THROW(maps.Integrate(g, 99, Pose2(), RoomScan(Pose2()), 5.0, 0), std::invalid_argument);
}

TEST(AdaptiveLocalMaps, AMapMustCoverTheScanAndRemovalKeepsTheIndex) {
  const pose_graph::PoseGraph g = Chain(4);
  AdaptiveLocalMapsOptions options;
  options.sigma_min = 1.0;
  options.map.size = 3.0;  // ±1.5 m around its anchor
  AdaptiveLocalMaps maps(options);
  const IntegrationResult a = maps.Integrate(g, 0, Pose2(), SmallRoomScan(g.node(0).pose), 1.0, 0);
  // From node 3 half of the small room lies beyond the edge of map a: refused, a new map is made.
  const IntegrationResult b = maps.Integrate(g, 3, Pose2(), SmallRoomScan(g.node(3).pose), 2.0, 0);
  EXPECT_TRUE(b.created);
  EXPECT_NE(b.map, a.map);
  EXPECT_EQ(maps.Integrate(g, 3, Pose2(), SmallRoomScan(g.node(3).pose), 3.0, 0).map, b.map);
  EXPECT_TRUE(maps.Remove(b.map));
  EXPECT_FALSE(maps.Remove(b.map));
  const IntegrationResult c = maps.Integrate(g, 3, Pose2(), SmallRoomScan(g.node(3).pose), 4.0, 0);
  EXPECT_TRUE(c.created);
  EXPECT_NE(c.map, b.map);
  EXPECT_EQ(maps.maps().size(), 2u);
}

}  // namespace
}  // namespace local_maps
}  // namespace lifelong_mapping
