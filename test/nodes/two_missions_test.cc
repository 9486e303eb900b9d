// rostest of a lifelong pair of missions through the nodes: `roslaunch lifelong_mapping bag.launch
// store:=FILE` twice in a row on the real SENA bag. The first mission creates the store on
// shutdown; the second loads it, relocalizes against it (a loop closure between the sessions in
// the live graph), reuses its local maps instead of creating a second set, and saves both sessions.
// Each mission ends (SIGINT) with slam_graph_node's final graph, at the optimum, and the store
// holds that graph's poses.
#include <gtest/gtest.h>
#include <lifelong_mapping/PoseGraph.h>
#include <ros/ros.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>

#include "lifelong_mapping/pose_graph/optimizer.h"
#include "lifelong_mapping/store/map_store.h"
#include "lifelong_mapping_ros/conversions.h"
#include "node_test.h"
#include "../core/temp_dir.h"

namespace {

using lifelong_mapping::testing_nodes::WaitFor;
namespace store = lifelong_mapping::store;

std::string bag_path;

struct Observed {
  std::mutex mutex;
  lifelong_mapping::PoseGraph graph;
  ros::WallTime last_graph;
  size_t graphs = 0, final_graphs = 0;
};
Observed observed;

void OnGraph(const lifelong_mapping::PoseGraph::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.graph = *msg;
  observed.last_graph = ros::WallTime::now();
  ++observed.graphs;
  observed.final_graphs += msg->is_final;
}

// One mission: roslaunch bag.launch on the store until the graph has `nodes` nodes and has settled,
// then SIGINT (local_maps_node saves the store on shutdown). The last graph of the mission.
lifelong_mapping::PoseGraph RunMission(const std::string& store_path, size_t nodes) {
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    observed.graph = lifelong_mapping::PoseGraph();
    observed.graphs = observed.final_graphs = 0;
  }
  const pid_t child = fork();
  if (child == 0) {
    const std::string bag = "bag:=" + bag_path, st = "store:=" + store_path;
    execlp("roslaunch", "roslaunch", "lifelong_mapping", "bag.launch", bag.c_str(), st.c_str(), "rate:=4",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  if (child < 0) {  // (kill(-1, ...) below would signal every process of the user)
    ADD_FAILURE() << "fork failed";
    return lifelong_mapping::PoseGraph();
  }
  const bool settled = WaitFor([&] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return observed.graph.nodes.size() >= nodes && (ros::WallTime::now() - observed.last_graph).toSec() > 6.0;
  }, 180.0);
  kill(child, SIGINT);
  int status = 0;
  // roslaunch ends its nodes within 17 s of a SIGINT (SIGTERM at 15 s, SIGKILL 2 s later).
  if (!WaitFor([&] { return waitpid(child, &status, WNOHANG) == child; }, 30.0)) {
    ADD_FAILURE() << "roslaunch did not end within 30 s of its SIGINT";
    kill(child, SIGKILL);
    waitpid(child, &status, 0);
  }
  EXPECT_TRUE(settled) << "the mission's graph did not reach " << nodes << " nodes and settle";
  std::lock_guard<std::mutex> l(observed.mutex);
  EXPECT_EQ(observed.final_graphs, 1u) << "slam_graph_node published no final graph (is_final) as it stopped";
  EXPECT_TRUE(observed.graph.is_final) << "the last graph of the mission is not the final one";
  return observed.graph;
}

// The final graph is at the optimum: optimizing it again, the earlier missions' nodes held where
// they are (freeze_prior, as the SLAM node optimizes), moves no node by more than 2 mm.
void ExpectOptimized(const lifelong_mapping::PoseGraph& msg, int session) {
  lifelong_mapping::pose_graph::PoseGraph graph = lifelong_mapping::ros_conversions::FromPoseGraphMsg(msg);
  for (const auto& n : msg.nodes) {
    if (n.session != session) graph.mutable_node(n.id).fixed = true;
  }
  const auto before = graph.nodes();
  lifelong_mapping::pose_graph::Optimize({}, &graph);
  double moved = 0.0;
  for (const auto& [id, node] : graph.nodes()) moved = std::max(moved, (node.pose.translation() - before.at(id).pose.translation()).norm());
  EXPECT_LT(moved, 0.002) << "optimizing the final graph again moved a node by " << moved << " m";
}

// The store holds the final graph's poses: every node it keeps is one of the final graph's (the
// earlier missions' ones included), at the same pose.
void ExpectStoredFrom(const lifelong_mapping::PoseGraph& msg, const store::MapSnapshot& stored) {
  std::map<int64_t, lifelong_mapping::geometry::Pose2> final_poses;
  for (const auto& n : msg.nodes) final_poses[n.id] = lifelong_mapping::ros_conversions::FromPose2D(n.pose);
  for (const auto& [id, node] : stored.graph.nodes()) {
    auto it = final_poses.find(id);
    ASSERT_NE(it, final_poses.end()) << "stored node " << id << " is not in the final graph";
    EXPECT_LT((it->second.translation() - node.pose.translation()).norm(), 1e-6) << "node " << id;
  }
}

TEST(TwoMissions, TheSecondRelocalizesAgainstTheFirstOnOneStore) {
  const lifelong_mapping::testing_files::ScopedTempDir temp_dir("lm_two_missions_");
  const std::string path = temp_dir.File("map.db");

  // Mission 1: no store yet; it is written when the mission ends.
  const auto first = RunMission(path, 150);
  ASSERT_TRUE(store::StoreExists(path)) << "no store after the first mission";
  const store::MapSnapshot after_first = store::LoadStore(path, {});
  ExpectOptimized(first, 0);
  ExpectStoredFrom(first, after_first);
  ASSERT_EQ(after_first.sessions.size(), 1u);
  EXPECT_EQ(after_first.sessions.front().id, 0);
  // The graph is stored reduced to one node per place (store_place_*), every anchor kept, with
  // the scan of every node it keeps.
  EXPECT_LT(after_first.graph.nodes().size(), first.nodes.size());
  EXPECT_EQ(after_first.scans.size(), after_first.graph.nodes().size()) << "every kept keyframe's scan is stored";
  // (Every map's anchor is among the kept nodes: LoadStore refuses a store where one is not.)
  ASSERT_GE(after_first.local_maps.size(), 2u);

  // Mission 2 on the same store: session 1, tied to session 0 by relocalization.
  const size_t prior_nodes = after_first.graph.nodes().size();
  const auto second = RunMission(path, prior_nodes + 150);
  std::set<int> sessions;
  std::map<int64_t, int> session_of;
  for (const auto& n : second.nodes) {
    sessions.insert(n.session);
    session_of[n.id] = n.session;
  }
  EXPECT_EQ(sessions, std::set<int>({0, 1}));
  size_t between_sessions = 0;
  for (const auto& e : second.edges) {
    between_sessions += e.type == lifelong_mapping::PoseGraphEdge::LOOP_CLOSURE && session_of[e.from_id] != session_of[e.to_id];
  }
  EXPECT_GT(between_sessions, 0u) << "the second mission never closed a loop with the first";

  const store::MapSnapshot after_second = store::LoadStore(path, {});
  ExpectOptimized(second, 1);
  ExpectStoredFrom(second, after_second);
  ASSERT_EQ(after_second.sessions.size(), 2u);
  EXPECT_EQ(after_second.sessions.back().id, 1);
  // The same places again: the store keeps few of the second mission's nodes.
  const size_t added = second.nodes.size() - prior_nodes;
  EXPECT_LT(after_second.graph.nodes().size(), prior_nodes + added / 2)
      << prior_nodes << " nodes stored after the first mission, " << added << " added by the second";
  // Relocalized, the second mission maps into the first one's local maps: far fewer than a second set.
  EXPECT_LT(after_second.local_maps.size(), after_first.local_maps.size() + after_first.local_maps.size() / 2 + 1)
      << after_first.local_maps.size() << " local maps after the first mission";
  // ... by casting its scans into them (their versions went up), with few maps of its own.
  std::map<int64_t, uint64_t> first_versions;
  for (const auto& m : after_first.local_maps) first_versions[m.id()] = m.version();
  size_t updated = 0, own = 0;
  for (const auto& m : after_second.local_maps) {
    if (m.session() == 1) {
      ++own;
    } else if (first_versions.count(m.id()) && m.version() > first_versions[m.id()]) {
      ++updated;
    }
  }
  EXPECT_GT(updated, 0u) << "the second mission cast no scan into the first one's local maps";
  EXPECT_LE(own, after_first.local_maps.size() / 2) << own << " local maps of the second mission's own";
  std::printf("two missions: %zu local maps after the first, %zu after the second: %zu of them updated, %zu new\n",
              after_first.local_maps.size(), after_second.local_maps.size(), updated, own);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) bag_path = argv[1];
  return lifelong_mapping::testing_nodes::RunNodeTests(argc, argv, "two_missions_test", [](ros::NodeHandle& nh) {
    return std::vector<ros::Subscriber>{nh.subscribe("slam_graph_node/graph", 10, OnGraph)};
  });
}
