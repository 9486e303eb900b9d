// rostest of pruning_node against a stand-in for local_maps_node: this test serves
// /local_maps_node/get_local_maps and ~remove_local_maps itself, with four local maps of a
// synthetic room, all drawn from the same scans. Two have their anchor in the graph; two do not
// (a stored map whose anchor slam_graph_node has not published yet), so /map leaves them out and
// pruning must too: they are never counted, never pruned, never sent to ~remove_local_maps, even
// where they are exact copies of a placed map.
//
// A second pruning node follows a second stand-in, /local_maps_node_newest, whose parameter
// newest_evidence is true (the launch file): pruning_node takes that combination of Eq. 5 from
// the node it prunes. Its two maps are of a board seen in session 1 and gone in session 2 (beams
// from the same places through its cells): by the newest evidence the older map goes at ε_q = 0;
// by any-occupied (the first stand-in's default) it would hold the only copy of the board.
#include <gtest/gtest.h>
#include <lifelong_mapping/GetLocalMaps.h>
#include <lifelong_mapping/PruneLocalMaps.h>
#include <lifelong_mapping/PruningResult.h>
#include <lifelong_mapping/RemoveLocalMaps.h>
#include <ros/ros.h>

#include <algorithm>
#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <set>

#include "../core/synthetic_world.h"
#include "lifelong_mapping/local_maps/local_map.h"
#include "lifelong_mapping_ros/conversions.h"
#include "node_test.h"

namespace {

namespace lm = lifelong_mapping;

constexpr int64_t kPlacedA = 10, kPlacedB = 11, kUnplacedCopy = 12, kUnplacedOther = 13;

// A stand-in's state: the maps it serves and the remove requests it got.
struct StandIn {
  std::mutex mutex;
  std::vector<lifelong_mapping::LocalMap> maps;
  std::vector<lifelong_mapping::RemoveLocalMaps::Request> removes;
};
StandIn stand_in, newest_stand_in;
constexpr int64_t kBoardSeen = 20, kBoardGone = 21;

// The board of seed 000's newest-evidence case (as core/pruning_test.cc): beams along the grid's
// rows from 41 places, stopped 1 m ahead by the board in session 1, going on to 3 m in session 2.
std::vector<lifelong_mapping::LocalMap> MakeBoardMaps() {
  lm::local_maps::LocalMapOptions options;
  options.size = 12.0;
  options.ray.free_threshold = -0.3f;  // one miss makes a cell free, as local_maps_node's default
  options.cell_sessions = true;
  std::vector<lifelong_mapping::LocalMap> maps;
  for (int64_t id : {kBoardSeen, kBoardGone}) {
    lm::local_maps::LocalMap map(id, id * 100, static_cast<int32_t>(id - kBoardSeen + 1), 0.0, options);
    for (int k = -20; k <= 20; ++k) {
      const lm::geometry::Pose2 robot(0.025, 0.025 + 0.05 * k, 0.0);
      map.Integrate(lm::testing_data::SingleBeam(id == kBoardSeen ? 1.0f : 3.0f), robot);
    }
    maps.push_back(lm::ros_conversions::ToLocalMapMsg(map, lm::geometry::Pose2(), 0.1, true));
    maps.back().anchor_in_graph = true;
  }
  return maps;
}

std::vector<lifelong_mapping::LocalMap> MakeMaps() {
  lm::testing_data::SyntheticWorld world;
  world.AddBox(-4.013, -3.021, 5.017, 3.012);
  world.AddBox(0.512, 0.509, 1.013, 1.518);
  lm::local_maps::LocalMapOptions options;
  options.size = 12.0;
  auto make = [&](int64_t id, const std::vector<lm::geometry::Pose2>& robots, bool placed) {
    lm::local_maps::LocalMap map(id, /*anchor=*/id * 100, 0, 0.0, options);
    for (const auto& robot : robots) map.Integrate(world.Scan(robot, 361, 2 * M_PI - 0.02, 10.0), robot);
    // An unplaced map comes at the zero pose, as local_maps_node sends it: exactly on top of the placed ones.
    auto msg = lm::ros_conversions::ToLocalMapMsg(map, lm::geometry::Pose2(), placed ? 0.1 : -1.0, true);
    msg.anchor_in_graph = placed;
    return msg;
  };
  const std::vector<lm::geometry::Pose2> room = {{-2.0, -1.0, 0.0}, {2.0, 1.5, 1.0}};
  return {make(kPlacedA, room, true), make(kPlacedB, room, true), make(kUnplacedCopy, room, false),
          make(kUnplacedOther, {{3.8, 2.0, -2.0}}, false)};
}

bool OnGet(StandIn* node, lifelong_mapping::GetLocalMaps::Request&, lifelong_mapping::GetLocalMaps::Response& res) {
  std::lock_guard<std::mutex> l(node->mutex);
  res.local_maps = node->maps;
  res.success = true;
  return true;
}

bool OnRemove(StandIn* node, lifelong_mapping::RemoveLocalMaps::Request& req, lifelong_mapping::RemoveLocalMaps::Response& res) {
  std::lock_guard<std::mutex> l(node->mutex);
  node->removes.push_back(req);
  res.success = true;
  res.removed = req.ids;
  return true;
}

lifelong_mapping::PruneLocalMaps::Response Prune(double epsilon, bool dry_run) {
  const auto response = lifelong_mapping::testing_nodes::CallPrune(epsilon, dry_run);
  EXPECT_TRUE(response.success) << response.message;
  return response;
}

TEST(PruningNodeUnplaced, MapsWithoutAnAnchorInTheGraphAreNeitherCountedNorPruned) {
  ASSERT_TRUE(ros::service::waitForService("pruning_node/prune", ros::Duration(30.0)));
  {
    std::lock_guard<std::mutex> l(stand_in.mutex);
    ASSERT_EQ(stand_in.maps.size(), 4u);
    ASSERT_GT(stand_in.maps[kUnplacedOther - kPlacedA].occupied_cells, 0u);
  }

  // ε_q = 0: the two placed maps are exact copies, so one goes; the unplaced copy would be a third.
  const auto dry = Prune(0.0, true);
  EXPECT_EQ(dry.local_maps_before, 2u);
  ASSERT_EQ(dry.pruned_ids.size(), 1u);
  EXPECT_TRUE(dry.pruned_ids[0] == kPlacedA || dry.pruned_ids[0] == kPlacedB) << dry.pruned_ids[0];
  EXPECT_EQ(dry.q_after, dry.q_before);
  {  // q is that of one placed map alone (both are the same): the unplaced maps' cells, 13's
     // among them, are not counted
    const lm::local_maps::LocalMap one = lm::ros_conversions::FromLocalMapMsg(stand_in.maps[0], {});
    const double resolution = ros::param::param("local_maps_node/render_resolution", 0.05);
    EXPECT_EQ(dry.q_before, static_cast<int64_t>(lm::local_maps::Render({{&one, lm::geometry::Pose2()}}, resolution)
                                                   .CountCells(lm::grid::CellState::kOccupied)));
    EXPECT_GT(dry.q_before, 0);
  }

  // Any loss allowed: every placed map may go, the unplaced ones still not.
  const auto all = Prune(1e9, false);
  EXPECT_EQ(all.local_maps_before, 2u);
  EXPECT_EQ(all.local_maps_after, 0u);
  const std::set<int64_t> pruned(all.pruned_ids.begin(), all.pruned_ids.end());
  EXPECT_EQ(pruned, (std::set<int64_t>{kPlacedA, kPlacedB}));

  std::lock_guard<std::mutex> l(stand_in.mutex);
  ASSERT_EQ(stand_in.removes.size(), 1u) << "the dry run removed nothing, the real one asked once";
  const auto& remove = stand_in.removes[0];
  EXPECT_EQ(std::set<int64_t>(remove.ids.begin(), remove.ids.end()), (std::set<int64_t>{kPlacedA, kPlacedB}));
  ASSERT_EQ(remove.versions.size(), remove.ids.size());
  for (size_t i = 0; i < remove.ids.size(); ++i) {
    EXPECT_EQ(remove.versions[i], stand_in.maps[remove.ids[i] - kPlacedA].version) << "map " << remove.ids[i];
  }
}

TEST(PruningNodeUnplaced, APruningNodeTakesTheNewestEvidenceCombinationOfTheNodeItPrunes) {
  ASSERT_TRUE(ros::service::waitForService("pruning_node_newest/prune", ros::Duration(30.0)));
  const auto dry = lifelong_mapping::testing_nodes::CallPrune(0.0, true, "pruning_node_newest/prune");
  ASSERT_TRUE(dry.success) << dry.message;
  EXPECT_EQ(dry.local_maps_before, 2u);
  EXPECT_EQ(dry.pruned_ids, std::vector<int64_t>{kBoardSeen}) << "the board's map, superseded by newer evidence";
  EXPECT_EQ(dry.q_after, dry.q_before);
  EXPECT_EQ(dry.q_before, 41) << "the wall's cells only: the board's are free by the newer scans";
}

// Requests outside Eq. 8-10 are refused and prune nothing; a λ that cannot count (no SLAM node
// answers ~get_graph here) is said in the reply, beside the maps left out.
TEST(PruningNodeUnplaced, BadRequestsAreRefusedAndWhatWasLeftOutIsSaid) {
  ASSERT_TRUE(ros::service::waitForService("pruning_node/prune", ros::Duration(30.0)));
  size_t removes_before = 0;
  {
    std::lock_guard<std::mutex> l(stand_in.mutex);
    removes_before = stand_in.removes.size();
  }
  const auto call = [](auto spoil) {
    lifelong_mapping::PruneLocalMaps prune;
    prune.request.gain = 1.0;
    prune.request.penalty = -10.0;
    prune.request.sort_by_cost = true;
    spoil(prune.request);
    EXPECT_TRUE(ros::service::call("pruning_node/prune", prune));
    return prune.response;
  };
  for (const auto& [spoil, says] :
       std::vector<std::pair<std::function<void(lifelong_mapping::PruneLocalMaps::Request&)>, std::string>>{
           {[](auto& r) { r.epsilon_q = std::numeric_limits<double>::infinity(); }, "epsilon_q must be a finite"},
           {[](auto& r) { r.epsilon_q = -1.0; }, "epsilon_q must be a finite"},
           {[](auto& r) { r.penalty = 10.0; }, "penalty must be ≤ 0"},
           {[](auto& r) { r.gain = -1.0; }, "gain must be ≥ 0"},
           {[](auto& r) { r.lambda = -1.0; }, "lambda must be ≥ 0"}}) {
    const auto refused = call(spoil);
    EXPECT_FALSE(refused.success) << says;
    EXPECT_NE(refused.message.find(says), std::string::npos) << refused.message;
    EXPECT_TRUE(refused.pruned_ids.empty());
  }
  {
    std::lock_guard<std::mutex> l(stand_in.mutex);
    EXPECT_EQ(stand_in.removes.size(), removes_before) << "a refused request removed maps";
  }
  const auto weighted = call([](auto& r) {
    r.lambda = 1.0;
    r.dry_run = true;
  });
  ASSERT_TRUE(weighted.success) << weighted.message;
  EXPECT_EQ(weighted.pruned_ids.size(), 1u);
  EXPECT_NE(weighted.message.find("lambda had no effect"), std::string::npos) << weighted.message;
  EXPECT_NE(weighted.message.find("2 local maps whose anchor is not in the graph left out"), std::string::npos)
      << weighted.message;
  // ~result (latched) holds the last call: its request and its reply.
  lifelong_mapping::PruningResult last;
  ros::NodeHandle nh;
  std::mutex mutex;
  const ros::Subscriber sub = nh.subscribe<lifelong_mapping::PruningResult>(
      "pruning_node/result", 1, [&](const lifelong_mapping::PruningResult::ConstPtr& msg) {
        std::lock_guard<std::mutex> l(mutex);
        last = *msg;
      });
  ASSERT_TRUE(lifelong_mapping::testing_nodes::WaitFor([&] {
    std::lock_guard<std::mutex> l(mutex);
    return last.message == weighted.message;
  }, 10.0)) << "no ~result of the last call; last seen: " << last.message;
  std::lock_guard<std::mutex> l(mutex);
  EXPECT_TRUE(last.success);
  EXPECT_TRUE(last.dry_run);
  EXPECT_DOUBLE_EQ(last.lambda, 1.0);
  EXPECT_DOUBLE_EQ(last.penalty, -10.0);
  EXPECT_EQ(last.pruned_ids, weighted.pruned_ids);
  EXPECT_EQ(last.q_before, weighted.q_before);
  EXPECT_EQ(last.local_maps_before, weighted.local_maps_before);
}

}  // namespace

int main(int argc, char** argv) {
  stand_in.maps = MakeMaps();
  newest_stand_in.maps = MakeBoardMaps();
  std::vector<ros::ServiceServer> servers;
  return lifelong_mapping::testing_nodes::RunNodeTests(argc, argv, "pruning_node_unplaced_test", [&](ros::NodeHandle& nh) {
    for (auto [name, node] : {std::pair{std::string("/local_maps_node"), &stand_in},
                              std::pair{std::string("/local_maps_node_newest"), &newest_stand_in}}) {
      servers.push_back(nh.advertiseService<lifelong_mapping::GetLocalMaps::Request, lifelong_mapping::GetLocalMaps::Response>(
          name + "/get_local_maps", [node = node](auto& req, auto& res) { return OnGet(node, req, res); }));
      servers.push_back(nh.advertiseService<lifelong_mapping::RemoveLocalMaps::Request, lifelong_mapping::RemoveLocalMaps::Response>(
          name + "/remove_local_maps", [node = node](auto& req, auto& res) { return OnRemove(node, req, res); }));
    }
    return std::vector<ros::Subscriber>();
  });
}
