// rostest of local_maps_node when slam_graph_node restarts in mid-mission, or holds another map. The test stands in for
// the SLAM node (~graph_updates, ~get_graph, /scan and TF base_link -> laser over a synthetic
// room) and runs local_maps_node itself (rosrun, on a new store), so it sees its exit status.
// Run 1 of the stand-in maps five keyframes; then a run 2 (another origin) holds a graph whose
// node ids start again at other poses, which local_maps_node learns from ~graph_updates, or from
// ~get_graph when an update of run 1 it missed makes it fetch the whole graph (the SLAM node
// restarted meanwhile). Either way it must not take that graph (its local maps are anchored to
// run 1's nodes): it saves the store from run 1's graph and exits with status 1.
// At the end of a mission, a SIGTERM after the SIGINT (roslaunch's escalation) ends its wait for
// the final graph, and the store is still saved.
#include <gtest/gtest.h>
#include <lifelong_mapping/GetLocalMaps.h>
#include <lifelong_mapping/GetPoseGraph.h>
#include <lifelong_mapping/PoseGraphUpdate.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <signal.h>
#include <sys/wait.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../core/synthetic_world.h"
#include "../core/temp_dir.h"
#include "lifelong_mapping/local_maps/local_map.h"
#include "lifelong_mapping/store/map_store.h"
#include "lifelong_mapping_ros/conversions.h"
#include "node_test.h"

namespace {

namespace lm = lifelong_mapping;
namespace conv = lifelong_mapping::ros_conversions;
using lm::testing_nodes::ReadFile;
using lm::testing_nodes::WaitFor;

constexpr uint64_t kRun1 = 1111, kRun2 = 2222;

// The stand-in's graph, as ~get_graph answers it.
struct StandIn {
  std::mutex mutex;
  lm::pose_graph::PoseGraph graph;
  uint64_t origin = 0, revision = 0;
  std::string frame = "map";  // the frame the stand-in names its graph in
};
StandIn stand_in;

bool OnGetGraph(lifelong_mapping::GetPoseGraph::Request&, lifelong_mapping::GetPoseGraph::Response& res) {
  std::lock_guard<std::mutex> l(stand_in.mutex);
  res.graph = conv::ToPoseGraphMsg(stand_in.graph, stand_in.frame, ros::Time::now());
  res.origin = stand_in.origin;
  res.revision = stand_in.revision;
  return true;
}

// A chain of keyframes at `poses`, session 0, stamps from `first_stamp` a second apart.
lm::pose_graph::PoseGraph Chain(const std::vector<lm::geometry::Pose2>& poses, double first_stamp) {
  lm::pose_graph::PoseGraph graph;
  for (size_t i = 0; i < poses.size(); ++i) {
    graph.AddNode({static_cast<lm::pose_graph::NodeId>(i), 0, first_stamp + static_cast<double>(i), poses[i], false});
    if (i > 0) {
      lm::pose_graph::Edge edge;
      edge.from = static_cast<lm::pose_graph::NodeId>(i - 1);
      edge.to = static_cast<lm::pose_graph::NodeId>(i);
      edge.measurement = lm::geometry::Between(poses[i - 1], poses[i]);
      edge.information = Eigen::Matrix3d::Identity() * 100.0;
      graph.AddEdge(edge);
    }
  }
  return graph;
}

// The stand-in becomes run `origin` holding `graph` (~get_graph answers it) and, with `publish`,
// publishes it whole.
void BecomeRun(ros::Publisher& updates, uint64_t origin, const lm::pose_graph::PoseGraph& graph, bool publish) {
  lm::pose_graph::GraphDelta delta;
  {
    std::lock_guard<std::mutex> l(stand_in.mutex);
    stand_in.graph = graph;
    stand_in.origin = origin;
    stand_in.revision = 1;
    delta = conv::WholeGraphDelta(conv::ToPoseGraphMsg(graph, stand_in.frame, ros::Time::now()), origin, 1);
  }
  if (publish) updates.publish(conv::ToPoseGraphUpdateMsg(delta, stand_in.frame, ros::Time::now(), false));
}

// Kills the child (local_maps_node) if a test ends before it has exited.
struct ChildGuard {
  pid_t pid;
  bool reaped = false;
  ~ChildGuard() {
    if (pid > 0 && !reaped) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

size_t LocalMapsServed() {
  lifelong_mapping::GetLocalMaps get;
  if (!ros::service::call("local_maps_node/get_local_maps", get) || !get.response.success) return 0;
  return get.response.local_maps.size();
}

// Forks `rosrun lifelong_mapping local_maps_node` on `store` with `extra` arguments, its stderr into `log`.
pid_t StartLocalMapsNode(const std::string& store, const std::string& log, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> args = {"rosrun", "lifelong_mapping", "local_maps_node", "_store:=" + store, "_publish_period:=0.2"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    if (std::freopen(log.c_str(), "w", stderr) == nullptr) _exit(126);
    execvp(argv[0], argv.data());
    _exit(127);
  }
  return child;
}

// `graph_frame`: the frame the stand-in names its graph in (local_maps_node's map_frame is "map").
void RunRestart(bool learnt_from_get_graph, const std::string& graph_frame) {
  {
    std::lock_guard<std::mutex> l(stand_in.mutex);
    stand_in.frame = graph_frame;
  }
  ros::NodeHandle nh;
  ros::Publisher updates = nh.advertise<lifelong_mapping::PoseGraphUpdate>("slam_graph_node/graph_updates", 10, true);
  ros::Publisher scans = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
  ros::ServiceServer get_graph = nh.advertiseService("slam_graph_node/get_graph", OnGetGraph);
  tf2_ros::StaticTransformBroadcaster static_tf;
  geometry_msgs::TransformStamped laser;
  laser.header.stamp = ros::Time::now();
  laser.header.frame_id = "base_link";
  laser.child_frame_id = "laser";
  laser.transform = conv::ToTransform(lm::geometry::Pose2());
  static_tf.sendTransform(laser);

  const lm::testing_files::ScopedTempDir temp_dir("lm_slam_restart_");
  const std::filesystem::path& dir = temp_dir.path();
  const std::string store_path = (dir / "map.db").string(), log_path = (dir / "local_maps_node.log").string();
  const pid_t child = StartLocalMapsNode(store_path, log_path);
  ASSERT_GT(child, 0);
  ChildGuard guard{child};
  ASSERT_TRUE(WaitFor([&] { return scans.getNumSubscribers() > 0 && updates.getNumSubscribers() > 0; }, 60.0))
      << "local_maps_node did not subscribe to /scan and the graph updates";
  ASSERT_TRUE(ros::service::waitForService("local_maps_node/get_local_maps", ros::Duration(30.0)));
  ros::WallDuration(1.0).sleep();  // the static transform reaches its TF listener

  // Run 1: five keyframes across a room, each with its scan (same stamp).
  lm::testing_data::SyntheticWorld world;
  world.AddBox(-3.0, -2.5, 9.0, 2.5);
  world.AddBox(2.0, 0.8, 2.6, 1.4);
  std::vector<lm::geometry::Pose2> run1_poses;
  for (int i = 0; i < 5; ++i) run1_poses.emplace_back(1.5 * i, 0.1 * i, 0.05 * i);
  const lm::pose_graph::PoseGraph run1 = Chain(run1_poses, 100.0);
  for (const auto& [id, node] : run1.nodes()) {
    lm::sensor::LaserScan scan = world.Scan(node.pose, 361, 2 * M_PI - 0.02, 10.0);
    scan.stamp = node.stamp;
    scans.publish(conv::ToLaserScanMsg(scan, "laser"));
  }
  BecomeRun(updates, kRun1, run1, true);
  size_t maps_before = 0;
  ASSERT_TRUE(WaitFor([&] { return (maps_before = LocalMapsServed()) > 0; }, 30.0)) << "run 1's keyframes were not mapped";
  // Every keyframe integrated (the scans came first): the count served stays for a second.
  ASSERT_TRUE(lm::testing_nodes::WaitUntilQuiet([] { return LocalMapsServed(); }, 1.0, 30.0));
  maps_before = LocalMapsServed();

  // Run 2: the SLAM node restarted; its node ids start again, at other poses and stamps.
  const lm::pose_graph::PoseGraph run2 = Chain({{20.0, 5.0, 1.0}, {21.0, 5.0, 1.0}, {22.0, 5.0, 1.0}}, 500.0);
  BecomeRun(updates, kRun2, run2, !learnt_from_get_graph);
  if (learnt_from_get_graph) {  // an update of run 1 after a gap: the follower fetches, and gets run 2
    lm::pose_graph::GraphDelta late;
    late.origin = kRun1;
    late.revision = 7;
    updates.publish(conv::ToPoseGraphUpdateMsg(late, stand_in.frame, ros::Time::now(), false));
  }

  int status = 0;
  const bool exited = WaitFor([&] { return waitpid(child, &status, WNOHANG) == child; }, 30.0);
  if (!exited) {
    kill(child, SIGINT);
    waitpid(child, &status, 0);
  }
  guard.reaped = true;
  const std::string log = ReadFile(log_path);
  ASSERT_TRUE(exited) << "local_maps_node went on after the SLAM node restarted; its output:\n" << log;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << log;
  EXPECT_NE(log.find("restarted"), std::string::npos) << "no word of the restart; output:\n" << log;
  // A graph in another frame than map_frame is said to be (once); one in map_frame is not.
  const std::string wrong_frame = "the SLAM node's graph is in frame '" + graph_frame + "' but map_frame is 'map'";
  EXPECT_EQ(log.find(wrong_frame) != std::string::npos, graph_frame != "map") << log;

  // The store holds run 1: its graph pose for pose, and the local maps anchored to its nodes.
  const lm::store::MapSnapshot stored = lm::store::LoadStore(store_path, lm::local_maps::LocalMapOptions());
  ASSERT_EQ(stored.graph.nodes().size(), run1.nodes().size()) << "run 1's nodes are 1.5 m apart: one place each";
  for (const auto& [id, node] : run1.nodes()) {
    ASSERT_TRUE(stored.graph.HasNode(id));
    const auto& saved = stored.graph.node(id);
    EXPECT_NEAR(saved.pose.x, node.pose.x, 1e-9) << id;
    EXPECT_NEAR(saved.pose.y, node.pose.y, 1e-9) << id;
    EXPECT_NEAR(saved.pose.theta, node.pose.theta, 1e-9) << id;
    EXPECT_DOUBLE_EQ(saved.stamp, node.stamp) << id;
    EXPECT_EQ(stored.scans.count(id), 1u) << "the keyframe scan of node " << id;
  }
  EXPECT_EQ(stored.local_maps.size(), maps_before);
  for (const auto& map : stored.local_maps) {
    EXPECT_TRUE(run1.HasNode(map.anchor())) << "local map " << map.id();
    EXPECT_GT(map.CountCells(lm::grid::CellState::kOccupied), 0u) << "local map " << map.id();
  }
  ASSERT_EQ(stored.sessions.size(), 1u);
  EXPECT_EQ(stored.sessions[0].id, 0);
}

TEST(SlamRestart, LearntFromTheGraphUpdatesTheOldRunsMapIsSavedAndTheNodeExits) { RunRestart(false, "map"); }

// (The stand-in names its graph's frame "world" here: local_maps_node says the frames differ.)
TEST(SlamRestart, LearntFromGetGraphTheOldRunsMapIsSavedAndTheNodeExits) { RunRestart(true, "world"); }

// At SIGINT local_maps_node waits up to final_graph_wait for the SLAM node's final graph. roslaunch
// sends a SIGTERM 15 s after its SIGINT and a SIGKILL 2 s later: the SIGTERM ends the wait, and the
// store is saved from the graph as last received instead of being lost to the SIGKILL.
TEST(SlamRestart, ASigtermAfterTheSigintEndsTheWaitForTheFinalGraphAndTheStoreIsSaved) {
  ros::NodeHandle nh;
  ros::Publisher updates = nh.advertise<lifelong_mapping::PoseGraphUpdate>("slam_graph_node/graph_updates", 10, true);
  ros::ServiceServer get_graph = nh.advertiseService("slam_graph_node/get_graph", OnGetGraph);
  const lm::testing_files::ScopedTempDir temp_dir("lm_final_wait_");
  const std::string store_path = temp_dir.File("map.db"), log_path = temp_dir.File("local_maps_node.log");
  const pid_t child = StartLocalMapsNode(store_path, log_path, {"_final_graph_wait:=300"});
  ASSERT_GT(child, 0);
  ChildGuard guard{child};
  ASSERT_TRUE(WaitFor([&] { return updates.getNumSubscribers() > 0; }, 60.0)) << "local_maps_node did not subscribe";
  const lm::pose_graph::PoseGraph graph = Chain({{0.0, 0.0, 0.0}, {1.5, 0.0, 0.0}, {3.0, 0.0, 0.0}}, 100.0);
  BecomeRun(updates, kRun1, graph, true);  // never a final one

  kill(child, SIGINT);
  ASSERT_TRUE(WaitFor([&] { return ReadFile(log_path).find("waiting up to 300.0 s") != std::string::npos; }, 30.0))
      << "local_maps_node does not wait for the final graph; its output:\n" << ReadFile(log_path);
  ros::WallDuration(1.0).sleep();
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, WNOHANG), 0) << "local_maps_node did not wait; its output:\n" << ReadFile(log_path);
  kill(child, SIGTERM);
  const bool exited = WaitFor([&] { return waitpid(child, &status, WNOHANG) == child; }, 10.0);
  guard.reaped = exited;
  const std::string log = ReadFile(log_path);
  ASSERT_TRUE(exited) << "local_maps_node went on waiting after the SIGTERM; its output:\n" << log;
  ASSERT_TRUE(WIFEXITED(status)) << log;
  EXPECT_EQ(WEXITSTATUS(status), 0) << log;
  EXPECT_NE(log.find("told again to stop before the final graph"), std::string::npos) << log;
  const lm::store::MapSnapshot stored = lm::store::LoadStore(store_path, lm::local_maps::LocalMapOptions());
  EXPECT_EQ(stored.graph.nodes().size(), graph.nodes().size()) << log;
}

// local_maps_node on a store whose map the SLAM node does not hold (given another store, or none,
// or started on the store as it was before an autosave): it stops at the first graph, saves
// nothing (the store's bytes stay) and exits with status 1, saying why.
TEST(SlamRestart, ASlamNodeHoldingAnotherMapStopsTheNodeWithoutSaving) {
  ros::NodeHandle nh;
  ros::Publisher updates = nh.advertise<lifelong_mapping::PoseGraphUpdate>("slam_graph_node/graph_updates", 10, true);
  ros::ServiceServer get_graph = nh.advertiseService("slam_graph_node/get_graph", OnGetGraph);
  const lm::testing_files::ScopedTempDir temp_dir("lm_other_map_");
  const std::filesystem::path& dir = temp_dir.path();
  const std::string store_path = (dir / "map.db").string(), log_path = (dir / "local_maps_node.log").string();
  lm::store::MapSnapshot stored;
  stored.graph = Chain({{0.0, 0.0, 0.0}, {1.5, 0.0, 0.0}, {3.0, 0.0, 0.0}}, 100.0);  // session 0
  stored.sessions.push_back({0, 100.0, 102.0, "the stored mission"});
  lm::store::SaveStore(store_path, stored);
  std::ifstream in(store_path, std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  const pid_t child = StartLocalMapsNode(store_path, log_path);
  ASSERT_GT(child, 0);
  ChildGuard guard{child};
  ASSERT_TRUE(WaitFor([&] { return updates.getNumSubscribers() > 0; }, 60.0)) << "local_maps_node did not subscribe";
  // The SLAM node's session 0 of another map: the same ids, other stamps.
  {
    std::lock_guard<std::mutex> l(stand_in.mutex);
    stand_in.frame = "map";
  }
  BecomeRun(updates, kRun1, Chain({{5.0, 0.0, 0.0}, {6.0, 0.0, 0.0}}, 900.0), true);
  int status = 0;
  const bool exited = WaitFor([&] { return waitpid(child, &status, WNOHANG) == child; }, 30.0);
  if (exited) guard.reaped = true;
  const std::string log = ReadFile(log_path);
  ASSERT_TRUE(exited) << "local_maps_node went on against another map; its output:\n" << log;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << log;
  EXPECT_NE(log.find("holds another map than the one this node loaded"), std::string::npos) << log;
  EXPECT_NE(log.find("node 0 of the store (session 0) is another node"), std::string::npos) << log;
  std::ifstream after_in(store_path, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(after_in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(after, before) << "the store was written to";
}

}  // namespace

int main(int argc, char** argv) {
  return lm::testing_nodes::RunNodeTests(argc, argv, "slam_restart_test", [](ros::NodeHandle&) { return std::vector<ros::Subscriber>{}; });
}
