// Pruning (seed 000 Sec. III-D): Algorithm 1 on hand-made sets of local maps — an exact duplicate
// is pruned, a map holding the only copy of some occupied cells is kept, ε_q bounds the loss, the
// order follows Eq. 10's cost — and u(ℓ) of Eq. 7 from the nearest landmark node.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <string>
#include <limits>

#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace pruning {
namespace {

using local_maps::LocalMap;
using local_maps::PlacedLocalMap;

// Local maps of a closed room, each with the scans from a few robot poses (in its own frame).
class RoomMaps {
 public:
  explicit RoomMaps(local_maps::LocalMapId first_id = 0) : first_id_(first_id) {
    world_.AddBox(-4.013, -3.021, 5.017, 3.012);
    world_.AddBox(0.512, 0.509, 1.013, 1.518);
    options_.size = 12.0;
  }
  LocalMap& Add(const std::vector<geometry::Pose2>& robots, double max_range = 10.0, int32_t session = 0) {
    maps_.emplace_back(first_id_ + static_cast<local_maps::LocalMapId>(maps_.size()), 0, session, 0.0, options_);
    for (const auto& robot : robots) maps_.back().Integrate(world_.Scan(robot, 361, 2 * M_PI - 0.02, max_range), robot);
    return maps_.back();
  }
  // For the maps added from now on: how far a beam without a return clears; cell sessions.
  void set_no_return_free_range(double range) { options_.ray.no_return_free_range = range; }
  void set_cell_sessions(bool on) { options_.cell_sessions = on; }
  // A later scan into map k, in `session`.
  void Revisit(size_t k, const geometry::Pose2& robot, int32_t session, double max_range = 10.0) {
    maps_[k].Integrate(world_.Scan(robot, 361, 2 * M_PI - 0.02, max_range), robot, session);
  }
  std::vector<PlacedLocalMap> All(const geometry::Pose2& at = geometry::Pose2()) const {
    std::vector<PlacedLocalMap> placed;
    for (const auto& m : maps_) placed.push_back({&m, at});
    return placed;
  }
  std::vector<PlacedLocalMap> Without(const std::vector<local_maps::LocalMapId>& removed) const {
    std::vector<PlacedLocalMap> placed;
    for (const auto& m : maps_) {
      if (std::find(removed.begin(), removed.end(), m.id()) == removed.end()) placed.push_back({&m, geometry::Pose2()});
    }
    return placed;
  }

 private:
  local_maps::LocalMapId first_id_;
  testing_data::SyntheticWorld world_;
  local_maps::LocalMapOptions options_;
  std::deque<LocalMap> maps_;
};

long Occupied(const std::vector<PlacedLocalMap>& maps) {
  return static_cast<long>(local_maps::Render(maps, 0.05).CountCells(grid::CellState::kOccupied));
}

TEST(Pruning, AnExactDuplicateIsPrunedAndTheOccupiedCellsStay) {
  RoomMaps room;
  const std::vector<geometry::Pose2> poses = {{-2.0, -1.0, 0.0}, {2.0, 1.5, 1.0}};
  room.Add(poses);
  room.Add(poses);  // the same scans again: a second visit that could not relocalize
  const PruningResult result = PruneLocalMaps(room.All(), {}, PruningOptions());
  ASSERT_EQ(result.pruned.size(), 1u);
  EXPECT_EQ(result.maps_after, 1u);
  EXPECT_EQ(result.q_after, result.q_before);
  EXPECT_EQ(Occupied(room.Without(result.pruned)), result.q_before);
}

TEST(Pruning, AMapHoldingTheOnlyCopyOfSomeObstaclesIsKept) {
  RoomMaps room;
  const std::vector<geometry::Pose2> left = {{-3.0, -2.0, 0.0}, {-2.5, 2.0, 1.0}};
  room.Add(left, 3.0);                   // 0: the left part of the room, short range
  room.Add(left, 3.0);                   // 1: the same again
  room.Add({{3.8, 2.0, -2.0}}, 3.0);     // 2: alone sees the right-hand corner
  const long all = Occupied(room.All());
  ASSERT_LT(Occupied(room.Without({2})), all) << "map 2 should hold obstacles nobody else holds";
  const PruningResult result = PruneLocalMaps(room.All(), {}, PruningOptions());
  ASSERT_EQ(result.pruned.size(), 1u);
  EXPECT_NE(result.pruned.front(), 2);  // one of the duplicates goes, the corner stays
  EXPECT_EQ(Occupied(room.Without(result.pruned)), all);
  EXPECT_EQ(result.q_after, all);
}

TEST(Pruning, EpsilonBoundsTheLossAndTheIncrementalCountIsExact) {
  RoomMaps room;
  for (int k = 0; k < 8; ++k) room.Add({{-3.0 + 0.9 * k, 0.3 * std::sin(k), 0.4 * k}}, 6.0);
  size_t previous = 0;
  for (double epsilon : {0.0, 20.0, 100.0, 400.0, 1e9}) {
    PruningOptions options;
    options.epsilon_q = epsilon;
    const PruningResult result = PruneLocalMaps(room.All(), {}, options);
    const long rendered = Occupied(room.Without(result.pruned));
    EXPECT_EQ(rendered, result.q_after) << "incremental q differs from a render, ε = " << epsilon;
    EXPECT_LE(std::abs(result.q_before - rendered), epsilon);
    EXPECT_GE(result.pruned.size(), previous) << "a larger ε pruned less";
    previous = result.pruned.size();
  }
  EXPECT_EQ(previous, 8u);  // with no bound on the loss every map goes
  // ε_q as a share of q(L): the same as the absolute bound it stands for.
  PruningOptions share;
  share.epsilon_q_fraction = 0.05;
  const PruningResult by_share = PruneLocalMaps(room.All(), {}, share);
  PruningOptions absolute;
  absolute.epsilon_q = std::floor(0.05 * by_share.q_before);
  EXPECT_EQ(by_share.pruned, PruneLocalMaps(room.All(), {}, absolute).pruned);
  EXPECT_LE(by_share.q_before - by_share.q_after, absolute.epsilon_q);
}

// Under newest evidence the incremental removal (a subtraction but where the candidate alone held
// the newest evidence) gives the q of a render of the maps left, for every ε_q, with maps of
// several sessions revisited in later ones (cells of one map from different sessions).
TEST(Pruning, UnderNewestEvidenceTheIncrementalCountIsExact) {
  RoomMaps room;
  room.set_cell_sessions(true);
  for (int k = 0; k < 8; ++k) room.Add({{-3.0 + 0.9 * k, 0.3 * std::sin(k), 0.4 * k}}, 6.0, k % 3);
  room.Revisit(0, {1.0, 0.5, 2.0}, 5, 6.0);
  room.Revisit(3, {-2.5, -1.0, 0.3}, 4, 6.0);
  room.Revisit(6, {0.2, 1.2, -1.0}, 5, 6.0);
  const auto newest_occupied = [](const std::vector<PlacedLocalMap>& maps) {
    return static_cast<long>(local_maps::Render(maps, 0.05, local_maps::Combination::kNewest)
                                 .CountCells(grid::CellState::kOccupied));
  };
  size_t most = 0;
  for (double epsilon : {0.0, 20.0, 100.0, 400.0, 1e9}) {
    for (bool sorted : {true, false}) {
      PruningOptions options;
      options.epsilon_q = epsilon;
      options.sort_by_cost = sorted;
      options.combination = local_maps::Combination::kNewest;
      const PruningResult result = PruneLocalMaps(room.All(), {}, options);
      EXPECT_EQ(result.q_before, newest_occupied(room.All()));
      EXPECT_EQ(newest_occupied(room.Without(result.pruned)), result.q_after) << "ε = " << epsilon << ", sorted " << sorted;
      EXPECT_LE(std::abs(result.q_before - result.q_after), epsilon);
      most = std::max(most, result.pruned.size());
    }
  }
  EXPECT_EQ(most, 8u);  // with no bound on the loss every map goes
}

TEST(Pruning, OrderFollowsTheCostOfEq10) {
  RoomMaps room;
  room.Add({{-2.0, -1.0, 0.0}, {2.0, 1.5, 1.0}});
  room.Add({{-2.0, -1.0, 0.0}});
  room.Add({{2.0, 1.5, 1.0}});
  room.Add({{3.5, -2.0, 2.0}}, 3.0);
  PruningOptions options;
  options.gain = 1.0;
  options.penalty = -10.0;
  options.lambda = 100.0;
  const std::map<local_maps::LocalMapId, double> u = {{0, 0.0}, {1, 0.5}, {2, 0.1}, {3, 0.0}};
  const PruningResult result = PruneLocalMaps(room.All(), u, options);
  ASSERT_EQ(result.order.size(), 4u);
  for (size_t i = 1; i < result.order.size(); ++i) EXPECT_GE(result.order[i - 1].cost, result.order[i].cost);
  // Eq. 10 by hand for every map: Σ over its cells of p(s)·s + λ u.
  const auto all = room.All();
  const local_maps::RenderedGrid render = local_maps::Render(all, 0.05);
  for (const auto& candidate : result.order) {
    const auto raster = local_maps::Rasterize(all[static_cast<size_t>(candidate.id)], render.origin, 0.05,
                                              cv::Rect(0, 0, render.width(), render.height()));
    double expected = options.lambda * u.at(candidate.id);
    for (int r = 0; r < raster.roi.height; ++r)
      for (int c = 0; c < raster.roi.width; ++c) {
        if (raster.states.at<uint8_t>(r, c) == 0) continue;
        const int s = render.Count(c + raster.roi.x, r + raster.roi.y);
        expected += (s > 1 ? options.gain : options.penalty) * s;
      }
    EXPECT_NEAR(candidate.cost, expected, 1e-6) << "map " << candidate.id;
  }
  // The naive order is the creation order, whatever the costs.
  options.sort_by_cost = false;
  const PruningResult naive = PruneLocalMaps(room.All(), u, options);
  for (size_t i = 0; i < naive.order.size(); ++i) EXPECT_EQ(naive.order[i].id, static_cast<long>(i));
}

// Of exact duplicates (a mission that could not relocalize and mapped the same rooms again) the
// cost-sorted order prunes the newest copy and keeps the oldest, the one later missions tie to;
// the naive order, creation order, prunes the oldest.
TEST(Pruning, OfExactDuplicatesTheSortedOrderKeepsTheOldest) {
  RoomMaps room;
  const std::vector<geometry::Pose2> poses = {{-2.0, -1.0, 0.0}, {2.0, 1.5, 1.0}};
  room.Add(poses);
  room.Add({{3.8, 2.0, -2.0}}, 3.0);
  room.Add(poses);  // the duplicate of map 0
  PruningOptions options;
  const PruningResult sorted = PruneLocalMaps(room.All(), {}, options);
  EXPECT_EQ(sorted.pruned, std::vector<local_maps::LocalMapId>({2}));
  EXPECT_EQ(sorted.q_after, sorted.q_before);
  options.sort_by_cost = false;
  const PruningResult naive = PruneLocalMaps(room.All(), {}, options);
  EXPECT_EQ(naive.pruned, std::vector<local_maps::LocalMapId>({0}));
}

// Two buildings 2 km apart in one store: each is pruned on a raster of its own (no 2 km raster),
// with the same result as the single-raster algorithm — checked against each building alone,
// whose budgets add up at ε_q = 0.
TEST(Pruning, BuildingsFarApartArePrunedOnRastersOfTheirOwnAsOne) {
  RoomMaps here, there(10);
  for (RoomMaps* room : {&here, &there}) {
    room->Add({{-2.0, -1.0, 0.0}, {2.0, 1.5, 1.0}});
    room->Add({{-2.0, -1.0, 0.0}, {2.0, 1.5, 1.0}});  // a duplicate
    room->Add({{3.8, 2.0, -2.0}}, 3.0);
  }
  std::vector<PlacedLocalMap> both = here.All();
  for (const auto& placed : there.All(geometry::Pose2(2000.0, 0.0, 0.5))) both.push_back(placed);
  EXPECT_EQ(local_maps::OverlappingGroups(both, 0.1), std::vector<std::vector<size_t>>({{0, 1, 2}, {3, 4, 5}}));
  const PruningResult together = PruneLocalMaps(both, {}, PruningOptions());
  const PruningResult alone_here = PruneLocalMaps(here.All(), {}, PruningOptions());
  const PruningResult alone_there = PruneLocalMaps(there.All(geometry::Pose2(2000.0, 0.0, 0.5)), {}, PruningOptions());
  EXPECT_EQ(together.q_before, alone_here.q_before + alone_there.q_before);
  EXPECT_EQ(together.q_after, together.q_before);
  EXPECT_EQ(together.pruned.size(), 2u);  // one duplicate in each building
  std::vector<local_maps::LocalMapId> apart = alone_here.pruned, joint = together.pruned;
  apart.insert(apart.end(), alone_there.pruned.begin(), alone_there.pruned.end());
  std::sort(apart.begin(), apart.end());
  std::sort(joint.begin(), joint.end());
  EXPECT_EQ(joint, apart) << "other maps pruned together than each building alone";
}

// q of Eq. 8 as occupied + free cells (the option beside the paper's occupied count): a map that
// holds no obstacle but the only free space of a place goes under the paper's q, not under this one.
TEST(Pruning, WithFreeCellsInQAMapHoldingTheOnlyFreeSpaceOfAPlaceIsKept) {
  RoomMaps room;
  room.Add({{-3.0, -2.0, 0.0}, {-2.5, 2.0, 1.0}}, 3.0);  // 0: walls and free space on the left
  room.set_no_return_free_range(0.8);
  room.Add({{3.0, 0.0, 0.0}}, 0.5);  // 1: no return within 0.5 m: a free disc of 0.8 m, 2 m from any wall
  const auto all = room.All();
  ASSERT_EQ(all[1].map->CountCells(grid::CellState::kOccupied), 0u);
  const auto alone = local_maps::Render(room.Without({0}), 0.05);
  const auto both = local_maps::Render(all, 0.05), left = local_maps::Render(room.Without({1}), 0.05);
  ASSERT_GT(alone.CountCells(grid::CellState::kFree), 500u);  // about π · 0.8² m² of 5 cm cells
  ASSERT_EQ(both.CountCells(grid::CellState::kFree), left.CountCells(grid::CellState::kFree) + alone.CountCells(grid::CellState::kFree))
      << "map 1's free cells should be its own";
  const PruningResult occupied = PruneLocalMaps(all, {}, PruningOptions());
  EXPECT_EQ(occupied.pruned, std::vector<local_maps::LocalMapId>({1}));
  EXPECT_EQ(occupied.q_after, occupied.q_before);
  PruningOptions with_free;
  with_free.quality = Quality::kOccupiedAndFree;
  const PruningResult free = PruneLocalMaps(all, {}, with_free);
  EXPECT_TRUE(free.pruned.empty());
  EXPECT_EQ(free.q_before, static_cast<long>(both.CountCells(grid::CellState::kOccupied) + both.CountCells(grid::CellState::kFree)));
  // With a budget of all but one of its free cells it still stays; with all of them it goes.
  with_free.epsilon_q = static_cast<double>(alone.CountCells(grid::CellState::kFree)) - 1.0;
  EXPECT_TRUE(PruneLocalMaps(all, {}, with_free).pruned.empty());
  with_free.epsilon_q += 1.0;
  EXPECT_EQ(PruneLocalMaps(all, {}, with_free).pruned, std::vector<local_maps::LocalMapId>({1}));
}

// The newest-evidence combination (renderer.h, Combination::kNewest). A board 1 m ahead, seen in
// session 1, is gone in session 2, whose beams from the same places go on through its cells to a
// wall 3 m ahead: the render shows free space there, and the session-1 map, all of whose cells
// the newer map holds, is pruned at ε_q = 0. Under any-occupied it holds the only copy of the
// board and is kept. (Beams along the grid's rows: the cells of a longer beam then hold those of
// the shorter one exactly; at other angles the discrete lines differ by a cell here and there,
// which the older map would then hold alone.)
TEST(Pruning, UnderNewestEvidenceAMapThatNewerMapsSupersedeIsPruned) {
  local_maps::LocalMapOptions options;
  options.size = 12.0;
  options.ray.free_threshold = -0.3f;  // one miss makes a cell free, as local_maps_node's default
  options.cell_sessions = true;
  std::deque<LocalMap> maps;
  maps.emplace_back(0, 0, 1, 0.0, options);
  maps.emplace_back(1, 0, 2, 0.0, options);
  for (int k = -20; k <= 20; ++k) {
    const geometry::Pose2 robot(0.025, 0.025 + 0.05 * k, 0.0);  // a cell centre
    maps[0].Integrate(testing_data::SingleBeam(1.0f), robot);
    maps[1].Integrate(testing_data::SingleBeam(3.0f), robot);
  }
  const std::vector<PlacedLocalMap> all = {{&maps[0], {}}, {&maps[1], {}}};
  // The pillar's cells: occupied in the session-1 map.
  const local_maps::RenderedGrid any = local_maps::Render(all, 0.05);
  const local_maps::RenderedGrid newest = local_maps::Render(all, 0.05, local_maps::Combination::kNewest);
  const local_maps::RenderedGrid alone = local_maps::Render({all[1]}, 0.05);
  EXPECT_GT(any.CountCells(grid::CellState::kOccupied), newest.CountCells(grid::CellState::kOccupied) + 20);
  EXPECT_EQ(newest.CountCells(grid::CellState::kOccupied), alone.CountCells(grid::CellState::kOccupied));
  const auto contributions = [](const local_maps::RenderedGrid& r) {
    return cv::sum(r.occupied)[0] + cv::sum(r.free)[0] + (r.older.empty() ? 0.0 : cv::sum(r.older)[0]);
  };
  EXPECT_EQ(contributions(newest), contributions(any)) << "s(x, y) still counts the older map";

  PruningOptions options_any;
  const PruningResult kept = PruneLocalMaps(all, {}, options_any);
  EXPECT_TRUE(kept.pruned.empty()) << "any-occupied: the session-1 map holds the only copy of the pillar";
  PruningOptions options_newest;
  options_newest.combination = local_maps::Combination::kNewest;
  for (bool sorted : {true, false}) {
    options_newest.sort_by_cost = sorted;
    const PruningResult result = PruneLocalMaps(all, {}, options_newest);
    ASSERT_EQ(result.pruned, std::vector<local_maps::LocalMapId>{0}) << sorted;
    EXPECT_EQ(result.q_after, result.q_before);
    EXPECT_EQ(result.q_before, static_cast<long>(newest.CountCells(grid::CellState::kOccupied)));
  }
}

// Under newest evidence an exact duplicate made in a later session (a visit that could not
// relocalize) is still pruned at ε_q = 0, and of a map and the duplicate only one goes.
TEST(Pruning, UnderNewestEvidenceALaterExactDuplicateIsPruned) {
  testing_data::SyntheticWorld world;
  world.AddBox(-4.013, -3.021, 5.017, 3.012);
  world.AddBox(0.512, 0.509, 1.013, 1.518);
  local_maps::LocalMapOptions options;
  options.size = 12.0;
  options.cell_sessions = true;
  std::deque<LocalMap> maps;
  for (int session : {1, 2}) {
    maps.emplace_back(session, 0, session, 0.0, options);
    for (const geometry::Pose2 robot : {geometry::Pose2(-2.0, -1.0, 0.0), geometry::Pose2(2.0, 1.5, 1.0)}) {
      maps.back().Integrate(world.Scan(robot, 361, 2 * M_PI - 0.02, 10.0), robot);
    }
  }
  PruningOptions newest;
  newest.combination = local_maps::Combination::kNewest;
  const PruningResult result = PruneLocalMaps({{&maps[0], {}}, {&maps[1], {}}}, {}, newest);
  ASSERT_EQ(result.pruned.size(), 1u);
  EXPECT_EQ(result.pruned[0], 2) << "equal costs: the newest is checked first";
  EXPECT_EQ(result.q_after, result.q_before);
  EXPECT_GT(result.q_before, 300);
}

TEST(Pruning, RefusesBadInput) {
  RoomMaps room;
  room.Add({{0.0, 0.0, 0.0}});
  auto twice = room.All();
  twice.push_back(twice.front());
  EXPECT_THROW(PruneLocalMaps(twice, {}, PruningOptions()), std::invalid_argument);
  const auto refused = [&](const std::function<void(PruningOptions*)>& spoil, const std::string& says) {
    PruningOptions bad;
    spoil(&bad);
    EXPECT_NE(ValidatePruningOptions(bad).find(says), std::string::npos) << says;
    EXPECT_THROW(PruneLocalMaps(room.All(), {}, bad), std::invalid_argument) << says;
  };
  refused([](PruningOptions* o) { o->epsilon_q = -1.0; }, "epsilon_q");
  refused([](PruningOptions* o) { o->epsilon_q = std::nan(""); }, "epsilon_q");
  refused([](PruningOptions* o) { o->epsilon_q = std::numeric_limits<double>::infinity(); }, "epsilon_q");
  refused([](PruningOptions* o) { o->epsilon_q_fraction = 1.5; }, "epsilon_q_fraction");
  refused([](PruningOptions* o) { o->resolution = 0.0; }, "resolution");
  refused([](PruningOptions* o) { o->gain = std::numeric_limits<double>::infinity(); }, "gain");
  refused([](PruningOptions* o) { o->penalty = std::nan(""); }, "penalty");
  refused([](PruningOptions* o) { o->lambda = std::nan(""); }, "lambda");
  refused([](PruningOptions* o) { o->gain = -1.0; }, "gain must be ≥ 0");
  refused([](PruningOptions* o) { o->penalty = 10.0; }, "penalty must be ≤ 0");
  refused([](PruningOptions* o) { o->lambda = -0.5; }, "lambda must be ≥ 0");
  EXPECT_EQ(ValidatePruningOptions(PruningOptions()), "");
  const PruningResult none = PruneLocalMaps({}, {}, PruningOptions());
  EXPECT_TRUE(none.pruned.empty());
}

TEST(MapUncertainty, TraceToTheNearestLoopClosureNode) {
  // A chain 0-1-2-3-4 with a loop closure 3-4... landmarks are 3 and 4; each odometry edge adds
  // its covariance along the chain (no rotation: traces add up exactly).
  pose_graph::PoseGraph graph;
  for (int i = 0; i < 5; ++i) {
    pose_graph::Node node;
    node.id = i;
    node.pose = geometry::Pose2(i, 0.0, 0.0);
    node.fixed = i == 0;
    graph.AddNode(node);
  }
  auto edge = [&](int a, int b, pose_graph::EdgeType type, double variance) {
    pose_graph::Edge e;
    e.from = a;
    e.to = b;
    e.measurement = geometry::Pose2(b - a, 0.0, 0.0);
    e.information = Eigen::Matrix3d::Identity() / variance;
    e.type = type;
    graph.AddEdge(e);
  };
  for (int i = 0; i < 4; ++i) edge(i, i + 1, pose_graph::EdgeType::kOdometry, 0.01);
  EXPECT_EQ(LandmarkNodes(graph), std::vector<pose_graph::NodeId>({0}));  // no loop closure: the fixed node
  edge(2, 4, pose_graph::EdgeType::kLoopClosure, 0.01);
  EXPECT_EQ(LandmarkNodes(graph), std::vector<pose_graph::NodeId>({2, 4}));
  local_maps::LocalMapOptions options;
  std::deque<LocalMap> maps;
  for (int anchor : {0, 1, 2, 3}) maps.emplace_back(anchor, anchor, 0, 0.0, options);
  std::vector<const LocalMap*> pointers;
  for (const auto& m : maps) pointers.push_back(&m);
  const auto u = LocalMapUncertainties(graph, pointers, 99.0);
  EXPECT_NEAR(u.at(2), 0.0, 1e-12);          // a landmark itself
  // From landmark 2 backwards over the 1 m edge 1 → 2: its inverse carries the rotation's
  // variance into y (1 m² · 0.01), so 0.04; node 3 is one edge forward from 2 (0.03, less than
  // the 0.04 backwards from landmark 4).
  EXPECT_NEAR(u.at(1), 0.04, 1e-9);
  EXPECT_NEAR(u.at(3), 0.03, 1e-9);
  EXPECT_GT(u.at(0), u.at(1));               // two edges away, with the rotation terms of the compounding
  // A map on another component (node 7, tied to nothing) and one whose anchor the graph lacks
  // get the `unreachable` value given.
  pose_graph::Node island;
  island.id = 7;
  island.pose = geometry::Pose2(0.0, 5.0, 0.0);
  graph.AddNode(island);
  maps.emplace_back(10, 7, 1, 0.0, options);
  maps.emplace_back(11, 42, 1, 0.0, options);
  pointers = {&maps[4], &maps[5], &maps[1]};
  const auto beyond = LocalMapUncertainties(graph, pointers, 99.0);
  EXPECT_EQ(beyond.at(10), 99.0);
  EXPECT_EQ(beyond.at(11), 99.0);
  EXPECT_NEAR(beyond.at(1), 0.04, 1e-9);
  // The u(ℓ) of an unreachable map must be finite and ≥ 0; the nodes and tools check it with the
  // same function when they read it.
  for (double ok : {0.0, 99.0}) EXPECT_EQ(ValidateUnreachableUncertainty(ok), "") << ok;
  for (double bad : {-1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_NE(ValidateUnreachableUncertainty(bad), "") << bad;
    EXPECT_THROW(LocalMapUncertainties(graph, pointers, bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace pruning
}  // namespace lifelong_mapping
