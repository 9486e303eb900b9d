// Graph deltas (graph_delta.h): a replica fed the writer's deltas equals the writer's graph after
// every change — node for node, edge for edge, with the same node numbers — over random histories
// of keyframes, loop closures, optimizations, rejected loop closures and replaced graphs; deltas
// hold only the change; gaps, stale and foreign deltas are told apart.
#include <gtest/gtest.h>

#include <random>

#include "lifelong_mapping/pose_graph/graph_delta.h"

namespace lifelong_mapping {
namespace pose_graph {
namespace {

using geometry::Pose2;

Edge MakeEdge(NodeId from, NodeId to, EdgeType type, double x) {
  Edge e;
  e.from = from;
  e.to = to;
  e.measurement = Pose2(x, 0.1 + 0.01 * static_cast<double>(to % 7), 0.05 - 0.01 * static_cast<double>(from % 5));
  e.information = Eigen::Vector3d(100.0, 200.0, 400.0).asDiagonal();
  e.type = type;
  return e;
}

// Adds node `id` after the last one, joined to it by an odometry edge (a keyframe).
void AddKeyframe(PoseGraph* g, NodeId id, int session = 1) {
  Node n;
  n.id = id;
  n.session = session;
  n.stamp = 0.5 * static_cast<double>(id);
  n.pose = Pose2(0.3 * static_cast<double>(id), 0.0, 0.0);
  const bool first = g->nodes().empty();
  const NodeId last = first ? 0 : g->IdOf(static_cast<uint32_t>(g->NumNodes() - 1));
  g->AddNode(n);
  if (!first) g->AddEdge(MakeEdge(last, id, EdgeType::kOdometry, 0.3));
}

void ExpectSameGraph(const PoseGraph& want, const PoseGraph& got) {
  ASSERT_EQ(want.NumNodes(), got.NumNodes());
  for (uint32_t n = 0; n < want.NumNodes(); ++n) {
    ASSERT_EQ(want.IdOf(n), got.IdOf(n)) << "number " << n;
    const Node& a = want.node(want.IdOf(n));
    const Node& b = got.node(got.IdOf(n));
    EXPECT_EQ(a.session, b.session);
    EXPECT_EQ(a.stamp, b.stamp);
    EXPECT_EQ(a.pose.x, b.pose.x);
    EXPECT_EQ(a.pose.y, b.pose.y);
    EXPECT_EQ(a.pose.theta, b.pose.theta);
    EXPECT_EQ(a.fixed, b.fixed) << "node " << a.id;
    EXPECT_EQ(want.ComponentSize(n), got.ComponentSize(n));
  }
  ASSERT_EQ(want.edges().size(), got.edges().size());
  for (size_t i = 0; i < want.edges().size(); ++i) {
    const Edge& a = want.edges()[i];
    const Edge& b = got.edges()[i];
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.measurement.vector(), b.measurement.vector());
    EXPECT_EQ(a.information, b.information);
  }
}

TEST(GraphDelta, TheFirstDeltaIsTheWholeGraphAndAKeyframeAfterItOnlyItself) {
  PoseGraph g;
  for (NodeId id = 1; id <= 1000; ++id) AddKeyframe(&g, id);
  GraphDeltaWriter writer(7);
  GraphReplica replica;
  const GraphDelta first = writer.Next(g);
  EXPECT_TRUE(first.full);
  EXPECT_EQ(first.nodes.size(), 1000u);
  EXPECT_EQ(first.edges.size(), 999u);
  ASSERT_EQ(replica.Apply(first), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());

  AddKeyframe(&g, 1001);
  g.AddEdge(MakeEdge(3, 1001, EdgeType::kLoopClosure, 0.0));
  const GraphDelta keyframe = writer.Next(g);
  EXPECT_FALSE(keyframe.full);
  EXPECT_EQ(keyframe.revision, 2u);
  ASSERT_EQ(keyframe.nodes.size(), 1u);
  EXPECT_EQ(keyframe.nodes[0].id, 1001);
  EXPECT_EQ(keyframe.edges.size(), 2u);
  EXPECT_TRUE(keyframe.moved.empty());
  ASSERT_EQ(replica.Apply(keyframe), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());

  // Nothing changed: an empty delta, not numbered (nothing to send; applied, it is stale).
  const GraphDelta none = writer.Next(g);
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(none.revision, 2u);
  EXPECT_EQ(writer.revision(), 2u);
  EXPECT_EQ(replica.Apply(none), GraphReplica::Result::kStale);
  EXPECT_EQ(replica.revision(), 2u);
  // Asked for whole (slam_graph_node's final update): the whole graph, numbered.
  const GraphDelta whole = writer.Next(g, true);
  EXPECT_TRUE(whole.full);
  EXPECT_EQ(whole.revision, 3u);
  EXPECT_EQ(whole.nodes.size(), 1001u);
  ASSERT_EQ(replica.Apply(whole), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());
}

TEST(GraphDelta, AnOptimizationSendsTheNodesItMovedAndARejectedLoopClosureTheWholeGraph) {
  PoseGraph g;
  for (NodeId id = 10; id < 60; ++id) AddKeyframe(&g, id);
  g.AddEdge(MakeEdge(12, 59, EdgeType::kLoopClosure, 0.2));
  GraphDeltaWriter writer(1);
  GraphReplica replica;
  ASSERT_EQ(replica.Apply(writer.Next(g)), GraphReplica::Result::kApplied);

  for (NodeId id = 30; id < 40; ++id) g.mutable_node(id).pose.y += 0.01;  // ten moved
  g.mutable_node(45).fixed = true;                                          // and a gauge
  const GraphDelta optimized = writer.Next(g);
  EXPECT_FALSE(optimized.full);
  EXPECT_EQ(optimized.moved.size(), 11u);
  EXPECT_TRUE(optimized.nodes.empty() && optimized.edges.empty());
  ASSERT_EQ(replica.Apply(optimized), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());

  const uint64_t epoch = g.removal_epoch();
  EXPECT_EQ(g.RemoveEdges([](const Edge& e) { return e.type == EdgeType::kPrior; }), 0u);
  EXPECT_EQ(g.removal_epoch(), epoch) << "nothing removed, nothing to resend";
  EXPECT_EQ(g.RemoveEdges([](const Edge& e) { return e.type == EdgeType::kLoopClosure; }), 1u);
  EXPECT_NE(g.removal_epoch(), epoch);
  AddKeyframe(&g, 60);  // as many edges as before: only the epoch tells
  const GraphDelta rejected = writer.Next(g);
  EXPECT_TRUE(rejected.full);
  ASSERT_EQ(replica.Apply(rejected), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());
  EXPECT_EQ(replica.graph().NumLoopClosures(), 0u);
}

// The writer compares the nodes it sent only when PoseGraph::node_epoch() changed: adding nodes
// and edges does not change it, mutable_node() does, so a node changed after many keyframes that
// changed none is still sent; and so is one changed after an earlier copy was assigned back.
TEST(GraphDelta, TheNodeEpochChangesWithWhatCanChangeANodeSent) {
  PoseGraph g;
  for (NodeId id = 0; id < 20; ++id) AddKeyframe(&g, id);
  const uint64_t epoch = g.node_epoch();
  g.AddEdge(MakeEdge(2, 19, EdgeType::kLoopClosure, 0.2));
  AddKeyframe(&g, 20);
  (void)g.node(5);
  EXPECT_EQ(g.node_epoch(), epoch) << "adding and reading change no node";
  g.mutable_node(5);
  EXPECT_NE(g.node_epoch(), epoch);

  GraphDeltaWriter writer(1);
  GraphReplica replica;
  ASSERT_EQ(replica.Apply(writer.Next(g)), GraphReplica::Result::kApplied);
  for (NodeId id = 21; id < 60; ++id) {
    AddKeyframe(&g, id);
    const GraphDelta keyframe = writer.Next(g);
    EXPECT_TRUE(keyframe.moved.empty());
    ASSERT_EQ(replica.Apply(keyframe), GraphReplica::Result::kApplied);
  }
  g.mutable_node(7).pose.x += 0.5;
  AddKeyframe(&g, 60);
  const GraphDelta moved = writer.Next(g);
  ASSERT_EQ(moved.moved.size(), 1u);
  EXPECT_EQ(moved.moved[0].id, 7);
  EXPECT_EQ(moved.nodes.size(), 1u);
  ASSERT_EQ(replica.Apply(moved), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());

  // Sent, copied, changed and sent, the copy assigned back and changed once: still seen.
  const PoseGraph copy = g;
  g.mutable_node(9).pose.y += 0.25;
  ASSERT_EQ(replica.Apply(writer.Next(g)), GraphReplica::Result::kApplied);
  g = copy;
  g.mutable_node(12).pose.x -= 0.5;
  const GraphDelta after_copy = writer.Next(g);
  EXPECT_EQ(after_copy.moved.size(), 2u) << "node 9 back where it was and node 12 moved";
  ASSERT_EQ(replica.Apply(after_copy), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());
}

TEST(GraphDelta, AReplicaFollowsRandomHistoriesExactly) {
  std::mt19937 rng(11);
  for (int history = 0; history < 20; ++history) {
    PoseGraph g;
    NodeId next_id = 100 * history;
    GraphDeltaWriter writer(static_cast<uint64_t>(history));
    GraphReplica replica;
    size_t full = 0, deltas = 0;
    for (int step = 0; step < 200; ++step) {
      const int changes = std::uniform_int_distribution<int>(0, 3)(rng);
      bool expect_full = step == 0;
      for (int c = 0; c < changes; ++c) {
        const int what = std::uniform_int_distribution<int>(0, 99)(rng);
        if (what < 55 || g.NumNodes() < 3) {
          AddKeyframe(&g, next_id++, 1 + history % 3);
        } else if (what < 75) {
          const uint32_t a = std::uniform_int_distribution<uint32_t>(0, static_cast<uint32_t>(g.NumNodes() - 2))(rng);
          g.AddEdge(MakeEdge(g.IdOf(a), g.IdOf(static_cast<uint32_t>(g.NumNodes() - 1)), EdgeType::kLoopClosure, 0.1 * a));
        } else if (what < 90) {
          for (const auto& entry : g.nodes()) {
            if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) g.mutable_node(entry.first).pose.theta += 0.001;
          }
        } else if (what < 96) {
          if (g.RemoveEdges([](const Edge& e) { return e.type == EdgeType::kLoopClosure; }) > 0) expect_full = true;
        } else {  // the graph replaced by another (a reduction, a store loaded)
          PoseGraph other;
          for (int k = 0; k < 5; ++k) AddKeyframe(&other, next_id++);
          g = other;
          expect_full = true;
        }
      }
      const GraphDelta delta = writer.Next(g);
      if (expect_full) {
        EXPECT_TRUE(delta.full) << "history " << history << " step " << step;
      }
      full += delta.full;
      ++deltas;
      ASSERT_EQ(replica.Apply(delta), delta.empty() ? GraphReplica::Result::kStale : GraphReplica::Result::kApplied);
      ExpectSameGraph(g, replica.graph());
      if (HasFailure()) return;
    }
    EXPECT_LT(full, deltas / 4) << "most changes are sent as deltas";
  }
}

TEST(GraphDelta, GapsStaleDeltasAndAnotherRunAreToldApart) {
  PoseGraph g;
  for (NodeId id = 1; id <= 20; ++id) AddKeyframe(&g, id);
  GraphDeltaWriter writer(5);
  GraphReplica replica;
  // A replica that starts after the writer: its first message is a delta, a gap.
  AddKeyframe(&g, 21);
  writer.Next(g);
  AddKeyframe(&g, 22);
  const GraphDelta second = writer.Next(g);
  EXPECT_EQ(replica.Apply(second), GraphReplica::Result::kGap);
  EXPECT_FALSE(replica.has_graph());
  // Fetching the whole graph mends it; the delta it already holds is then stale.
  ASSERT_EQ(replica.Apply(writer.Whole(g)), GraphReplica::Result::kApplied);
  EXPECT_EQ(replica.revision(), 2u);
  EXPECT_EQ(replica.Apply(second), GraphReplica::Result::kStale);
  ExpectSameGraph(g, replica.graph());
  // A lost delta: the one after it is a gap and changes nothing.
  AddKeyframe(&g, 23);
  writer.Next(g);  // lost
  AddKeyframe(&g, 24);
  const GraphDelta after_loss = writer.Next(g);
  EXPECT_EQ(replica.Apply(after_loss), GraphReplica::Result::kGap);
  EXPECT_EQ(replica.graph().NumNodes(), 22u);
  ASSERT_EQ(replica.Apply(writer.Whole(g)), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());
  // The writer restarted (a new origin, revisions from 1 again): its deltas do not apply to the
  // old run's graph, its whole graph does, even at a lower revision.
  GraphDeltaWriter restarted(6);
  PoseGraph h;
  for (NodeId id = 1; id <= 3; ++id) AddKeyframe(&h, id);
  restarted.Next(h);
  AddKeyframe(&h, 4);
  EXPECT_EQ(replica.Apply(restarted.Next(h)), GraphReplica::Result::kGap);
  ASSERT_EQ(replica.Apply(restarted.Whole(h)), GraphReplica::Result::kApplied);
  EXPECT_EQ(replica.origin(), 6u);
  ExpectSameGraph(h, replica.graph());
}

TEST(GraphDelta, ADeltaThatDoesNotFitLeavesTheLastGoodGraph) {
  PoseGraph g;
  for (NodeId id = 1; id <= 5; ++id) AddKeyframe(&g, id);
  GraphDeltaWriter writer(2);
  GraphReplica replica;
  ASSERT_EQ(replica.Apply(writer.Next(g)), GraphReplica::Result::kApplied);
  const auto expect_refused = [&](const GraphDelta& bad, const std::string& why) {
    try {
      replica.Apply(bad);
      ADD_FAILURE() << "applied a delta that " << why;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
    EXPECT_TRUE(replica.has_graph());
    EXPECT_EQ(replica.revision(), 1u);
    ExpectSameGraph(g, replica.graph());  // nothing of it applied
  };
  GraphDelta bad;
  bad.origin = 2;
  bad.revision = 2;
  Node fresh;
  fresh.id = 50;
  bad.nodes.push_back(fresh);  // a node that would fit, then an edge that does not
  bad.edges.push_back(MakeEdge(1, 99, EdgeType::kLoopClosure, 0.0));
  expect_refused(bad, "unknown node 99");
  bad.edges = {MakeEdge(1, 50, EdgeType::kLoopClosure, 0.0)};
  bad.edges[0].information(0, 0) = -1.0;
  expect_refused(bad, "not symmetric positive definite");
  GraphDelta moves_unknown;
  moves_unknown.origin = 2;
  moves_unknown.revision = 2;
  Node ghost;
  ghost.id = 1234;
  moves_unknown.moved.push_back(ghost);
  expect_refused(moves_unknown, "never added");
  GraphDelta adds_twice;
  adds_twice.origin = 2;
  adds_twice.revision = 2;
  adds_twice.nodes.push_back(g.node(3));
  expect_refused(adds_twice, "twice");
  GraphDelta whole_bad = writer.Whole(g);
  whole_bad.revision = 7;
  whole_bad.edges.push_back(MakeEdge(1, 99, EdgeType::kLoopClosure, 0.0));
  expect_refused(whole_bad, "unknown node");
  // The writer's own next delta still applies on top of the graph kept.
  AddKeyframe(&g, 6);
  ASSERT_EQ(replica.Apply(writer.Next(g)), GraphReplica::Result::kApplied);
  ExpectSameGraph(g, replica.graph());
}

}  // namespace
}  // namespace pose_graph
}  // namespace lifelong_mapping
