// Graph reduction (pose_graph/graph_reduction.h) on hand-made graphs with exact answers: a chain
// composes into one edge whose measurement and covariance are those of the path; a second pass
// over the same places adds no node; islands without a required node are dropped; composed loop
// closures keep their ends as landmarks; the reduced graph is never more certain than the full one.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "lifelong_mapping/pose_graph/graph_reduction.h"
#include "lifelong_mapping/pose_graph/optimizer.h"
#include "lifelong_mapping/pose_graph/relative_covariance.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "lifelong_mapping/store/snapshot_reduction.h"

namespace lifelong_mapping {
namespace pose_graph {
namespace {

using geometry::Pose2;

Node MakeNode(NodeId id, const Pose2& pose, int32_t session = 0, bool fixed = false) {
  Node n;
  n.id = id;
  n.session = session;
  n.pose = pose;
  n.fixed = fixed;
  return n;
}

// An edge whose measurement agrees with the nodes' poses, with a diagonal covariance.
Edge MakeEdge(const PoseGraph& g, NodeId a, NodeId b, EdgeType type, const Eigen::Vector3d& variances) {
  Edge e;
  e.from = a;
  e.to = b;
  e.measurement = geometry::Between(g.node(a).pose, g.node(b).pose);
  e.information = variances.cwiseInverse().asDiagonal();
  e.type = type;
  return e;
}

// A corridor walked along x, one node every 0.3 m (node i at x = 0.3 i), with odometry edges;
// `heading` 0 or π.
void AddPass(PoseGraph* g, NodeId first, int count, double y, double heading, int32_t session, bool fixed_first) {
  for (int i = 0; i < count; ++i) {
    const double x = heading == 0.0 ? 0.3 * i : 0.3 * (count - 1 - i);
    g->AddNode(MakeNode(first + i, Pose2(x, y, heading), session, fixed_first && i == 0));
    if (i > 0) g->AddEdge(MakeEdge(*g, first + i - 1, first + i, EdgeType::kOdometry, {1e-3, 2e-3, 1e-4}));
  }
}

TEST(GraphReduction, AChainComposesIntoOneEdgeOfThePathsPoseAndCovariance) {
  PoseGraph g;
  const std::vector<Pose2> poses = {Pose2(0, 0, 0), Pose2(1, 0.2, 0.3), Pose2(1.5, 1.2, 1.1), Pose2(1.0, 2.0, 2.0),
                                    Pose2(0.2, 2.5, -2.9)};
  for (size_t i = 0; i < poses.size(); ++i) g.AddNode(MakeNode(static_cast<NodeId>(i), poses[i], 0, i == 0));
  for (NodeId i = 0; i + 1 < 5; ++i) {
    Edge e = MakeEdge(g, i, i + 1, EdgeType::kScanMatch, {1e-3 * (i + 1), 2e-3, 5e-4});
    if (i % 2 == 1) {  // half the edges point backwards: the composition must invert them
      std::swap(e.from, e.to);
      e.measurement = geometry::Inverse(e.measurement);
      const Eigen::Matrix3d j = geometry::InverseJacobian(geometry::Between(poses[i], poses[i + 1]));
      e.information = (j * Eigen::Vector3d(1e-3 * (i + 1), 2e-3, 5e-4).asDiagonal() * j.transpose()).inverse();
    }
    g.AddEdge(e);
  }
  const auto full = PathCovariance(g, 0, 4);
  ASSERT_TRUE(full.has_value());
  const GraphReductionResult r = ReduceGraph({0, 4}, &g);
  EXPECT_EQ(r.removed, std::vector<NodeId>({1, 2, 3}));
  EXPECT_EQ(r.edges_before, 4u);
  ASSERT_EQ(g.nodes().size(), 2u);
  ASSERT_EQ(g.edges().size(), 1u);
  const Edge& e = g.edges().front();
  EXPECT_EQ(e.type, EdgeType::kReducedChain);
  const Pose2 expected = e.from == 0 ? geometry::Between(poses[0], poses[4]) : geometry::Between(poses[4], poses[0]);
  EXPECT_NEAR(e.measurement.x, expected.x, 1e-9);
  EXPECT_NEAR(e.measurement.y, expected.y, 1e-9);
  EXPECT_NEAR(geometry::NormalizeAngle(e.measurement.theta - expected.theta), 0.0, 1e-9);
  const auto reduced = PathCovariance(g, 0, 4);
  ASSERT_TRUE(reduced.has_value());
  EXPECT_NEAR((reduced->relative.covariance - full->relative.covariance).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_TRUE(g.node(0).fixed);
  EXPECT_EQ(g.node(4).pose.x, poses[4].x);  // kept nodes keep their poses
}

TEST(GraphReduction, ASecondPassOverTheSamePlacesAddsNoNodeButTheOtherWayRoundDoes) {
  PoseGraph g;
  AddPass(&g, 0, 40, 0.0, 0.0, 0, true);    // session 0: 12 m along x
  AddPass(&g, 100, 40, 0.1, 0.0, 1, false);  // session 1: the same corridor, same way, 0.1 m aside
  AddPass(&g, 200, 40, 0.2, M_PI, 2, false);  // session 2: the way back
  // Relocalization ties: loop closures from each later pass to the first.
  g.AddEdge(MakeEdge(g, 5, 105, EdgeType::kLoopClosure, {1e-3, 1e-3, 1e-4}));
  g.AddEdge(MakeEdge(g, 30, 130, EdgeType::kLoopClosure, {1e-3, 1e-3, 1e-4}));
  g.AddEdge(MakeEdge(g, 20, 220, EdgeType::kLoopClosure, {1e-3, 1e-3, 1e-4}));
  GraphReductionOptions options;  // places of 1 m and 45°
  const std::set<NodeId> retain = NodesToRetain(g, {}, options);
  // 12 m of corridor: the first pass keeps every 4th node (1.2 m apart), 10 in all.
  size_t first = 0, second = 0, third = 0;
  for (NodeId id : retain) (id < 100 ? first : id < 200 ? second : third)++;
  EXPECT_EQ(first, 10u);
  EXPECT_EQ(second, 0u) << "the same places, the same way: nothing new";
  EXPECT_EQ(third, 10u) << "the way back is another heading";
  ReduceGraph(retain, &g);
  EXPECT_EQ(g.nodes().size(), 20u);
  // Still one component: every kept node reaches the gauge.
  EXPECT_EQ(PathCovariances(g, 0).size(), 20u);
  // The loop closures' ends are gone, but the closures live on in composed edges between kept
  // nodes, whose ends are the landmarks now.
  std::set<NodeId> loop_ends, reduced_ends;
  for (const Edge& e : g.edges()) {
    if (e.type == EdgeType::kLoopClosure) loop_ends.insert({e.from, e.to});  // both ends kept
    if (e.type == EdgeType::kReducedLoop) reduced_ends.insert({e.from, e.to});
  }
  ASSERT_FALSE(reduced_ends.empty()) << "the closures whose ends went were lost in the reduction";
  const auto landmarks = pruning::LandmarkNodes(g);
  const std::set<NodeId> landmark_set(landmarks.begin(), landmarks.end());
  for (NodeId id : reduced_ends) EXPECT_TRUE(landmark_set.count(id)) << "end " << id << " of a composed closure";
  std::set<NodeId> all_ends = loop_ends;
  all_ends.insert(reduced_ends.begin(), reduced_ends.end());
  EXPECT_EQ(landmark_set, all_ends);
  // Not the fallback of a graph without closures (its gauge, node 0, alone).
  EXPECT_NE(landmarks, std::vector<NodeId>{0});
}

TEST(GraphReduction, RequiredNodesStayAndIslandsWithoutThemGo) {
  PoseGraph g;
  AddPass(&g, 0, 20, 0.0, 0.0, 0, true);
  AddPass(&g, 100, 20, 0.0, 0.0, 1, true);  // an island (never relocalized), its own gauge
  AddPass(&g, 200, 20, 0.0, 0.0, 2, true);  // another island, one of its nodes anchors a local map
  const std::set<NodeId> retain = NodesToRetain(g, {3, 207}, {});
  // The map's component: its gauge 0 and the required 3 (0.9 m apart: both stay), then the first
  // node 1 m or more beyond the last kept: 7 (2.1 m), 11, 15, 19. The island with a required
  // node keeps its gauge and its own places (places are per component): 200, 207, then 211, 215,
  // 219. The island without one goes whole.
  EXPECT_EQ(retain, std::set<NodeId>({0, 3, 7, 11, 15, 19, 200, 207, 211, 215, 219}));
}

// A ring of 40 nodes 5 m round walked twice, the second lap 5 cm further out; node 0 fixed, the
// laps sessions 0 and 1. Odometry edges join consecutive nodes, and a loop closure joins every
// `loop_every`th node of the second lap to the first; `edge(graph, from, to, type)` makes each.
template <typename MakeEdgeOf>
PoseGraph TwoLapRing(MakeEdgeOf edge, int loop_every = 7) {
  PoseGraph g;
  const int n = 80;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * (i % 40) / 40.0;
    g.AddNode(MakeNode(i, Pose2(5.0 * std::cos(a) + 0.05 * (i / 40), 5.0 * std::sin(a), a + M_PI / 2), i / 40, i == 0));
    if (i > 0) g.AddEdge(edge(g, i - 1, i, EdgeType::kOdometry));
  }
  for (int i = 40; i < n; i += loop_every) g.AddEdge(edge(g, i - 40, i, EdgeType::kLoopClosure));
  return g;
}

TEST(GraphReduction, NeverMoreCertainThanTheFullGraph) {
  // A random graph: a noisy ring walked twice with loop closures; every kept pair's least-trace
  // covariance is no smaller in the reduced graph.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  PoseGraph g = TwoLapRing([&](const PoseGraph& graph, NodeId a, NodeId b, EdgeType type) {
    if (type == EdgeType::kOdometry) {
      const double vx = 1e-3 * u(rng), vy = 1e-3 * u(rng), vt = 1e-4 * u(rng);
      return MakeEdge(graph, a, b, type, {vx, vy, vt});
    }
    return MakeEdge(graph, a, b, type, {1e-3 * u(rng), 1e-3, 1e-4});
  });
  const PoseGraph full = g;
  const std::set<NodeId> retain = NodesToRetain(g, {13, 57}, {});
  ASSERT_LT(retain.size(), 60u);
  ReduceGraph(retain, &g);
  ASSERT_EQ(g.nodes().size(), retain.size());
  for (NodeId source : {NodeId{0}, NodeId{13}, NodeId{57}}) {
    const auto before = PathCovariances(full, source);
    const auto after = PathCovariances(g, source);
    ASSERT_EQ(after.size(), retain.size()) << "the reduced graph is still connected";
    for (const auto& [id, r] : after) {
      EXPECT_GE(r.trace, before.at(id).trace - 1e-12) << source << " → " << id;
    }
  }
}

// Composed edges measure their ends' relative pose at the estimate the reduction ran at, so they
// hold no residual there: at a full optimum, a reduced graph whose kept nodes share no original
// edge is at its own optimum too, and re-optimizing it moves nothing. Original edges between kept
// nodes keep their residuals, but the removed nodes' edges that balanced them are gone: there the
// kept nodes move (the limit ReduceGraph's header names). A ring walked twice, its odometry and
// loop closures disagreeing by centimetres.
TEST(GraphReduction, AtAnOptimumComposedEdgesHoldNoResidualAndOriginalOnesKeepTheirs) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  PoseGraph g = TwoLapRing([&](const PoseGraph& graph, NodeId a, NodeId b, EdgeType type) {
    Edge e = MakeEdge(graph, a, b, type, {1e-3, 1e-3, 1e-4});
    const bool odometry = type == EdgeType::kOdometry;
    const double t = odometry ? 0.02 : 0.03, r = odometry ? 0.005 : 0.01;  // m, rad (1 σ)
    e.measurement = e.measurement * Pose2(t * noise(rng), t * noise(rng), r * noise(rng));
    return e;
  });
  OptimizerOptions options;
  options.loop_closure_huber_scale = 0.0;
  Optimize(options, &g);
  const PoseGraph optimum = g;
  ASSERT_GT(EvaluateCost(CostModel::kMahalanobis, optimum), 1.0) << "the measurements should disagree";
  const auto largest_move = [&](const PoseGraph& reduced) {
    double moved = 0.0;
    for (const auto& [id, node] : reduced.nodes()) {
      moved = std::max(moved, (node.pose.translation() - optimum.node(id).pose.translation()).norm());
    }
    return moved;
  };
  // 13 and 57 keep nodes every metre or so, with no original edge between them; 13, 14 and 54
  // keep odometry 13 → 14 and the loop closure 14 → 54.
  for (const auto& [required, with_originals] : {std::pair{std::set<NodeId>{13, 57}, false}, std::pair{std::set<NodeId>{13, 14, 54}, true}}) {
    PoseGraph reduced = optimum;
    ReduceGraph(NodesToRetain(reduced, required, {}), &reduced);
    double composed = 0.0, original = 0.0;  // χ² at the optimum of either kind of edge
    size_t originals = 0;
    for (const Edge& e : reduced.edges()) {
      const bool made = e.type == EdgeType::kReducedChain || e.type == EdgeType::kReducedLoop;
      (made ? composed : original) += EdgeChiSquared(reduced, e);
      originals += !made;
    }
    EXPECT_LT(composed, 1e-12);
    ASSERT_EQ(originals > 0, with_originals) << originals << " original edges kept";
    Optimize(options, &reduced);
    if (originals == 0) {
      EXPECT_LT(largest_move(reduced), 1e-9) << "kept nodes moved though no edge of the reduced graph held a residual";
    } else {
      EXPECT_GT(original, 0.0);
      EXPECT_GT(largest_move(reduced), 1e-4) << "kept nodes stayed where ReduceGraph's header says they move";
    }
  }
}

// Where a composed edge meets an existing edge between the same pair, the tighter stays, and it
// is loop-derived if either was: its ends stay landmarks (seed 000 Eq. 7).
TEST(GraphReduction, MergingTwoEdgesKeepsTheLoopClosureFlagOfEither) {
  for (const bool loop_through_removed : {true, false}) {
    PoseGraph g;
    g.AddNode(MakeNode(0, Pose2(0, 0, 0), 0, true));
    g.AddNode(MakeNode(1, Pose2(0.5, 0.3, 0.2)));
    g.AddNode(MakeNode(2, Pose2(1.0, 0.0, 0.1)));
    if (loop_through_removed) {
      // 0 - 1 a loop closure, 1 - 2 odometry; and 0 - 2 a tight odometry edge the composed one loses to.
      g.AddEdge(MakeEdge(g, 0, 1, EdgeType::kLoopClosure, {1e-3, 1e-3, 1e-4}));
      g.AddEdge(MakeEdge(g, 1, 2, EdgeType::kOdometry, {1e-3, 1e-3, 1e-4}));
      g.AddEdge(MakeEdge(g, 0, 2, EdgeType::kOdometry, {1e-5, 1e-5, 1e-6}));
    } else {
      // A chain through 1 that beats a loose loop closure 0 - 2.
      g.AddEdge(MakeEdge(g, 0, 1, EdgeType::kOdometry, {1e-4, 1e-4, 1e-5}));
      g.AddEdge(MakeEdge(g, 1, 2, EdgeType::kOdometry, {1e-4, 1e-4, 1e-5}));
      g.AddEdge(MakeEdge(g, 0, 2, EdgeType::kLoopClosure, {1e-1, 1e-1, 1e-2}));
    }
    ReduceGraph({0, 2}, &g);
    ASSERT_EQ(g.edges().size(), 1u) << loop_through_removed;
    EXPECT_EQ(g.edges()[0].type, EdgeType::kReducedLoop) << loop_through_removed;
    // The tighter constraint is the one kept.
    const double kept_variance = g.edges()[0].Covariance()(0, 0);
    EXPECT_LT(kept_variance, loop_through_removed ? 1e-4 : 1e-2) << loop_through_removed;
  }
}

TEST(GraphReduction, ListsItsEdgesInTheOrderTheyWereMadeThoughDeadSlotsAreReused) {
  // The ring of the tests above, a loop closure every 3rd node: the reduction reuses the slots of
  // the edges it kills for the composed ones, yet the reduced graph lists the input's surviving
  // edges first, in their input order, and the composed ones after them (the order the optimizer
  // and the store see).
  PoseGraph g = TwoLapRing([](const PoseGraph& graph, NodeId a, NodeId b, EdgeType type) {
    return MakeEdge(graph, a, b, type, {1e-3, 1e-3, 1e-4});
  }, 3);
  const std::vector<Edge> input = g.edges();
  const std::set<NodeId> retain = NodesToRetain(g, {12, 13, 14, 15, 52}, {});
  const GraphReductionResult r = ReduceGraph(retain, &g);
  ASSERT_GT(r.removed.size(), 40u);
  // Where each surviving input edge was in the input.
  std::vector<size_t> input_positions;
  size_t composed = 0;
  bool composed_seen = false;
  for (const Edge& e : g.edges()) {
    if (e.type == EdgeType::kReducedChain || e.type == EdgeType::kReducedLoop) {
      composed_seen = true;
      ++composed;
      continue;
    }
    EXPECT_FALSE(composed_seen) << "an input edge " << e.from << "-" << e.to << " after a composed one";
    size_t k = 0;
    while (k < input.size() && !(input[k].from == e.from && input[k].to == e.to && input[k].type == e.type)) ++k;
    ASSERT_LT(k, input.size());
    input_positions.push_back(k);
  }
  // 12-13, 13-14, 14-15 and the closure 12-52 at least.
  ASSERT_GE(input_positions.size(), 4u);
  EXPECT_TRUE(std::is_sorted(input_positions.begin(), input_positions.end()));
  EXPECT_GT(composed, 10u);
}

TEST(GraphReduction, ASnapshotKeepsItsAnchorsAndDropsTheScansOfRemovedNodes) {
  store::MapSnapshot snapshot;
  AddPass(&snapshot.graph, 0, 40, 0.0, 0.0, 0, true);
  AddPass(&snapshot.graph, 100, 40, 0.0, 0.0, 1, false);
  snapshot.graph.AddEdge(MakeEdge(snapshot.graph, 10, 110, EdgeType::kLoopClosure, {1e-3, 1e-3, 1e-4}));
  for (const auto& [id, node] : snapshot.graph.nodes()) {
    sensor::LaserScan scan;
    scan.stamp = node.stamp;
    scan.ranges = {1.0f, 2.0f};
    snapshot.scans[id] = scan;
  }
  local_maps::LocalMapOptions map_options;
  snapshot.local_maps.emplace_back(1, 125, 1, 0.0, map_options);
  const size_t nodes_before = snapshot.graph.nodes().size();
  const auto result = store::ReduceSnapshot({}, &snapshot);
  EXPECT_TRUE(snapshot.graph.HasNode(125));
  EXPECT_EQ(snapshot.scans.size(), snapshot.graph.nodes().size());
  for (const auto& [id, scan] : snapshot.scans) EXPECT_TRUE(snapshot.graph.HasNode(id)) << id;
  EXPECT_EQ(result.removed.size(), nodes_before - snapshot.graph.nodes().size());
  // The anchor (7.5 m) holds its place, so the first pass keeps 0, 4, ..., 20 (6 m), then 29
  // (8.7 m), 33, 37: 10 nodes with the anchor; node 24 (7.2 m) goes.
  EXPECT_EQ(snapshot.graph.nodes().size(), 10u);
  EXPECT_FALSE(snapshot.graph.HasNode(24));
  EXPECT_TRUE(snapshot.graph.HasNode(29));
  snapshot.local_maps.emplace_back(2, 999, 1, 0.0, map_options);
  EXPECT_THROW(store::ReduceSnapshot({}, &snapshot), std::invalid_argument);
  GraphReductionOptions bad;
  bad.place_heading = 0.0;
  EXPECT_THROW(NodesToRetain(snapshot.graph, {}, bad), std::invalid_argument);
  // place_radius 0: nothing is reduced.
  GraphReductionOptions off;
  off.place_radius = 0.0;
  EXPECT_EQ(NodesToRetain(snapshot.graph, {}, off).size(), snapshot.graph.nodes().size());
}

}  // namespace
}  // namespace pose_graph
}  // namespace lifelong_mapping
