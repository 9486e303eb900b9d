// The nearby test of seed 000 (tr Σ < σ_min): maps are picked, created and refused as σ_min and
// their extent say; the least uncertain candidate wins; removal keeps the index consistent.
#include <gtest/gtest.h>

#include <map>
#include <opencv2/core.hpp>
#include <vector>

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

TEST(AdaptiveLocalMaps, AScanWithNoReturnInRangeGoesToTheMapThatHoldsTheRobot) {
  // The local maps cast no farther than 3 m; the room's walls lie farther from the robot than
  // that everywhere, so the scan has no return to test coverage with. The map holding the robot
  // takes it (its free beams) instead of a new map being made for it.
  const pose_graph::PoseGraph g = Chain(2);
  AdaptiveLocalMapsOptions options;
  options.sigma_min = 1.0;
  options.map.size = 12.0;
  options.map.ray.max_range = 3.0;
  AdaptiveLocalMaps maps(options);
  testing_data::SyntheticWorld world;
  world.AddBox(-5.0, -5.0, 5.5, 5.0);
  const IntegrationResult first = maps.Integrate(g, 0, Pose2(), world.Scan(g.node(0).pose, 361, 2 * M_PI - 0.02, 8.0), 1.0, 0);
  ASSERT_TRUE(first.created);
  const IntegrationResult second = maps.Integrate(g, 1, Pose2(), world.Scan(g.node(1).pose, 361, 2 * M_PI - 0.02, 8.0), 2.0, 0);
  EXPECT_FALSE(second.created);
  EXPECT_EQ(second.map, first.map);
  EXPECT_EQ(maps.maps().size(), 1u);
  EXPECT_GT(maps.maps().at(first.map).CountCells(grid::CellState::kFree), 0u);
}


// Two nodes 0.5 m apart on a chain and the room scanned from each, with the lookup RebuildMoved
// takes: the re-integration tests.
class AdaptiveLocalMapsRebuild : public ::testing::Test {
 protected:
  AdaptiveLocalMapsRebuild() { options.map.size = 12.0; }
  pose_graph::PoseGraph g = Chain(2);
  const Pose2 truth0{0.0, 0.0, 0.0}, truth1{0.5, 0.0, 0.0};
  const std::map<pose_graph::NodeId, sensor::LaserScan> scans = {{0, RoomScan(truth0)}, {1, RoomScan(truth1)}};
  const ScanLookup lookup = [this](pose_graph::NodeId id) -> const sensor::LaserScan* {
    auto it = scans.find(id);
    return it == scans.end() ? nullptr : &it->second;
  };
  AdaptiveLocalMapsOptions options;
};

// Re-integration: a loop closure moves a scan's node relative to the anchor; the rebuilt map equals
// one cast directly at the corrected poses, cell for cell; a map restored from the store is rebuilt
// on its cells as loaded. Below the tolerance or with a scan missing nothing is rebuilt.
TEST_F(AdaptiveLocalMapsRebuild, AMapIsCastAgainWhenItsScansMoved) {
  g.mutable_node(1).pose = Pose2(0.7, 0.1, 0.05);  // the estimate when the scan was cast: 0.22 m, 0.05 rad off
  AdaptiveLocalMaps maps(options);
  const LocalMapId id = maps.Integrate(g, 0, Pose2(), scans.at(0), 1.0, 0).map;
  ASSERT_EQ(maps.Integrate(g, 1, Pose2(), scans.at(1), 2.0, 0).map, id);
  LocalMap expected(id, 0, 0, 1.0, options.map);
  expected.Integrate(scans.at(0), truth0);
  expected.Integrate(scans.at(1), truth1);
  const auto differing = [&](const LocalMap& m) { return cv::countNonZero(m.FullCells() != expected.FullCells()); };
  ASSERT_GT(differing(maps.maps().at(id)), 100);  // the smeared room

  g.mutable_node(1).pose = truth1;  // the loop closure
  const uint64_t version = maps.maps().at(id).version();
  EXPECT_TRUE(maps.RebuildMoved(g, [](pose_graph::NodeId) -> const sensor::LaserScan* { return nullptr; }).empty());
  EXPECT_EQ(maps.maps().at(id).version(), version);
  EXPECT_EQ(maps.RebuildMoved(g, lookup), std::vector<LocalMapId>{id});
  EXPECT_GT(maps.maps().at(id).version(), version);
  EXPECT_EQ(differing(maps.maps().at(id)), 0);
  EXPECT_EQ(maps.maps().at(id).known_bounds(), expected.known_bounds());
  EXPECT_TRUE(maps.RebuildMoved(g, lookup).empty());  // nothing moved since
  // The shift is the move plus the turn times the lever (max_range, 20 m): 0.004 m + 0.0003 rad is
  // 0.010 m, under rebuild_min_shift (0.025 m); a turn alone of 0.0015 rad is 0.030 m, over it.
  ASSERT_EQ(options.rebuild_min_shift, 0.025);
  ASSERT_EQ(options.map.ray.max_range, 20.0);
  g.mutable_node(1).pose = Pose2(truth1.x + 0.004, truth1.y, truth1.theta + 0.0003);
  EXPECT_TRUE(maps.RebuildMoved(g, lookup).empty());
  EXPECT_EQ(differing(maps.maps().at(id)), 0);
  g.mutable_node(1).pose = Pose2(truth1.x, truth1.y, truth1.theta + 0.0015);
  EXPECT_EQ(maps.RebuildMoved(g, lookup), std::vector<LocalMapId>{id}) << "a turn far out at the lever is a shift";
  g.mutable_node(1).pose = truth1;

  // A map restored from the store holds scans of earlier runs, which this run cannot cast again:
  // it is rebuilt from its cells as loaded plus this run's scans at their corrected poses.
  LocalMap loaded(id, 0, 0, 1.0, options.map);  // an earlier run's map: scan 0 only
  loaded.Integrate(scans.at(0), truth0);
  AdaptiveLocalMaps restored(options);
  restored.Insert(loaded.Copy());
  EXPECT_TRUE(restored.RebuildMoved(g, lookup).empty());  // nothing of this run in it yet
  g.mutable_node(1).pose = Pose2(0.7, 0.1, 0.05);
  ASSERT_EQ(restored.Integrate(g, 1, Pose2(), scans.at(1), 3.0, 0).map, id);
  ASSERT_GT(differing(restored.maps().at(id)), 100);
  g.mutable_node(1).pose = truth1;
  const uint64_t restored_version = restored.maps().at(id).version();
  EXPECT_EQ(restored.RebuildMoved(g, lookup), std::vector<LocalMapId>{id});
  EXPECT_GT(restored.maps().at(id).version(), restored_version);
  // Scan 0 as loaded, scan 1 at the truth: the cells kept aside did not take the first cast.
  EXPECT_EQ(differing(restored.maps().at(id)), 0);
  EXPECT_EQ(restored.maps().at(id).known_bounds(), expected.known_bounds());
  EXPECT_TRUE(restored.RebuildMoved(g, lookup).empty());
  // A second rebuild starts again from the cells as loaded, not from the first rebuild's.
  g.mutable_node(1).pose = Pose2(0.6, 0.0, 0.0);
  EXPECT_EQ(restored.RebuildMoved(g, lookup), std::vector<LocalMapId>{id});
  LocalMap shifted = loaded.Copy();
  shifted.Integrate(scans.at(1), Pose2(0.6, 0.0, 0.0));
  EXPECT_EQ(cv::countNonZero(restored.maps().at(id).FullCells() != shifted.FullCells()), 0);
  g.mutable_node(1).pose = truth1;
  options.rebuild_min_shift = 0.0;  // off
  AdaptiveLocalMaps off(options);
  off.Integrate(g, 0, Pose2(), scans.at(0), 1.0, 0);
  g.mutable_node(0).pose = Pose2(0.3, 0.0, 0.0);
  off.Integrate(g, 1, Pose2(), scans.at(1), 2.0, 0);
  g.mutable_node(0).pose = truth0;
  EXPECT_TRUE(off.RebuildMoved(g, lookup).empty());
}

// Maps restored packed (as the store loads them) stay packed until a scan is cast into one: that
// one is unpacked, and its rebuild from the cells as loaded gives the cells of an unpacked one.
TEST_F(AdaptiveLocalMapsRebuild, RestoredMapsStayPackedUntilCastInto) {
  LocalMap loaded(0, 0, 0, 1.0, options.map);  // an earlier run's map at node 0
  loaded.Integrate(scans.at(0), truth0);
  g.AddNode({5, 0, 0.0, Pose2(500.0, 0.0, 0.0), false});  // a far building's anchor, no edge to it
  LocalMap far(1, 5, 0, 1.0, options.map);
  far.Integrate(scans.at(0), truth0);
  AdaptiveLocalMaps plain(options), packed(options);
  for (AdaptiveLocalMaps* maps : {&plain, &packed}) {
    LocalMap a = loaded.Copy(), b = far.Copy();
    if (maps == &packed) a.Pack(), b.Pack();
    maps->Insert(std::move(a));
    maps->Insert(std::move(b));
  }
  ASSERT_TRUE(packed.maps().at(0).packed() && packed.maps().at(1).packed());
  for (AdaptiveLocalMaps* maps : {&plain, &packed}) {
    g.mutable_node(1).pose = Pose2(0.7, 0.1, 0.05);  // cast at a wrong estimate, then corrected
    ASSERT_EQ(maps->Integrate(g, 1, Pose2(), scans.at(1), 3.0, 0).map, 0);
    g.mutable_node(1).pose = truth1;
    EXPECT_EQ(maps->RebuildMoved(g, lookup), std::vector<LocalMapId>{0});
  }
  EXPECT_FALSE(packed.maps().at(0).packed());
  EXPECT_TRUE(packed.maps().at(1).packed()) << "the far map was never cast into";
  for (LocalMapId id : {0, 1}) {
    EXPECT_EQ(packed.maps().at(id).version(), plain.maps().at(id).version());
    EXPECT_EQ(cv::countNonZero(packed.maps().at(id).FullCells() != plain.maps().at(id).FullCells()), 0) << id;
  }
  packed.UnpackAll();
  EXPECT_FALSE(packed.maps().at(1).packed());
  EXPECT_EQ(cv::countNonZero(packed.maps().at(1).FullCells() != far.FullCells()), 0);
}

}  // namespace
}  // namespace local_maps
}  // namespace lifelong_mapping
