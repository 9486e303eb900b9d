// What the rostest nodes share: waiting on a condition in wall time or for a topic to go quiet, a main that subscribes the
// observers, spins them in the background and runs the gtest cases, and a call of ~prune.
#ifndef LIFELONG_MAPPING_TEST_NODES_NODE_TEST_H_
#define LIFELONG_MAPPING_TEST_NODES_NODE_TEST_H_

#include <gtest/gtest.h>
#include <lifelong_mapping/PruneLocalMaps.h>
#include <ros/ros.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace lifelong_mapping {
namespace testing_nodes {

// A whole text file (a node's log); empty if it cannot be read.
inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Polls `done` every 50 ms until it holds or `seconds` of wall time have passed.
template <typename F>
bool WaitFor(F done, double seconds) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
  while (ros::ok() && ros::WallTime::now() < end) {
    if (done()) return true;
    ros::WallDuration(0.05).sleep();
  }
  return done();
}

// Polls `count` (messages received so far) until it has not changed for `quiet` seconds, or
// `seconds` have passed (false): the last message of a burst has come, however slow the machine.
template <typename F>
bool WaitUntilQuiet(F count, double quiet, double seconds) {
  auto last = count();
  ros::WallTime changed = ros::WallTime::now();
  return WaitFor([&] {
    const auto now = count();
    if (now != last) {
      last = now;
      changed = ros::WallTime::now();
    }
    return (ros::WallTime::now() - changed).toSec() >= quiet;
  }, seconds);
}

// The body of a rostest node's main(): `subscribe` returns the subscribers to keep alive.
inline int RunNodeTests(int argc, char** argv, const char* name,
                        const std::function<std::vector<ros::Subscriber>(ros::NodeHandle&)>& subscribe) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, name);
  ros::NodeHandle nh;
  const std::vector<ros::Subscriber> subscribers = subscribe(nh);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}

// pruning_node's ~prune with seed 000's gain and penalty (1, -10), no weight on u, cost order.
inline lifelong_mapping::PruneLocalMaps::Response CallPrune(double epsilon_q, bool dry_run,
                                                            const std::string& service = "pruning_node/prune") {
  lifelong_mapping::PruneLocalMaps prune;
  prune.request.epsilon_q = epsilon_q;
  prune.request.gain = 1.0;
  prune.request.penalty = -10.0;
  prune.request.lambda = 0.0;
  prune.request.sort_by_cost = true;
  prune.request.dry_run = dry_run;
  EXPECT_TRUE(ros::service::call(service, prune));
  return prune.response;
}

}  // namespace testing_nodes
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TEST_NODES_NODE_TEST_H_
