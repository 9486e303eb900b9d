#include "lifelong_mapping/pose_graph/graph_delta.h"

#include <stdexcept>
#include <unordered_set>
#include <string>
#include <utility>

namespace lifelong_mapping {
namespace pose_graph {
namespace {

bool SameNode(const Node& a, const Node& b) {
  return a.id == b.id && a.session == b.session && a.stamp == b.stamp && a.pose.x == b.pose.x && a.pose.y == b.pose.y &&
         a.pose.theta == b.pose.theta && a.fixed == b.fixed;
}

bool SameEdge(const Edge& a, const Edge& b) {
  return a.from == b.from && a.to == b.to && a.type == b.type && a.measurement.x == b.measurement.x &&
         a.measurement.y == b.measurement.y && a.measurement.theta == b.measurement.theta && a.information == b.information;
}

// The nodes of `graph` by number (the order it added them).
std::vector<Node> NodesByNumber(const PoseGraph& graph) {
  std::vector<Node> nodes;
  nodes.reserve(graph.NumNodes());
  for (uint32_t n = 0; n < graph.NumNodes(); ++n) nodes.push_back(graph.node(graph.IdOf(n)));
  return nodes;
}

}  // namespace

GraphDelta GraphDeltaWriter::Next(const PoseGraph& graph, bool whole) {
  GraphDelta delta;
  delta.origin = origin_;
  delta.revision = ++revision_;
  // Appending is enough only if the graph still starts with what was sent: no edge removed, no
  // node gone, the same nodes under the same numbers, the last edge sent where it was.
  bool append = !whole && revision_ > 1 && graph.removal_epoch() == sent_epoch_ && graph.NumNodes() >= sent_.size() &&
                graph.edges().size() >= sent_edges_ &&
                (sent_edges_ == 0 || SameEdge(graph.edges()[sent_edges_ - 1], last_sent_edge_));
  // No node sent can have changed if mutable_node() was not called since (O(1) per keyframe).
  if (append && graph.node_epoch() != sent_node_epoch_) {
    for (const auto& [id, node] : graph.nodes()) {  // O(V): a hash lookup and a compare per node
      const uint32_t number = graph.NumberOf(id);
      if (number >= sent_.size()) continue;
      Node& sent = sent_[number];
      if (sent.id != id) {
        append = false;
        break;
      }
      if (!SameNode(sent, node)) {
        delta.moved.push_back(node);
        sent = node;
      }
    }
  }
  if (!append) {
    delta = Whole(graph);
    delta.revision = revision_;
    sent_ = delta.nodes;
  } else {
    for (uint32_t n = static_cast<uint32_t>(sent_.size()); n < graph.NumNodes(); ++n) {
      delta.nodes.push_back(graph.node(graph.IdOf(n)));
      sent_.push_back(delta.nodes.back());
    }
    delta.edges.assign(graph.edges().begin() + static_cast<std::ptrdiff_t>(sent_edges_), graph.edges().end());
  }
  sent_edges_ = graph.edges().size();
  if (sent_edges_ > 0) last_sent_edge_ = graph.edges().back();
  sent_epoch_ = graph.removal_epoch();
  sent_node_epoch_ = graph.node_epoch();
  if (delta.empty()) delta.revision = --revision_;  // nothing to number
  return delta;
}

GraphDelta GraphDeltaWriter::Whole(const PoseGraph& graph) const {
  GraphDelta delta;
  delta.origin = origin_;
  delta.revision = revision_;
  delta.full = true;
  delta.nodes = NodesByNumber(graph);
  delta.edges = graph.edges();
  return delta;
}

GraphReplica::Result GraphReplica::Apply(const GraphDelta& delta) {
  const bool same_run = has_graph_ && delta.origin == origin_;
  if (delta.full) {
    if (same_run && delta.revision < revision_) return Result::kStale;
  } else {
    if (!same_run) return Result::kGap;
    if (delta.revision <= revision_) return Result::kStale;
    if (delta.revision != revision_ + 1) return Result::kGap;
  }
  const auto refuse = [&](const std::string& why) {
    return std::invalid_argument("graph " + std::string(delta.full ? "" : "delta ") + std::to_string(delta.revision) +
                                 " does not fit (" + why + "); the graph of revision " + std::to_string(revision_) +
                                 " is kept until a whole graph fits");
  };
  if (delta.full) {  // built apart and swapped in: a failure leaves the graph held
    PoseGraph graph;
    try {
      for (const Node& node : delta.nodes) graph.RestoreNode(node);
      for (const Edge& edge : delta.edges) graph.AddEdge(edge);
    } catch (const std::exception& e) {
      throw refuse(e.what());
    }
    graph_ = std::move(graph);
  } else {
    // Checked before anything changes (a copy per delta would cost what deltas save).
    std::unordered_set<NodeId> added;
    for (const Node& node : delta.moved) {
      if (!graph_.HasNode(node.id)) throw refuse("it moves node " + std::to_string(node.id) + ", which was never added");
    }
    for (const Node& node : delta.nodes) {
      if (graph_.HasNode(node.id) || !added.insert(node.id).second) throw refuse("it adds node " + std::to_string(node.id) + " twice");
    }
    for (const Edge& edge : delta.edges) {
      for (NodeId end : {edge.from, edge.to}) {
        if (!graph_.HasNode(end) && added.count(end) == 0) throw refuse("an edge names unknown node " + std::to_string(end));
      }
      if (edge.from == edge.to) throw refuse("a self edge on node " + std::to_string(edge.from));
      if (!PoseGraph::IsValidInformation(edge.information)) {
        throw refuse("edge " + std::to_string(edge.from) + "->" + std::to_string(edge.to) +
                     " has an information matrix that is not symmetric positive definite");
      }
    }
    for (const Node& node : delta.moved) graph_.mutable_node(node.id) = node;
    for (const Node& node : delta.nodes) graph_.RestoreNode(node);
    for (const Edge& edge : delta.edges) graph_.AddEdge(edge);
  }
  has_graph_ = true;
  origin_ = delta.origin;
  revision_ = delta.revision;
  return Result::kApplied;
}

}  // namespace pose_graph
}  // namespace lifelong_mapping
