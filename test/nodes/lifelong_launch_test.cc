// rostest of launch/lifelong.launch, run as README runs N missions: each mission is one
// `roslaunch lifelong_mapping lifelong.launch bag:=... store:=...` that ends by itself with the bag
// (the player is required), prunes the local maps (seed 000 Algorithm 1, at the end of the run) and
// saves the store. Mission 1 maps the real SENA bag on a new store; mission 2 cannot relocalize
// (relocalization:=false, bench-lifelong's dropout), so it maps an island of its own beside the
// first session, and its end prunes at ε_q = 2 % of the occupied cells.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "lifelong_mapping/store/map_store.h"
#include "node_test.h"
#include "../core/temp_dir.h"

namespace {

using lifelong_mapping::testing_nodes::ReadFile;
using lifelong_mapping::testing_nodes::WaitFor;
namespace store = lifelong_mapping::store;

std::string bag_path;

// What local_maps_node said of its pruning at the end of the mission.
struct EndPruning {
  bool found = false;
  long pruned = 0, before = 0, q_before = 0, q_after = 0;
};
EndPruning PruningOf(const std::string& log) {
  EndPruning out;
  static const std::regex line(R"(pruned (\d+) of (\d+) local maps at the end of the mission, q (\d+) -> (\d+))");
  std::smatch m;
  if (std::regex_search(log, m, line)) {
    out.found = true;
    out.pruned = std::stol(m[1]), out.before = std::stol(m[2]);
    out.q_before = std::stol(m[3]), out.q_after = std::stol(m[4]);
  }
  return out;
}

// One mission: lifelong.launch with `args` until it ends by itself (the bag's end), its output in
// `log_path`. Whether it ended within the time given.
bool RunMission(const std::string& store_path, const std::string& log_path, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"roslaunch", "lifelong_mapping", "lifelong.launch", "bag:=" + bag_path,
                                    "store:=" + store_path, "rate:=4"};
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t child = fork();
  if (child == 0) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, 1), dup2(fd, 2);
    std::vector<char*> c_argv;
    for (std::string& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    execvp("roslaunch", c_argv.data());
    _exit(127);
  }
  if (child < 0) {  // (kill(-1, ...) below would signal every process of the user)
    ADD_FAILURE() << "fork failed";
    return false;
  }
  int status = 0;
  const bool ended = WaitFor([&] { return waitpid(child, &status, WNOHANG) == child; }, 240.0);
  if (!ended) {
    kill(child, SIGINT);
    if (!WaitFor([&] { return waitpid(child, &status, WNOHANG) == child; }, 30.0)) {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
    }
  }
  return ended;
}

size_t EdgesBetweenSessions(const store::MapSnapshot& snapshot, int a, int b) {
  size_t n = 0;
  for (const auto& e : snapshot.graph.edges()) {
    const int from = snapshot.graph.node(e.from).session, to = snapshot.graph.node(e.to).session;
    n += (from == a && to == b) || (from == b && to == a);
  }
  return n;
}

TEST(LifelongLaunch, EachMissionEndsWithItsBagPrunesAndSavesTheStore) {
  const lifelong_mapping::testing_files::ScopedTempDir temp_dir("lm_lifelong_launch_");
  const std::string path = temp_dir.File("map.db");

  // Mission 1: a new store, written when the bag ends; pruning at ε_q = 0 (the launch's default)
  // loses no occupied cell.
  const std::string log1 = temp_dir.File("mission1.log");
  ASSERT_TRUE(RunMission(path, log1, {})) << "mission 1 did not end with its bag within 240 s:\n" << ReadFile(log1);
  ASSERT_TRUE(store::StoreExists(path)) << "no store after mission 1:\n" << ReadFile(log1);
  const store::MapSnapshot first = store::LoadStore(path, {});
  const EndPruning pruning1 = PruningOf(ReadFile(log1));
  ASSERT_TRUE(pruning1.found) << "mission 1 did not prune at its end:\n" << ReadFile(log1);
  EXPECT_EQ(pruning1.q_after, pruning1.q_before) << "ε_q = 0 lost occupied cells";
  EXPECT_EQ(static_cast<long>(first.local_maps.size()), pruning1.before - pruning1.pruned);
  ASSERT_EQ(first.sessions.size(), 1u);
  ASSERT_GE(first.local_maps.size(), 2u);

  // Mission 2, a dropout: no relocalization, so an island of new maps; pruned at its end within
  // 2 % of the occupied cells.
  const std::string log2 = temp_dir.File("mission2.log");
  ASSERT_TRUE(RunMission(path, log2, {"relocalization:=false", "epsilon_q_pct:=2.0"}))
      << "mission 2 did not end with its bag within 240 s:\n" << ReadFile(log2);
  const store::MapSnapshot second = store::LoadStore(path, {});
  ASSERT_EQ(second.sessions.size(), 2u);
  EXPECT_EQ(EdgesBetweenSessions(second, 0, 1), 0u) << "the dropout mission was tied to the first";
  const EndPruning pruning2 = PruningOf(ReadFile(log2));
  ASSERT_TRUE(pruning2.found) << "mission 2 did not prune at its end:\n" << ReadFile(log2);
  EXPECT_GT(pruning2.before, static_cast<long>(first.local_maps.size())) << "the dropout mission made no map of its own";
  EXPECT_GT(pruning2.pruned, 0) << "nothing pruned at 2 % after a mission that mapped the same building again";
  EXPECT_LE(pruning2.q_before - pruning2.q_after, pruning2.q_before / 50) << "more than 2 % of the occupied cells lost";
  EXPECT_EQ(static_cast<long>(second.local_maps.size()), pruning2.before - pruning2.pruned);
  std::printf("lifelong.launch: mission 1 kept %zu of %ld maps; mission 2 (dropout) %zu of %ld, q %ld -> %ld\n",
              first.local_maps.size(), pruning1.before, second.local_maps.size(), pruning2.before, pruning2.q_before,
              pruning2.q_after);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) bag_path = argv[1];
  return lifelong_mapping::testing_nodes::RunNodeTests(argc, argv, "lifelong_launch_test",
                                                       [](ros::NodeHandle&) { return std::vector<ros::Subscriber>{}; });
}
