// rostest of pruning_node in the running pipeline (real SENA bag): `~prune` answers; at ε_q = 0
// /map keeps exactly its occupied cells; pruned maps are gone from ~get_local_maps; a dry run
// changes nothing; a larger ε_q prunes more and bounds the loss; bad requests are refused.
#include <gtest/gtest.h>
#include <lifelong_mapping/GetLocalMaps.h>
#include <lifelong_mapping/PoseGraph.h>
#include <lifelong_mapping/PruneLocalMaps.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <set>

#include "node_test.h"

namespace {

using lifelong_mapping::testing_nodes::WaitFor;

struct Observed {
  std::mutex mutex;
  size_t graph_nodes = 0;
  ros::WallTime last_graph;
  nav_msgs::OccupancyGrid map;
  std::atomic<size_t> maps{0};  // /map messages so far (also read without the mutex)
};
Observed observed;

long MapOccupied() {
  std::lock_guard<std::mutex> l(observed.mutex);
  return std::count(observed.map.data.begin(), observed.map.data.end(), 100);
}

std::set<int64_t> LocalMapIds() {
  lifelong_mapping::GetLocalMaps get;
  EXPECT_TRUE(ros::service::call("local_maps_node/get_local_maps", get));
  EXPECT_TRUE(get.response.success) << get.response.message;
  std::set<int64_t> ids;
  for (const auto& m : get.response.local_maps) ids.insert(m.id);
  return ids;
}

lifelong_mapping::PruneLocalMaps::Response Prune(double epsilon, bool dry_run) {
  return lifelong_mapping::testing_nodes::CallPrune(epsilon, dry_run);
}

TEST(PruningNode, PrunesTheRunningPipelineWithoutLosingObstacles) {
  ASSERT_TRUE(ros::service::waitForService("pruning_node/prune", ros::Duration(30.0)));
  ASSERT_TRUE(WaitFor([] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return observed.graph_nodes >= 150 && (ros::WallTime::now() - observed.last_graph).toSec() > 5.0;
  }, 150.0)) << "the SLAM graph did not reach 150 nodes and settle";
  ASSERT_TRUE(lifelong_mapping::testing_nodes::WaitUntilQuiet([] { return observed.maps.load(); }, 2.0, 60.0))
      << "/map is published again and again";  // the last graph's /map has come
  const long occupied = MapOccupied();
  const std::set<int64_t> before = LocalMapIds();
  ASSERT_GT(occupied, 1000);
  ASSERT_GE(before.size(), 3u);

  // Bad request: refused, nothing changes.
  const auto bad = Prune(-1.0, false);
  EXPECT_FALSE(bad.success);
  EXPECT_NE(bad.message.find("epsilon_q"), std::string::npos) << bad.message;
  EXPECT_EQ(LocalMapIds(), before);

  // A dry run reports and changes nothing.
  const auto dry = Prune(0.0, true);
  ASSERT_TRUE(dry.success) << dry.message;
  EXPECT_EQ(dry.q_before, occupied) << "pruning_node's render differs from /map";
  EXPECT_EQ(dry.q_after, dry.q_before);
  EXPECT_EQ(LocalMapIds(), before);

  // ε_q = 0: the same maps go as the dry run said, /map keeps every occupied cell.
  size_t maps_published = observed.maps;
  const auto exact = Prune(0.0, false);
  ASSERT_TRUE(exact.success) << exact.message;
  EXPECT_EQ(exact.pruned_ids, dry.pruned_ids);
  EXPECT_EQ(exact.local_maps_before, before.size());
  std::set<int64_t> after = LocalMapIds();
  EXPECT_EQ(after.size(), before.size() - exact.pruned_ids.size());
  ASSERT_FALSE(exact.pruned_ids.empty()) << "nothing pruned at ε_q = 0: the checks below would hold vacuously";
  for (int64_t id : exact.pruned_ids) EXPECT_EQ(after.count(id), 0u) << "pruned map " << id << " is still there";
  ASSERT_TRUE(WaitFor([&] { return observed.maps > maps_published; }, 5.0)) << "no /map after pruning";
  EXPECT_EQ(MapOccupied(), occupied);

  // A loss of up to 5 % of the occupied cells allowed: more maps go, /map within the bound.
  const double epsilon = 0.05 * occupied;
  maps_published = observed.maps;
  const auto loose = Prune(epsilon, false);
  ASSERT_TRUE(loose.success) << loose.message;
  ASSERT_FALSE(loose.pruned_ids.empty()) << "nothing pruned within 5 %: " << loose.message;
  ASSERT_TRUE(WaitFor([&] { return observed.maps > maps_published; }, 5.0)) << "no /map after pruning";
  EXPECT_EQ(MapOccupied(), loose.q_after);
  EXPECT_LE(std::abs(MapOccupied() - occupied), epsilon);
  const std::set<int64_t> left = LocalMapIds();
  for (int64_t id : loose.pruned_ids) EXPECT_EQ(left.count(id), 0u);
  EXPECT_EQ(left.size(), loose.local_maps_after);
}

void OnGraph(const lifelong_mapping::PoseGraph::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.graph_nodes = msg->nodes.size();
  observed.last_graph = ros::WallTime::now();
}

void OnMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.map = *msg;
  ++observed.maps;
}

}  // namespace

int main(int argc, char** argv) {
  return lifelong_mapping::testing_nodes::RunNodeTests(argc, argv, "pruning_node_test", [](ros::NodeHandle& nh) {
    return std::vector<ros::Subscriber>{nh.subscribe("slam_graph_node/graph", 10, OnGraph),
                                        nh.subscribe("map", 1, OnMap)};
  });
}
