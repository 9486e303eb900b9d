// rostest of local_maps_node's autosave: the real SENA bag played into slam_graph_node and
// local_maps_node on a new store, autosave every 3 s. Once the store holds a good part of the
// mission, local_maps_node is killed with SIGKILL (no shutdown save can run). The store must then
// load, whole, with this session's nodes, scans, local maps and session record, every local map
// anchored to a stored node: what a crash loses is the time since the last autosave.
#include <gtest/gtest.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <string>

#include "lifelong_mapping/store/map_store.h"
#include "node_test.h"

namespace {

namespace lm = lifelong_mapping;
using lm::testing_nodes::WaitFor;

std::string store_path;

// The pid of the node `name` of this test's master (XML-RPC lookupNode, then the node's getPid),
// or -1: not a process found by its command line, which another test's node (rostests may run in
// parallel) or a developer's launch would match as well.
pid_t PidOfNode(const std::string& name) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = name;
  if (!ros::master::execute("lookupNode", args, result, payload, true)) return -1;
  std::string host;
  uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue caller, answer;
  caller[0] = ros::this_node::getName();
  if (!client.execute("getPid", caller, answer) || answer.getType() != XmlRpc::XmlRpcValue::TypeArray || answer.size() < 3) return -1;
  return static_cast<pid_t>(static_cast<int>(answer[2]));
}

// Nodes of session 0 in the store, or -1 while it cannot be loaded (not saved yet).
long StoredNodes() {
  try {
    if (!lm::store::StoreExists(store_path)) return -1;
    return static_cast<long>(lm::store::LoadStore(store_path, {}).graph.nodes().size());
  } catch (const std::exception&) {
    return -1;
  }
}

TEST(Autosave, AMissionKilledInMidFlightLeavesItsLastAutosave) {
  ASSERT_FALSE(store_path.empty());
  // The SENA mission reduces to some 25 places; wait for an autosave that holds 10 of them.
  long nodes = -1;
  ASSERT_TRUE(WaitFor([&] { return (nodes = StoredNodes()) >= 10; }, 150.0))
      << "no autosave of " << store_path << " with 10 nodes (last: " << nodes << ")";
  const pid_t pid = PidOfNode("/local_maps_node");
  ASSERT_GT(pid, 0) << "local_maps_node's process not found";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_TRUE(WaitFor([&] { return kill(pid, 0) != 0; }, 10.0)) << "local_maps_node still runs";

  const lm::store::MapSnapshot stored = lm::store::LoadStore(store_path, {});
  EXPECT_GE(stored.graph.nodes().size(), 10u);
  for (const auto& [id, node] : stored.graph.nodes()) {
    EXPECT_EQ(node.session, 0) << "node " << id;
    EXPECT_EQ(stored.scans.count(id), 1u) << "the keyframe scan of node " << id;
  }
  EXPECT_GT(stored.graph.edges().size(), 0u);
  ASSERT_FALSE(stored.local_maps.empty());
  for (const auto& map : stored.local_maps) {
    EXPECT_TRUE(stored.graph.HasNode(map.anchor())) << "local map " << map.id();
    EXPECT_GT(map.CountCells(lm::grid::CellState::kOccupied), 0u) << "local map " << map.id();
  }
  ASSERT_EQ(stored.sessions.size(), 1u);
  EXPECT_EQ(stored.sessions[0].id, 0);
  EXPECT_GT(stored.sessions[0].ended, stored.sessions[0].started);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) store_path = argv[1];
  const int status = lm::testing_nodes::RunNodeTests(argc, argv, "autosave_test",
                                                     [](ros::NodeHandle&) { return std::vector<ros::Subscriber>{}; });
  if (!store_path.empty()) {  // the launch file's, passed or failed (a journal too: the kill may land in a save)
    for (const std::string& path : {store_path, store_path + "-journal"}) std::filesystem::remove(path);
  }
  return status;
}
