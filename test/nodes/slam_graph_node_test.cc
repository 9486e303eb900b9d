// rostest of slam_graph_node on a real bag: the graph gets a loop closure, TF map → odom exists,
// ~relative_covariance and ~save_map answer (and refuse bad requests clearly), and scans with NaN
// ranges, no ranges, an unknown frame or an old stamp are skipped with a warning while the node
// keeps mapping. Once the bag is over, a clock that jumps back (the bag played again) does not
// silence TF map → odom, and scans on it are refused as a bag played again, even with odometry
// that goes on from the bag's end. A replica of the graph that follows ~graph_updates (the
// GraphFollower local_maps_node uses) equals the node's graph from ~get_graph at the end.
#include <gtest/gtest.h>
#include <lifelong_mapping/GetPoseGraph.h>
#include <lifelong_mapping/OptimizeGraph.h>
#include <lifelong_mapping/PoseGraph.h>
#include <lifelong_mapping/RelativeCovariance.h>
#include <lifelong_mapping/SaveMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <ros/callback_queue.h>

#include "lifelong_mapping/evaluation/relations_metric.h"
#include "lifelong_mapping/io/graph_file.h"
#include "lifelong_mapping/pose_graph/optimizer.h"
#include "lifelong_mapping_ros/conversions.h"
#include "lifelong_mapping_ros/graph_follower.h"
#include "../core/temp_dir.h"
#include "node_test.h"

namespace {

using lifelong_mapping::testing_nodes::WaitFor;

struct Observed {
  std::mutex mutex;
  lifelong_mapping::PoseGraph graph;
  std::deque<lifelong_mapping::PoseGraph> recent_graphs;  // the last few on ~graph
  size_t graphs = 0;
  size_t maps = 0;
  std::vector<std::string> warnings;
  ros::Time clock;                // the newest /clock
  ros::WallTime clock_heard;      // when it came
  ros::Time map_to_odom_stamp;    // of the newest map -> odom on /tf
  sensor_msgs::LaserScan last_bag_scan;             // the bag's newest /scan
  geometry_msgs::TransformStamped last_odom_to_base;  // and odom -> base_link
};

Observed observed;

// Driven by the test thread only (follower_queue.callAvailable), so never read while it changes.
ros::CallbackQueue follower_queue;
std::unique_ptr<lifelong_mapping::ros_conversions::GraphFollower> follower;
size_t follower_changes = 0;

size_t LoopClosures(const lifelong_mapping::PoseGraph& g) {
  size_t n = 0;
  for (const auto& e : g.edges) n += e.type == lifelong_mapping::PoseGraphEdge::LOOP_CLOSURE;
  return n;
}

sensor_msgs::LaserScan BadScan(const std::string& frame, const ros::Time& stamp, size_t n, float value) {
  sensor_msgs::LaserScan scan;
  scan.header.frame_id = frame;
  scan.header.stamp = stamp;
  scan.angle_min = -1.5f;
  scan.angle_increment = 0.01f;
  scan.angle_max = scan.angle_min + scan.angle_increment * (n > 0 ? n - 1 : 0);
  scan.range_min = 0.1f;
  scan.range_max = 30.0f;
  scan.ranges.assign(n, value);
  return scan;
}

TEST(SlamGraphNode, MapsARealBagWithALoopClosureAndSurvivesBadScans) {
  ros::NodeHandle nh;
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener listener(tf_buffer);
  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 10);

  // Wait until the node has mapped part of the run.
  ASSERT_TRUE(WaitFor([] { std::lock_guard<std::mutex> l(observed.mutex); return observed.graph.nodes.size() >= 20; }, 90.0))
      << "no graph with 20 nodes on /slam_graph_node/graph";
  // Bad input in the middle of the run: NaN ranges, an empty scan, an unknown frame, an old stamp.
  size_t warnings_before = 0;
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    warnings_before = observed.warnings.size();
  }
  const ros::Time now = ros::Time::now();
  scan_pub.publish(BadScan("laser", now, 361, std::numeric_limits<float>::quiet_NaN()));
  scan_pub.publish(BadScan("laser", now, 0, 1.0f));
  scan_pub.publish(BadScan("no_such_frame", now, 361, 2.0f));
  // The node reports each kind of problem at most every 2 s; an old stamp may be refused for want
  // of a transform, the unknown frame's kind, so it comes after that window.
  ros::WallDuration(2.5).sleep();
  const ros::Time old_stamp = now - ros::Duration(500.0);
  scan_pub.publish(BadScan("laser", old_stamp, 361, 2.0f));
  char old_text[32];
  std::snprintf(old_text, sizeof(old_text), "%.3f", old_stamp.toSec());
  // Each bad scan named in a warning of its own: its reason, its frame, its stamp.
  const std::vector<std::string> expected = {"no valid range", "empty scan", "'no_such_frame'", old_text};
  const auto warned = [&](const std::string& text) {
    std::lock_guard<std::mutex> l(observed.mutex);
    return std::any_of(observed.warnings.begin() + static_cast<long>(warnings_before), observed.warnings.end(),
                       [&](const std::string& w) { return w.find(text) != std::string::npos; });
  };
  for (const std::string& text : expected) {
    EXPECT_TRUE(WaitFor([&] { return warned(text); }, 10.0)) << "no warning containing \"" << text << "\"";
  }
  size_t nodes_after_bad_input = 0;
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    nodes_after_bad_input = observed.graph.nodes.size();
  }
  // The run goes on and closes its loop.
  const auto seen = [] {  // what the node said, for a failure's message
    std::lock_guard<std::mutex> l(observed.mutex);
    std::string text = std::to_string(observed.graph.nodes.size()) + " graph nodes; warnings:";
    for (const std::string& w : observed.warnings) text += "\n  " + w;
    return text;
  };
  ASSERT_TRUE(WaitFor([] { std::lock_guard<std::mutex> l(observed.mutex); return LoopClosures(observed.graph) > 0; }, 120.0))
      << "no loop closure in the graph: " << seen();
  ASSERT_TRUE(WaitFor([&] { std::lock_guard<std::mutex> l(observed.mutex); return observed.graph.nodes.size() > nodes_after_bad_input + 20; }, 60.0))
      << "the node stopped mapping after the bad scans: " << seen();

  // TF map → odom, and through it map → base_link near the newest node's pose (the robot has
  // moved on from it by less than a keyframe step, 0.5 m / 0.5 rad in config/slam.yaml).
  EXPECT_TRUE(tf_buffer.canTransform("map", "odom", ros::Time(0), ros::Duration(5.0)));
  ASSERT_TRUE(tf_buffer.canTransform("map", "base_link", ros::Time(0), ros::Duration(5.0)));
  {
    const geometry_msgs::TransformStamped robot = tf_buffer.lookupTransform("map", "base_link", ros::Time(0));
    lifelong_mapping::PoseGraphNode newest;
    {
      std::lock_guard<std::mutex> l(observed.mutex);
      newest = observed.graph.nodes.back();
    }
    const double dx = robot.transform.translation.x - newest.pose.x, dy = robot.transform.translation.y - newest.pose.y;
    EXPECT_LT(std::hypot(dx, dy), 1.0) << "map -> base_link is " << std::hypot(dx, dy) << " m from the newest node";
  }

  lifelong_mapping::PoseGraph graph;
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    graph = observed.graph;
  }
  for (const auto& e : graph.edges) {
    EXPECT_GT(e.covariance[0], 0.0);
    EXPECT_GT(e.covariance[8], 0.0);
  }
  // ~relative_covariance: first to last node, both ways of computing it, and unknown ids.
  ros::ServiceClient covariance = nh.serviceClient<lifelong_mapping::RelativeCovariance>("slam_graph_node/relative_covariance");
  ASSERT_TRUE(covariance.waitForExistence(ros::Duration(5.0)));
  lifelong_mapping::RelativeCovariance srv;
  srv.request.from_id = graph.nodes.front().id;
  srv.request.to_id = graph.nodes.back().id;
  ASSERT_TRUE(covariance.call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_GT(srv.response.trace, 0.0);
  EXPECT_GE(srv.response.path.size(), 2u);
  EXPECT_EQ(srv.response.path.front(), srv.request.from_id);
  const double path_trace = srv.response.trace;
  srv.request.exact = true;
  ASSERT_TRUE(covariance.call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_GT(srv.response.trace, 0.0);
  EXPECT_TRUE(srv.response.path.empty()) << "the exact marginal has no path: the path answer came back";
  // Both ways round the loop fused: about the single path's uncertainty or less (the linearization
  // points differ, so it is not a strict bound).
  EXPECT_LT(srv.response.trace, path_trace * 1.5);
  EXPECT_GT(srv.response.trace, path_trace * 0.05);
  // Beyond ~exact_covariance_max_nodes the exact marginal is refused, with the reason.
  ros::param::set("slam_graph_node/exact_covariance_max_nodes", 10);
  ASSERT_TRUE(covariance.call(srv));
  ros::param::del("slam_graph_node/exact_covariance_max_nodes");
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("exact_covariance_max_nodes"), std::string::npos) << srv.response.message;
  for (const auto& bad : {std::string("many"), std::string("0")}) {  // set wrong at run time: refused, said
    if (bad == "0") {
      ros::param::set("slam_graph_node/exact_covariance_max_nodes", 0);
    } else {
      ros::param::set("slam_graph_node/exact_covariance_max_nodes", bad);
    }
    ASSERT_TRUE(covariance.call(srv)) << bad;
    EXPECT_FALSE(srv.response.success) << bad;
    EXPECT_NE(srv.response.message.find("exact_covariance_max_nodes"), std::string::npos) << srv.response.message;
  }
  ros::param::del("slam_graph_node/exact_covariance_max_nodes");
  srv.request.to_id = 1000000;
  ASSERT_TRUE(covariance.call(srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("unknown node"), std::string::npos);

  // ~optimize answers with the whole graph at its optimum (solved again, no node moves by 2 mm),
  // and publishes that graph, pose for pose (not as the final one: the node goes on mapping).
  ros::ServiceClient optimize = nh.serviceClient<lifelong_mapping::OptimizeGraph>("slam_graph_node/optimize");
  lifelong_mapping::OptimizeGraph optimized;
  ASSERT_TRUE(optimize.call(optimized));
  EXPECT_TRUE(optimized.response.success) << optimized.response.message;
  EXPECT_GE(optimized.response.graph.nodes.size(), graph.nodes.size());
  EXPECT_GT(LoopClosures(optimized.response.graph), 0u);
  EXPECT_FALSE(optimized.response.graph.is_final);
  {
    lifelong_mapping::pose_graph::PoseGraph again = lifelong_mapping::ros_conversions::FromPoseGraphMsg(optimized.response.graph);
    const auto before = again.nodes();
    lifelong_mapping::pose_graph::Optimize({}, &again);
    double moved = 0.0;
    for (const auto& [id, node] : again.nodes()) moved = std::max(moved, (node.pose.translation() - before.at(id).pose.translation()).norm());
    EXPECT_LT(moved, 0.002) << "solving ~optimize's graph again moved a node by " << moved << " m";
  }
  const auto same_poses = [&](const lifelong_mapping::PoseGraph& g) {
    const auto& want = optimized.response.graph.nodes;
    if (g.nodes.size() != want.size()) return false;
    for (size_t i = 0; i < want.size(); ++i) {
      if (g.nodes[i].id != want[i].id || g.nodes[i].pose.x != want[i].pose.x || g.nodes[i].pose.y != want[i].pose.y ||
          g.nodes[i].pose.theta != want[i].pose.theta) {
        return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return std::any_of(observed.recent_graphs.begin(), observed.recent_graphs.end(), same_poses);
  }, 5.0)) << "the optimized graph was not published on ~graph";

  // ~save_map writes the graph, the trajectory and the map; a bad directory is refused.
  ros::ServiceClient save = nh.serviceClient<lifelong_mapping::SaveMap>("slam_graph_node/save_map");
  lifelong_mapping::SaveMap save_srv;
  const lifelong_mapping::testing_files::ScopedTempDir saved_map("lm_rostest_map_");
  save_srv.request.directory = saved_map.File("map");
  ASSERT_TRUE(save.call(save_srv));
  EXPECT_TRUE(save_srv.response.success) << save_srv.response.message;
  for (const auto& f : save_srv.response.files) EXPECT_TRUE(std::filesystem::exists(f)) << f;
  ASSERT_EQ(save_srv.response.files.size(), 5u);
  {  // what they hold: the graph as mapped so far, a pose per node, a map with obstacles
    const auto saved = lifelong_mapping::io::ReadPoseGraph(save_srv.request.directory + "/graph.g2o");
    EXPECT_GE(saved.NumNodes(), optimized.response.graph.nodes.size());
    EXPECT_GE(saved.edges().size(), optimized.response.graph.edges.size());  // (g2o keeps no edge types)
    const auto trajectory = lifelong_mapping::evaluation::ReadTrajectory(save_srv.request.directory + "/trajectory.txt");
    EXPECT_GE(trajectory.size(), optimized.response.graph.nodes.size());
  }
  save_srv.request.directory = "";
  ASSERT_TRUE(save.call(save_srv));
  EXPECT_FALSE(save_srv.response.success);
  std::lock_guard<std::mutex> l(observed.mutex);
  EXPECT_GT(observed.maps, 0u) << "no map on ~map";
}

// After the bag (the clock stands still), a clock 30 s back, as a second `rosbag play` gives:
// map -> odom follows it (stamped a transform tolerance ahead of the new clock) with a warning,
// instead of going silent until the clock passes its old newest. Scans then stamped on that clock,
// with odometry where the bag left it, are refused with a warning naming a bag played again.
TEST(SlamGraphNode, MapToOdomAndScansFollowAClockThatJumpsBack) {
  const auto clock_still = [] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return !observed.clock.isZero() && (ros::WallTime::now() - observed.clock_heard).toSec() > 1.0;
  };
  ASSERT_TRUE(WaitFor(clock_still, 120.0)) << "the bag's clock did not stop";
  // The graph followed through ~graph_updates since the test started is the node's, node for node
  // and edge for edge, and it was followed by its changes: the whole graph was fetched at most
  // at the start (the latched update of a run already going is a gap).
  follower_queue.callAvailable(ros::WallDuration(0.5));
  lifelong_mapping::GetPoseGraph get;
  ASSERT_TRUE(ros::service::call("slam_graph_node/get_graph", get));
  EXPECT_TRUE(WaitFor([&] {
    follower_queue.callAvailable(ros::WallDuration(0.1));
    return follower->has_graph() && follower->graph().NumNodes() >= get.response.graph.nodes.size();
  }, 10.0));
  follower_queue.callAvailable(ros::WallDuration(0.5));  // the update ~get_graph published
  {
    const lifelong_mapping::pose_graph::PoseGraph want = lifelong_mapping::ros_conversions::FromPoseGraphMsg(get.response.graph);
    const lifelong_mapping::pose_graph::PoseGraph& got = follower->graph();
    ASSERT_GT(want.NumNodes(), 20u);
    ASSERT_EQ(got.NumNodes(), want.NumNodes());
    for (uint32_t n = 0; n < want.NumNodes(); ++n) {
      ASSERT_EQ(got.IdOf(n), want.IdOf(n));
      EXPECT_EQ(got.node(got.IdOf(n)).pose.vector(), want.node(want.IdOf(n)).pose.vector()) << "node " << want.IdOf(n);
    }
    ASSERT_EQ(got.edges().size(), want.edges().size());
    for (size_t i = 0; i < want.edges().size(); ++i) {
      EXPECT_EQ(got.edges()[i].from, want.edges()[i].from);
      EXPECT_EQ(got.edges()[i].to, want.edges()[i].to);
    }
    EXPECT_GT(got.NumLoopClosures(), 0u);
  }
  EXPECT_EQ(follower->graph().NumNodes(), get.response.graph.nodes.size());
  EXPECT_GT(follower_changes, 20u) << "the graph was not followed update by update";
  EXPECT_LE(follower->fetches(), 1u) << "the whole graph fetched again and again: updates were lost";
  ros::Time end;
  size_t warnings_before = 0;
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    end = observed.clock;
    warnings_before = observed.warnings.size();
    ASSERT_GE(observed.map_to_odom_stamp, end) << "no map -> odom stamped at the bag's end";
  }
  ros::NodeHandle nh;
  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 1);
  rosgraph_msgs::Clock back;
  back.clock = end - ros::Duration(30.0);
  const auto followed = [&] {
    clock_pub.publish(back);
    back.clock += ros::Duration(0.05);  // the clock runs on from there
    std::lock_guard<std::mutex> l(observed.mutex);
    return observed.map_to_odom_stamp < end - ros::Duration(20.0);
  };
  EXPECT_TRUE(WaitFor(followed, 20.0)) << "map -> odom stayed at the old clock after it jumped back 30 s";
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    EXPECT_GE(observed.map_to_odom_stamp, end - ros::Duration(31.0));
  }
  // The warning comes on /rosout, another connection than /tf's: waited for too.
  EXPECT_TRUE(WaitFor([&] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return std::any_of(observed.warnings.begin() + static_cast<long>(warnings_before), observed.warnings.end(),
                       [](const std::string& w) { return w.find("clock jumped back") != std::string::npos; });
  }, 10.0)) << "no warning of the jump";

  // Scans on the new clock, odometry where the bag left it: under simulated time that is a bag
  // played again whose end lies at its start, not a clock step (LaserSlamOptions::take_clock_steps,
  // tested in the core): refused with a warning that says so, and the node goes on.
  sensor_msgs::LaserScan scan;
  geometry_msgs::TransformStamped odom;
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    scan = observed.last_bag_scan;
    odom = observed.last_odom_to_base;
  }
  ASSERT_FALSE(scan.ranges.empty()) << "no scan from the bag seen";
  ASSERT_EQ(odom.child_frame_id, "base_link") << "no odom -> base_link from the bag seen";
  ros::Publisher scan_pub = nh.advertise<sensor_msgs::LaserScan>("scan", 10);
  ros::Publisher tf_pub = nh.advertise<tf2_msgs::TFMessage>("/tf", 10);
  const auto stepped = [&] {
    clock_pub.publish(back);
    odom.header.stamp = back.clock;
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(odom);
    tf_pub.publish(tf);
    scan.header.stamp = back.clock - ros::Duration(0.02);
    scan_pub.publish(scan);
    back.clock += ros::Duration(0.05);
    std::lock_guard<std::mutex> l(observed.mutex);
    return std::any_of(observed.warnings.begin() + static_cast<long>(warnings_before), observed.warnings.end(),
                       [](const std::string& w) { return w.find("simulated time: a bag played again") != std::string::npos; });
  };
  EXPECT_TRUE(WaitFor(stepped, 20.0)) << "no warning that scans on the clock gone back were refused";
  std::lock_guard<std::mutex> l(observed.mutex);
  for (size_t i = warnings_before; i < observed.warnings.size(); ++i) {
    EXPECT_EQ(observed.warnings[i].find("clock stepped back"), std::string::npos) << observed.warnings[i];
  }
}

}  // namespace

void OnClock(const rosgraph_msgs::Clock::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.clock = msg->clock;
  observed.clock_heard = ros::WallTime::now();
}

void OnTf(const tf2_msgs::TFMessage::ConstPtr& msg) {
  for (const auto& t : msg->transforms) {
    std::lock_guard<std::mutex> l(observed.mutex);
    if (t.header.frame_id == "odom" && t.child_frame_id == "base_link") observed.last_odom_to_base = t;
    if (t.header.frame_id != "map" || t.child_frame_id != "odom") continue;
    observed.map_to_odom_stamp = t.header.stamp;
  }
}

void OnScan(const ros::MessageEvent<sensor_msgs::LaserScan const>& event) {
  if (event.getPublisherName() != "/player") return;  // not the bad scans the tests send
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.last_bag_scan = *event.getMessage();
}

void OnGraph(const lifelong_mapping::PoseGraph::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.graph = *msg;
  observed.recent_graphs.push_back(*msg);
  if (observed.recent_graphs.size() > 5) observed.recent_graphs.pop_front();
  ++observed.graphs;
}

void OnMap(const nav_msgs::OccupancyGrid::ConstPtr&) {
  std::lock_guard<std::mutex> l(observed.mutex);
  ++observed.maps;
}

void OnLog(const rosgraph_msgs::Log::ConstPtr& msg) {
  if (msg->name == "/slam_graph_node" && msg->level == rosgraph_msgs::Log::WARN) {
    std::lock_guard<std::mutex> l(observed.mutex);
    observed.warnings.push_back(msg->msg);
  }
}

int main(int argc, char** argv) {
  const int result = lifelong_mapping::testing_nodes::RunNodeTests(argc, argv, "slam_graph_node_test", [](ros::NodeHandle& nh) {
    ros::NodeHandle follower_nh;
    follower_nh.setCallbackQueue(&follower_queue);
    follower = std::make_unique<lifelong_mapping::ros_conversions::GraphFollower>(
        follower_nh, "slam_graph_node", [](bool) { ++follower_changes; });
    return std::vector<ros::Subscriber>{nh.subscribe("slam_graph_node/graph", 10, OnGraph),
                                        nh.subscribe("slam_graph_node/map", 1, OnMap),
                                        nh.subscribe("/rosout", 100, OnLog), nh.subscribe("/clock", 10, OnClock),
                                        nh.subscribe("/tf", 100, OnTf),
                                        nh.subscribe("scan", 10, OnScan)};
  });
  follower.reset();  // its subscription goes before ROS does, not at static destruction
  return result;
}
