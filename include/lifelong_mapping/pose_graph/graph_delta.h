// Graph deltas: what changed in a pose graph since the last time it was sent, so that a consumer
// in another process (local_maps_node, pruning_node) keeps a replica by applying changes, O(change)
// per keyframe, instead of receiving and rebuilding the whole graph, O(graph) per keyframe (some
// 3.5 s at 144,000 nodes: docs/design.md, "One long session: what grows").
//
// A keyframe adds a node and its edges; an optimization moves poses; a rejected loop closure
// removes an edge. The writer sends the first two as a delta (nodes and edges in the order they
// were added, so the replica numbers its nodes as the original does, and the nodes whose pose or
// fixed flag changed) and anything else (edges removed, the graph replaced) as the whole graph.
// Deltas are numbered: the replica applies revision r only on top of revision r - 1, and reports
// a gap otherwise (a message lost, a writer restarted), which the caller mends by fetching the
// whole graph (slam_graph_node's ~get_graph).
#ifndef LIFELONG_MAPPING_POSE_GRAPH_GRAPH_DELTA_H_
#define LIFELONG_MAPPING_POSE_GRAPH_GRAPH_DELTA_H_

#include <cstdint>
#include <vector>

#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace pose_graph {

struct GraphDelta {
  uint64_t origin = 0;    // the writer's run: revisions count within one
  uint64_t revision = 0;  // 1, 2, ...: applies to revision - 1 (unless full)
  bool full = false;      // nodes and edges are the whole graph; moved is empty
  std::vector<Node> nodes;   // added, in the order the graph added them
  std::vector<Edge> edges;   // added, in order
  std::vector<Node> moved;   // nodes already sent whose pose, fixed flag, session or stamp changed

  // Nothing changed: such a delta keeps the revision before it and need not be sent.
  bool empty() const { return !full && nodes.empty() && edges.empty() && moved.empty(); }
};

// The sending side. Keeps a copy of what it sent (40 B per node): Next() compares every node with
// it, O(V), and copies only the change; when no node changed since the last Next()
// (PoseGraph::node_epoch, as between optimizations), it compares none: O(nodes added).
class GraphDeltaWriter {
 public:
  // `origin` tells this writer's deltas from an earlier run's (e.g. its start time in ns).
  explicit GraphDeltaWriter(uint64_t origin) : origin_(origin) {}
  // The change from the graph last passed to Next() to `graph` (the whole graph the first time,
  // or when `whole`), numbered with the next revision; empty, with the revision unchanged, when
  // nothing changed.
  GraphDelta Next(const PoseGraph& graph, bool whole = false);
  // The whole graph, numbered with the revision last returned by Next() (0 before any): what a
  // replica that found a gap is reset to; later deltas apply on top of it.
  GraphDelta Whole(const PoseGraph& graph) const;
  uint64_t origin() const { return origin_; }
  uint64_t revision() const { return revision_; }

 private:
  uint64_t origin_;
  uint64_t revision_ = 0;
  std::vector<Node> sent_;    // by node number (PoseGraph::NumberOf)
  size_t sent_edges_ = 0;
  Edge last_sent_edge_;
  uint64_t sent_epoch_ = 0;   // PoseGraph::removal_epoch() of the graph sent
  uint64_t sent_node_epoch_ = 0;  // and its PoseGraph::node_epoch()
};

// The receiving side: a graph kept equal to the writer's.
class GraphReplica {
 public:
  enum class Result {
    kApplied,  // the graph is the writer's at delta.revision
    kStale,    // a delta the replica holds already (revision <= its own): ignored
    kGap       // neither the next revision nor full: ignored; fetch Whole() and Apply it
  };
  // Applies a delta or a whole graph; throws std::invalid_argument if one that should apply does
  // not fit (an edge to an unknown node or with an information matrix PoseGraph refuses, a moved
  // node that does not exist, a node added twice), and then leaves the replica as it was: the
  // last good graph stays, and the next delta is a gap (a whole graph mends it).
  Result Apply(const GraphDelta& delta);
  const PoseGraph& graph() const { return graph_; }
  bool has_graph() const { return has_graph_; }
  uint64_t origin() const { return origin_; }
  uint64_t revision() const { return revision_; }

 private:
  PoseGraph graph_;
  bool has_graph_ = false;
  uint64_t origin_ = 0;
  uint64_t revision_ = 0;
};

}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_GRAPH_DELTA_H_
