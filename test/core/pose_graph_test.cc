// Pose graph: validation, Ceres optimization on synthetic graphs with known answers, and the
// least-trace path covariance (seed 000 Eq. 7) against the exact marginals of ceres::Covariance.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>

#include "lifelong_mapping/pose_graph/optimizer.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"
#include "lifelong_mapping/pose_graph/relative_covariance.h"

namespace lifelong_mapping {
namespace pose_graph {
namespace {

using geometry::Pose2;

Edge MakeEdge(NodeId from, NodeId to, const Pose2& z, const Eigen::Vector3d& sigmas,
              EdgeType type = EdgeType::kOdometry) {
  Edge e;
  e.from = from;
  e.to = to;
  e.measurement = z;
  e.information = sigmas.cwiseInverse().cwiseAbs2().asDiagonal();
  e.type = type;
  return e;
}

void AddNodeAt(PoseGraph* g, NodeId id, const Pose2& pose) {
  Node n;
  n.id = id;
  n.pose = pose;
  g->AddNode(n);
}

double PoseError(const Pose2& a, const Pose2& b) {
  return (a.translation() - b.translation()).norm() + std::abs(geometry::NormalizeAngle(a.theta - b.theta));
}

TEST(PoseGraph, RejectsBadEdges) {
  PoseGraph g;
  AddNodeAt(&g, 0, Pose2());
  AddNodeAt(&g, 1, Pose2(1, 0, 0));
  EXPECT_TRUE(g.node(0).fixed);
  EXPECT_FALSE(g.node(1).fixed);
  EXPECT_THROW(g.AddEdge(MakeEdge(0, 7, Pose2(), {1, 1, 1})), std::invalid_argument);
  EXPECT_THROW(g.AddEdge(MakeEdge(1, 1, Pose2(), {1, 1, 1})), std::invalid_argument);
  Edge bad = MakeEdge(0, 1, Pose2(), {1, 1, 1});
  bad.information(0, 0) = -1.0;
  EXPECT_THROW(g.AddEdge(bad), std::invalid_argument);
  bad.information = Eigen::Matrix3d::Identity();
  bad.information(0, 1) = 0.5;  // not symmetric
  EXPECT_THROW(g.AddEdge(bad), std::invalid_argument);
  EXPECT_THROW(AddNodeAt(&g, 1, Pose2()), std::invalid_argument);
  EXPECT_TRUE(g.edges().empty());
}

TEST(Optimizer, RecoversASquareLoopFromNoisyInitialization) {
  // Truth: a 2 m square driven counter-clockwise; consistent measurements, one loop closure.
  const std::vector<Pose2> truth = {Pose2(0, 0, 0), Pose2(2, 0, M_PI / 2), Pose2(2, 2, M_PI), Pose2(0, 2, -M_PI / 2)};
  PoseGraph g;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (size_t i = 0; i < truth.size(); ++i) {
    const Pose2 init = i == 0 ? truth[0] : Pose2(truth[i].x + noise(rng), truth[i].y + noise(rng), truth[i].theta + noise(rng));
    AddNodeAt(&g, static_cast<NodeId>(i), init);
  }
  for (size_t i = 0; i + 1 < truth.size(); ++i) {
    g.AddEdge(MakeEdge(i, i + 1, geometry::Between(truth[i], truth[i + 1]), {0.05, 0.05, 0.01}));
  }
  g.AddEdge(MakeEdge(3, 0, geometry::Between(truth[3], truth[0]), {0.05, 0.05, 0.01}, EdgeType::kLoopClosure));
  const OptimizerSummary summary = Optimize(OptimizerOptions(), &g);
  EXPECT_GT(summary.initial_cost, 1.0);
  EXPECT_LT(summary.final_cost, 1e-12);
  for (size_t i = 0; i < truth.size(); ++i) EXPECT_LT(PoseError(g.node(i).pose, truth[i]), 1e-6) << "node " << i;
  EXPECT_NEAR(EvaluateCost(CostModel::kMahalanobis, g), summary.final_cost, 1e-9);
}

// A store of two components (another building): optimizing only the component of a node gives
// that component the same optimum as a whole solve, and leaves the other one untouched.
TEST(Optimizer, OnlyTheGivenComponentIsSolvedAndTheResultIsTheSame) {
  const std::vector<Pose2> truth = {Pose2(0, 0, 0), Pose2(2, 0, M_PI / 2), Pose2(2, 2, M_PI), Pose2(0, 2, -M_PI / 2)};
  PoseGraph g;
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (NodeId offset : {NodeId{0}, NodeId{10}}) {  // nodes 0-3 and 10-13, the second 2 km away
    for (size_t i = 0; i < truth.size(); ++i) {
      Pose2 init = truth[i];
      if (i > 0) init = Pose2(init.x + noise(rng), init.y + noise(rng), init.theta + noise(rng));
      if (offset > 0) init.x += 2000.0;
      Node n;
      n.id = offset + static_cast<NodeId>(i);
      n.pose = init;
      n.fixed = i == 0;
      g.AddNode(n);
    }
    for (size_t i = 0; i < truth.size(); ++i) {
      const size_t j = (i + 1) % truth.size();
      g.AddEdge(MakeEdge(offset + i, offset + j, geometry::Between(truth[i], truth[j]), {0.05, 0.05, 0.01}));
    }
  }
  PoseGraph whole = g;
  Optimize(OptimizerOptions(), &whole);
  const std::set<NodeId> first = ComponentOf(g, 2);
  EXPECT_EQ(first, std::set<NodeId>({0, 1, 2, 3}));
  const PoseGraph before = g;
  Optimize(OptimizerOptions(), &g, &first);
  // Both solves stop at the solver tolerance: the same optimum to 1e-6.
  for (NodeId id : {0, 1, 2, 3}) EXPECT_LT(PoseError(g.node(id).pose, whole.node(id).pose), 1e-6) << id;
  for (NodeId id : {10, 11, 12, 13}) EXPECT_EQ(PoseError(g.node(id).pose, before.node(id).pose), 0.0) << id;
  EXPECT_GT(PoseError(before.node(12).pose, whole.node(12).pose), 1e-3);  // the whole solve did move it
}

TEST(Optimizer, AveragesConflictingMeasurementsByTheirInformation) {
  // Two parallel x-measurements 1.0 (σ = 0.1) and 1.2 (σ = 0.1/√3): optimum x = (1·1.0 + 3·1.2) / 4.
  PoseGraph g;
  AddNodeAt(&g, 0, Pose2());
  AddNodeAt(&g, 1, Pose2(0.5, 0.3, 0.2));
  g.AddEdge(MakeEdge(0, 1, Pose2(1.0, 0, 0), {0.1, 0.1, 0.1}));
  g.AddEdge(MakeEdge(0, 1, Pose2(1.2, 0, 0), {0.1 / std::sqrt(3.0), 0.1 / std::sqrt(3.0), 0.1}));
  Optimize(OptimizerOptions(), &g);
  EXPECT_NEAR(g.node(1).pose.x, 1.15, 1e-6);
  EXPECT_NEAR(g.node(1).pose.y, 0.0, 1e-6);
  // χ² at the optimum: 100·0.15² + 300·0.05² = 3.0.
  EXPECT_NEAR(EvaluateCost(CostModel::kMahalanobis, g), 3.0, 1e-6);
}

TEST(Optimizer, RobustLossLimitsAWrongLoopClosure) {
  // A straight 10-node chain; a wrong loop closure claims node 9 sits at node 0.
  auto build = [](PoseGraph* g) {
    for (int i = 0; i < 10; ++i) AddNodeAt(g, i, Pose2(i, 0, 0));
    for (int i = 0; i + 1 < 10; ++i) g->AddEdge(MakeEdge(i, i + 1, Pose2(1, 0, 0), {0.02, 0.02, 0.005}));
    g->AddEdge(MakeEdge(0, 9, Pose2(0, 0, 0), {0.02, 0.02, 0.005}, EdgeType::kLoopClosure));
  };
  PoseGraph robust, plain;
  build(&robust);
  build(&plain);
  OptimizerOptions options;
  Optimize(options, &robust);
  options.loop_closure_huber_scale = 0.0;
  Optimize(options, &plain);
  const double robust_shift = std::abs(robust.node(9).pose.x - 9.0);
  const double plain_shift = std::abs(plain.node(9).pose.x - 9.0);
  EXPECT_GT(plain_shift, 3.0);          // least squares splits the difference
  EXPECT_LT(robust_shift, plain_shift / 2);  // Huber pulls much less
}

TEST(PoseGraph, RemoveEdgesKeepsTheAdjacencyConsistent) {
  PoseGraph g;
  for (int i = 0; i < 4; ++i) AddNodeAt(&g, i, Pose2(i, 0, 0));
  for (int i = 0; i + 1 < 4; ++i) g.AddEdge(MakeEdge(i, i + 1, Pose2(1, 0, 0), {0.1, 0.1, 0.1}));
  g.AddEdge(MakeEdge(0, 3, Pose2(3.5, 0, 0), {0.1, 0.1, 0.1}, EdgeType::kLoopClosure));
  // χ² of the loop edge at the current poses: (0.5 / 0.1)² = 25.
  EXPECT_NEAR(EdgeChiSquared(g, g.edges().back()), 25.0, 1e-9);
  EXPECT_NEAR(EdgeChiSquared(g, g.edges().front()), 0.0, 1e-12);
  EXPECT_EQ(g.RemoveEdges([](const Edge& e) { return e.type == EdgeType::kLoopClosure; }), 1u);
  EXPECT_EQ(g.NumLoopClosures(), 0u);
  EXPECT_EQ(g.LinksOf(g.NumberOf(0)).size(), 1u);
  EXPECT_EQ(g.LinksOf(g.NumberOf(3)).size(), 1u);
  for (NodeId id = 0; id < 4; ++id) {
    for (const PoseGraph::Link& link : g.LinksOf(g.NumberOf(id))) {
      EXPECT_TRUE(g.edges()[link.edge].from == id || g.edges()[link.edge].to == id);
    }
  }
  EXPECT_EQ(g.RemoveEdges([](const Edge&) { return false; }), 0u);
}

// The numbered links list, for each node, the edges that touch it in edge order, through
// additions, a removal and a copy; ids out of order get numbers in the order they were added.
TEST(PoseGraph, LinksMirrorTheEdgesThroughRemovalsAndCopies) {
  PoseGraph g;
  const std::vector<NodeId> ids = {40, 7, 19, 3};
  for (size_t i = 0; i < ids.size(); ++i) AddNodeAt(&g, ids[i], Pose2(static_cast<double>(i), 0, 0));
  g.AddEdge(MakeEdge(40, 7, Pose2(1, 0, 0), {0.1, 0.1, 0.1}));
  g.AddEdge(MakeEdge(19, 7, Pose2(-1, 0, 0), {0.1, 0.1, 0.1}));
  g.AddEdge(MakeEdge(19, 3, Pose2(1, 0, 0), {0.1, 0.1, 0.1}));
  g.AddEdge(MakeEdge(40, 3, Pose2(3, 0, 0), {0.1, 0.1, 0.1}, EdgeType::kLoopClosure));
  auto expect_mirrored = [](const PoseGraph& graph) {
    ASSERT_EQ(graph.NumNodes(), graph.nodes().size());
    for (const auto& [id, node] : graph.nodes()) {
      const uint32_t number = graph.NumberOf(id);
      EXPECT_EQ(graph.IdOf(number), id);
      std::vector<size_t> edges;  // touching `id`, by brute force
      for (size_t k = 0; k < graph.edges().size(); ++k) {
        if (graph.edges()[k].from == id || graph.edges()[k].to == id) edges.push_back(k);
      }
      const auto& links = graph.LinksOf(number);
      ASSERT_EQ(links.size(), edges.size()) << id;
      for (size_t k = 0; k < links.size(); ++k) {
        const Edge& e = graph.edges()[edges[k]];
        EXPECT_EQ(links[k].edge, edges[k]);
        EXPECT_EQ(links[k].backwards, e.to == id);
        EXPECT_EQ(graph.IdOf(links[k].other), e.to == id ? e.from : e.to);
      }
    }
  };
  EXPECT_EQ(g.NumberOf(40), 0u);
  EXPECT_EQ(g.NumberOf(3), 3u);
  EXPECT_THROW(g.NumberOf(8), std::out_of_range);
  expect_mirrored(g);
  ASSERT_EQ(g.LinksOf(g.NumberOf(7)).size(), 2u);
  EXPECT_TRUE(g.LinksOf(g.NumberOf(7))[0].backwards);  // 40 -> 7 arrives at 7
  g.RemoveEdges([](const Edge& e) { return e.from == 19 && e.to == 7; });
  expect_mirrored(g);
  EXPECT_EQ(g.LinksOf(g.NumberOf(7)).size(), 1u);
  const PoseGraph copy = g;
  expect_mirrored(copy);
  g.Clear();
  EXPECT_EQ(g.NumNodes(), 0u);
  AddNodeAt(&g, 5, Pose2());
  EXPECT_EQ(g.NumberOf(5), 0u);
}

// The covariance kept per edge follows its edge through a removal (index for index) and a copy.
TEST(PoseGraph, EachEdgeKeepsItsOwnCovarianceThroughRemovalsAndCopies) {
  PoseGraph g;
  for (int i = 0; i < 6; ++i) AddNodeAt(&g, i, Pose2(i, 0, 0));
  for (int i = 0; i + 1 < 6; ++i) {
    g.AddEdge(MakeEdge(i, i + 1, Pose2(1, 0, 0), {0.1 * (i + 1), 0.05, 0.01 * (i + 1)},
                       i % 2 ? EdgeType::kLoopClosure : EdgeType::kOdometry));
  }
  const auto all_match = [](const PoseGraph& graph) {
    for (size_t i = 0; i < graph.edges().size(); ++i) {
      if (graph.EdgeCovariance(i) != graph.edges()[i].Covariance()) return false;
    }
    return true;
  };
  EXPECT_TRUE(all_match(g));
  EXPECT_EQ(g.RemoveEdges([](const Edge& e) { return e.type == EdgeType::kLoopClosure; }), 2u);
  ASSERT_EQ(g.edges().size(), 3u);
  EXPECT_TRUE(all_match(g));
  EXPECT_NEAR(g.EdgeCovariance(2)(0, 0), 0.25, 1e-12);  // the 5th edge's (σ = 0.5) is now the 3rd
  const PoseGraph copy = g;
  EXPECT_TRUE(all_match(copy));
}

// The nodes a walk over the edges list reaches from `start` (independent of the union-find).
std::set<NodeId> WalkFrom(const PoseGraph& graph, NodeId start) {
  std::set<NodeId> reached{start};
  for (bool grew = true; grew;) {
    grew = false;
    for (const Edge& e : graph.edges()) {
      if (reached.count(e.from) != reached.count(e.to)) grew |= reached.insert(e.from).second | reached.insert(e.to).second;
    }
  }
  return reached;
}

// Connected (the union-find kept with the edges), ComponentOf and ConnectedComponents agree with
// a walk over the edges for every pair of nodes, through merges of components, a removal that
// splits one, a copy and Clear.
TEST(PoseGraph, ConnectedAgreesWithAWalkThroughMergesSplitsAndCopies) {
  std::mt19937 rng(3);
  PoseGraph g;
  const int n = 40;
  for (int i = 0; i < n; ++i) AddNodeAt(&g, 100 - i, Pose2(i, 0, 0));  // numbers run opposite to ids
  auto expect_agrees = [](const PoseGraph& graph) {
    const std::map<NodeId, NodeId> label = ConnectedComponents(graph);
    ASSERT_EQ(label.size(), graph.nodes().size());
    for (const auto& [a, node_a] : graph.nodes()) {
      const std::set<NodeId> component = WalkFrom(graph, a);
      ASSERT_EQ(ComponentOf(graph, a), component) << a;
      ASSERT_EQ(graph.ComponentSize(graph.NumberOf(a)), component.size()) << a;
      ASSERT_EQ(label.at(a), *component.begin()) << a;  // labelled by the smallest id
      for (const auto& [b, node_b] : graph.nodes()) {
        ASSERT_EQ(graph.Connected(graph.NumberOf(a), graph.NumberOf(b)), component.count(b) == 1) << a << " " << b;
      }
    }
  };
  expect_agrees(g);  // no edges: every node alone
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int k = 0; k < 30; ++k) {
    const int a = pick(rng), b = pick(rng);
    if (a == b) continue;
    g.AddEdge(MakeEdge(100 - a, 100 - b, Pose2(1, 0, 0), {0.1, 0.1, 0.1},
                       k % 3 ? EdgeType::kOdometry : EdgeType::kLoopClosure));
    expect_agrees(g);
  }
  size_t components = 0;
  for (uint32_t i = 0; i < g.NumNodes(); ++i) components += g.ComponentRoot(i) == i;
  EXPECT_GT(components, 1u) << "the draw should leave several components";
  EXPECT_GT(g.RemoveEdges([](const Edge& e) { return e.type == EdgeType::kLoopClosure; }), 0u);
  expect_agrees(g);
  const PoseGraph copy = g;
  expect_agrees(copy);
  g.Clear();
  AddNodeAt(&g, 1, Pose2());
  AddNodeAt(&g, 2, Pose2());
  EXPECT_FALSE(g.Connected(0, 1));
  g.AddEdge(MakeEdge(1, 2, Pose2(1, 0, 0), {0.1, 0.1, 0.1}));
  EXPECT_TRUE(g.Connected(0, 1));
}

// A chain 0 → 1 → ... → n with random relative poses (exact measurements).
PoseGraph RandomChain(int n, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PoseGraph g;
  Pose2 pose;
  AddNodeAt(&g, 0, pose);
  for (int i = 1; i <= n; ++i) {
    const Pose2 z(1.0 + 0.5 * u(*rng), 0.5 * u(*rng), 0.6 * u(*rng));
    pose = geometry::Compose(pose, z);
    AddNodeAt(&g, i, pose);
    g.AddEdge(MakeEdge(i - 1, i, z, {0.05 + 0.02 * u(*rng), 0.04, 0.01 + 0.005 * u(*rng)}));
  }
  return g;
}

TEST(RelativeCovariance, ChainEqualsCompoundingAndExactMarginal) {
  std::mt19937 rng(5);
  const PoseGraph g = RandomChain(8, &rng);
  // By hand: compound the edge covariances from node 2 to node 7.
  geometry::UncertainPose2 compounded;
  for (int i = 2; i < 7; ++i) {
    const Edge& e = g.edges()[i];
    compounded = geometry::Compose(compounded, geometry::UncertainPose2{e.measurement, e.Covariance()});
  }
  const auto path = PathCovariance(g, 2, 7);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->path, (std::vector<NodeId>{2, 3, 4, 5, 6, 7}));
  EXPECT_LT((path->relative.covariance - compounded.covariance).norm(), 1e-12);
  EXPECT_LT(PoseError(path->relative.mean, geometry::Between(g.node(2).pose, g.node(7).pose)), 1e-9);
  // On a tree the first-order exact marginal is the same matrix.
  const auto exact = ExactRelativeCovariance(g, 2, 7);
  ASSERT_TRUE(exact.has_value());
  EXPECT_LT((*exact - compounded.covariance).norm() / compounded.covariance.norm(), 1e-6);
  // And traversed backwards it is the inverse's covariance.
  const auto back = PathCovariance(g, 7, 2);
  ASSERT_TRUE(back.has_value());
  EXPECT_LT((back->relative.covariance - geometry::Inverse(compounded).covariance).norm(), 1e-10);
}

// A component of 1,501 nodes with its gauge fixed is factored sparsely (0.03 s here; the dense
// SVD took 330 s): on a tree the exact marginal still equals compounding along the path.
TEST(RelativeCovariance, TheExactMarginalOfALargeComponentEqualsCompoundingOnATree) {
  std::mt19937 rng(3);
  const PoseGraph g = RandomChain(1500, &rng);
  const auto path = PathCovariance(g, 100, 1400);
  ASSERT_TRUE(path.has_value());
  const auto exact = ExactRelativeCovariance(g, 100, 1400);
  ASSERT_TRUE(exact.has_value());
  EXPECT_LT((*exact - path->relative.covariance).norm() / path->relative.covariance.norm(), 1e-6);
}

TEST(RelativeCovariance, LoopTakesTheLeastTracePathAndBoundsTheExactMarginal) {
  std::mt19937 rng(9);
  PoseGraph g = RandomChain(10, &rng);
  // A precise loop closure 0 → 10 makes the short way round much more certain for nodes near 10.
  Edge loop = MakeEdge(0, 10, geometry::Between(g.node(0).pose, g.node(10).pose), {0.01, 0.01, 0.002},
                       EdgeType::kLoopClosure);
  g.AddEdge(loop);
  const auto path = PathCovariance(g, 0, 9);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->path, (std::vector<NodeId>{0, 10, 9}));
  const auto exact = ExactRelativeCovariance(g, 0, 9);
  ASSERT_TRUE(exact.has_value());
  // Fusing both ways round is more certain than any single path.
  EXPECT_LT(exact->trace(), path->trace);
  EXPECT_GT(exact->trace(), 0.3 * path->trace);
  // The gate: with max_trace below node 9's trace it is not reported.
  PathCovarianceOptions gate;
  gate.max_trace = path->trace * 0.99;
  const auto all = PathCovariances(g, 0, gate);
  EXPECT_EQ(all.count(9), 0u);
  EXPECT_EQ(all.count(10), 1u);
  EXPECT_EQ(all.count(0), 1u);
  EXPECT_DOUBLE_EQ(all.at(0).trace, 0.0);
  // Unreachable and unknown nodes.
  AddNodeAt(&g, 99, Pose2());
  EXPECT_FALSE(PathCovariance(g, 0, 99).has_value());
  EXPECT_FALSE(PathCovariance(g, 0, 1234).has_value());
  // Another component (an island: its own loose chain, no fixed node) leaves the exact marginal
  // as it was, and has none with the first.
  AddNodeAt(&g, 100, Pose2(5, 5, 0));
  g.AddEdge(MakeEdge(99, 100, Pose2(5, 5, 0), {0.5, 0.5, 0.1}));
  const auto with_island = ExactRelativeCovariance(g, 0, 9);
  ASSERT_TRUE(with_island.has_value());
  EXPECT_LT((*with_island - *exact).norm(), 1e-12 * exact->norm());
  EXPECT_FALSE(ExactRelativeCovariance(g, 0, 100).has_value());
  EXPECT_TRUE(ExactRelativeCovariance(g, 99, 100).has_value());
  // The island has no fixed node: it is factored densely, which is refused beyond a size.
  EXPECT_FALSE(ExactRelativeCovariance(g, 99, 100, 1).has_value());
  EXPECT_TRUE(ExactRelativeCovariance(g, 0, 9, 1).has_value()) << "the fixed component is factored sparsely at any size";
}

// Targets: the search stops once they are settled, with the same labels as a full search, and
// returns only them.
TEST(RelativeCovariance, TargetsEndTheSearchWithTheSameLabels) {
  std::mt19937 rng(11);
  PoseGraph g = RandomChain(30, &rng);
  g.AddEdge(MakeEdge(0, 20, geometry::Between(g.node(0).pose, g.node(20).pose), {0.01, 0.01, 0.002},
                     EdgeType::kLoopClosure));
  const auto all = PathCovariances(g, 5);
  ASSERT_EQ(all.size(), 31u);
  PathCovarianceOptions options;
  options.targets = {21, 3, 12345};  // 12345 is not in the graph: ignored
  const auto some = PathCovariances(g, 5, options);
  for (NodeId t : {21, 3}) {
    ASSERT_EQ(some.count(t), 1u) << t;
    EXPECT_EQ(some.at(t).trace, all.at(t).trace) << t;
    EXPECT_EQ(some.at(t).relative.mean.vector(), all.at(t).relative.mean.vector()) << t;
    EXPECT_EQ(some.at(t).relative.covariance, all.at(t).relative.covariance) << t;
  }
  EXPECT_EQ(some.size(), 2u) << "the result holds the targets reached, nothing else";
  options.targets = {12345};  // none in the graph: nothing to search
  EXPECT_TRUE(PathCovariances(g, 5, options).empty());
}

// A target in another component (an island of the store) is out of reach from the start: the
// search ends at the last reachable target instead of settling the whole component.
TEST(RelativeCovariance, ATargetOnAnIslandDoesNotProlongTheSearch) {
  std::mt19937 rng(5);
  PoseGraph g = RandomChain(200, &rng);
  for (NodeId id = 1000; id < 1003; ++id) AddNodeAt(&g, id, Pose2(0.5 * static_cast<double>(id - 1000), 1, 0));
  g.AddEdge(MakeEdge(1000, 1001, Pose2(0.5, 0, 0), {0.1, 0.1, 0.1}));  // the island: 1000-1001, and 1002 alone
  const auto all = PathCovariances(g, 0);
  ASSERT_EQ(all.size(), 201u);
  PathCovarianceOptions options;
  size_t settled = 0;
  options.settled_count = &settled;
  options.targets = {3, 1001, 1002};
  const auto some = PathCovariances(g, 0, options);
  ASSERT_EQ(some.size(), 1u);
  EXPECT_EQ(some.at(3).relative.covariance, all.at(3).relative.covariance);
  EXPECT_EQ(settled, 4u) << "nodes 0..3 along the chain, then the search ends";
  options.targets = {1001};
  EXPECT_TRUE(PathCovariances(g, 0, options).empty());
  EXPECT_EQ(settled, 0u);
  options.targets = {1000};  // from the island, its own node is reached
  EXPECT_EQ(PathCovariances(g, 1001, options).count(1000), 1u);
}

// tr Σ can shrink along a path: a turn (σθ 0.06 rad), 4 m out, then turned round and back to the
// start. Σ(0, 3) is again about the turn's own 0.06², though Σ(0, 2) is 17 times more, so a gate
// that cut paths at tr Σ > max_trace never reached node 3 (found by a review, 2026-12-18).
TEST(RelativeCovariance, TheGateReachesANodeBeyondAMoreUncertainOne) {
  PoseGraph g;
  AddNodeAt(&g, 0, Pose2(0, 0, 0));
  AddNodeAt(&g, 1, Pose2(0, 0, 0));
  AddNodeAt(&g, 2, Pose2(4, 0, 0));
  AddNodeAt(&g, 3, Pose2(0, 0, M_PI));
  g.AddEdge(MakeEdge(0, 1, Pose2(0, 0, 0), {1e-3, 1e-3, 0.06}));
  g.AddEdge(MakeEdge(1, 2, Pose2(4, 0, 0), {1e-3, 1e-3, 1e-3}));
  g.AddEdge(MakeEdge(2, 3, Pose2(-4, 0, M_PI), {1e-3, 1e-3, 1e-3}));
  const auto all = PathCovariances(g, 0);
  ASSERT_EQ(all.size(), 4u);
  // By hand: the turn's 0.06² = 0.0036 rad², at node 2 its 4 m lever, 16 · 0.0036 m² more.
  EXPECT_NEAR(all.at(2).trace, 17 * 0.0036, 1e-3);
  EXPECT_NEAR(all.at(3).trace, 0.0036, 1e-4);
  PathCovarianceOptions gate;
  gate.max_trace = 0.05;
  const auto gated = PathCovariances(g, 0, gate);
  EXPECT_EQ(gated.count(3), 1u) << "node 3 lies inside the gate, behind node 2 outside it";
  EXPECT_EQ(gated.count(2), 0u) << "node 2 is outside the gate: settled, not reported";
  ASSERT_EQ(gated.size(), 3u);
  EXPECT_EQ(gated.at(3).relative.covariance, all.at(3).relative.covariance);
}

// On a tree (one path to each node) the gated search reports exactly the nodes of the ungated one
// with tr Σ ≤ max_trace, with the same labels: the cut loses nothing, whatever the turns.
TEST(RelativeCovariance, OnATreeTheGateLosesNoNodeUnderIt) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int tree = 0; tree < 30; ++tree) {
    PoseGraph g;
    AddNodeAt(&g, 0, Pose2());
    for (NodeId id = 1; id < 60; ++id) {
      const NodeId parent = std::uniform_int_distribution<NodeId>(std::max<NodeId>(0, id - 4), id - 1)(rng);
      // Long arms with turns of up to ±π: traces rise and fall again along the branches.
      const Pose2 z(2.0 * u(rng), 2.0 * u(rng), M_PI * u(rng));
      AddNodeAt(&g, id, geometry::Compose(g.node(parent).pose, z));
      g.AddEdge(MakeEdge(parent, id, z, {0.01, 0.01, 0.02 + 0.01 * u(rng)}));
    }
    const auto all = PathCovariances(g, 0);
    for (double max_trace : {0.02, 0.1, 0.5}) {
      PathCovarianceOptions gate;
      gate.max_trace = max_trace;
      const auto gated = PathCovariances(g, 0, gate);
      size_t under = 0;
      for (const auto& [id, r] : all) {
        if (r.trace > max_trace) continue;
        ++under;
        ASSERT_EQ(gated.count(id), 1u) << "tree " << tree << " node " << id << " trace " << r.trace;
        EXPECT_EQ(gated.at(id).relative.covariance, r.relative.covariance);
      }
      EXPECT_EQ(gated.size(), under) << "nothing over the gate is reported";
    }
  }
}

// From several sources at once (Eq. 7's min over landmarks): on a straight chain, where tr Σ grows
// monotonically away from every source, each node's label is exactly that of the least uncertain
// single-source search, from that source, with its path.
TEST(RelativeCovariance, FromAnyIsTheLeastOfTheSingleSourceSearches) {
  PoseGraph g;
  for (NodeId id = 0; id < 50; ++id) {
    AddNodeAt(&g, id, Pose2(0.5 * static_cast<double>(id), 0, 0));
    if (id > 0) g.AddEdge(MakeEdge(id - 1, id, Pose2(0.5, 0, 0), {0.02 + 0.001 * static_cast<double>(id % 7), 0.03, 0.01}));
  }
  const std::vector<NodeId> sources = {5, 30, 44};
  std::map<NodeId, std::map<NodeId, RelativeUncertainty>> single;
  for (NodeId source : sources) single[source] = PathCovariances(g, source);
  PathCovarianceOptions options;
  options.record_paths = true;
  const auto any = PathCovariancesFromAny(g, sources, options);
  ASSERT_EQ(any.size(), 50u);
  for (const auto& [id, label] : any) {
    NodeId best = sources[0];
    for (NodeId source : sources) {
      if (single[source].at(id).trace < single[best].at(id).trace) best = source;
    }
    EXPECT_EQ(label.from, best) << "node " << id;
    EXPECT_EQ(label.relative.covariance, single[best].at(id).relative.covariance) << "node " << id;
    ASSERT_FALSE(label.path.empty());
    EXPECT_EQ(label.path.front(), best);
    EXPECT_EQ(label.path.back(), id);
    EXPECT_EQ(label.path.size(), static_cast<size_t>(std::abs(id - best)) + 1) << "node " << id;
  }
}

}  // namespace
}  // namespace pose_graph
}  // namespace lifelong_mapping
