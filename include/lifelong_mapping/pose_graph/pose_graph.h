// The SLAM pose graph: nodes are robot poses (one per keyframe), edges are relative-pose
// constraints with a 3x3 information matrix. Local maps (seed 000 Sec. III-A) are anchored to
// its nodes, so every consumer reads node poses from here after each optimization.
#ifndef LIFELONG_MAPPING_POSE_GRAPH_POSE_GRAPH_H_
#define LIFELONG_MAPPING_POSE_GRAPH_POSE_GRAPH_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <unordered_map>
#include <set>
#include <string>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace pose_graph {

using NodeId = int64_t;

// kReducedChain / kReducedLoop: composed by graph reduction (graph_reduction.h) from a chain of
// edges through eliminated nodes, without / with a loop closure in it.
enum class EdgeType : uint8_t {
  kOdometry = 0,
  kScanMatch = 1,
  kLoopClosure = 2,
  kPrior = 3,
  kReducedChain = 4,
  kReducedLoop = 5
};
const char* EdgeTypeName(EdgeType type);

struct Node {
  NodeId id = 0;
  int32_t session = 0;
  double stamp = 0.0;  // seconds
  geometry::Pose2 pose;
  bool fixed = false;  // held constant by the optimizer (gauge)
};

struct Edge {
  NodeId from = 0;
  NodeId to = 0;
  geometry::Pose2 measurement;  // pose of `to` in the frame of `from`
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  EdgeType type = EdgeType::kOdometry;

  Eigen::Matrix3d Covariance() const;
};

// Nodes by id (ordered) and edges in insertion order, with an adjacency index for graph search.
class PoseGraph {
 public:
  // Adds a node; its id must be new. The first node added is made fixed (the gauge).
  void AddNode(const Node& node);
  // Adds a node exactly as given, its fixed flag kept even for the first: for rebuilding a graph
  // that was saved, published or reduced, whose gauges are already decided (a merged island's
  // released gauge stays released).
  void RestoreNode(const Node& node);
  // Adds an edge between existing nodes; throws std::invalid_argument otherwise or if the
  // information matrix is not symmetric positive definite.
  void AddEdge(const Edge& edge);
  // What AddEdge requires of an information matrix: finite, symmetric, positive definite.
  static bool IsValidInformation(const Eigen::Matrix3d& information);

  bool HasNode(NodeId id) const { return nodes_.count(id) > 0; }
  const Node& node(NodeId id) const;
  // Counts as a change of the node (node_epoch()); make the change before the graph is read
  // again, not through a reference kept for later.
  Node& mutable_node(NodeId id);
  const std::map<NodeId, Node>& nodes() const { return nodes_; }
  const std::vector<Edge>& edges() const { return edges_; }
  // edges()[index].Covariance(), computed once when the edge was added (graph searches compound
  // it many times).
  const Eigen::Matrix3d& EdgeCovariance(size_t index) const { return covariances_[index]; }
  // The adjacency, for graph searches (relative_covariance.h visits thousands of nodes per call):
  // every node has a number, 0, 1, ... in the order nodes were added, and each number its edges
  // as links to the other end's number, in edge order. Arrays indexed by number then replace hash
  // maps keyed by id, and a link is read without touching the edge.
  struct Link {
    uint32_t other;   // the other end's number
    uint32_t edge;    // index into edges()
    bool backwards;   // this node is the edge's `to`: traversed, the edge is inverted
  };
  size_t NumNodes() const { return ids_.size(); }
  // The number of node `id`; throws std::out_of_range if there is none.
  uint32_t NumberOf(NodeId id) const;
  NodeId IdOf(uint32_t number) const { return ids_[number]; }
  const std::vector<Link>& LinksOf(uint32_t number) const { return links_[number]; }
  // Whether a path of edges joins two nodes (by number): a union-find kept with the edges, so a
  // search can tell at once that a target lies in another component (an island of the store).
  // O(log V) (union by size, no path compression on reads: concurrent readers stay safe).
  bool Connected(uint32_t a, uint32_t b) const { return ComponentRoot(a) == ComponentRoot(b); }
  // A number standing for its node's component (the same for every node of it until the next
  // edge is added or removed).
  uint32_t ComponentRoot(uint32_t number) const;
  // How many nodes the component of node `number` holds. O(log V).
  size_t ComponentSize(uint32_t number) const { return component_size_[ComponentRoot(number)]; }
  size_t NumLoopClosures() const;
  // Removes the edges for which `remove(edge)` is true; returns how many. O(E).
  size_t RemoveEdges(const std::function<bool(const Edge&)>& remove);
  void Clear();
  // A number that changes whenever edges are removed (RemoveEdges) or the graph is cleared, and
  // that differs between graphs built apart (a copy has its original's): a consumer that copied
  // nodes and edges by position (graph_delta.h) knows from it whether appending is still enough.
  uint64_t removal_epoch() const { return removal_epoch_; }
  // A number that changes at every call of mutable_node(), unique in the process (as
  // removal_epoch; a copy has its original's): a consumer that keeps a copy of every node
  // (graph_delta.h) knows from an unchanged number that no node it holds changed, without
  // comparing them, even if a copy of the graph was assigned back meanwhile (a count could come
  // back to the same value). Adding nodes does not change it.
  uint64_t node_epoch() const { return node_epoch_; }

 private:
  std::map<NodeId, Node> nodes_;
  std::vector<Edge> edges_;
  std::vector<Eigen::Matrix3d> covariances_;  // of edges_, index for index
  std::unordered_map<NodeId, uint32_t> numbers_;
  std::vector<NodeId> ids_;                // by number
  std::vector<std::vector<Link>> links_;   // by number
  std::vector<uint32_t> parent_;           // union-find over numbers: parent, or itself at a root
  std::vector<uint32_t> component_size_;   // of the component a root stands for
  uint64_t removal_epoch_ = NewEpoch();
  uint64_t node_epoch_ = NewEpoch();
  static uint64_t NewEpoch();              // unique in the process
  void IndexEdge(size_t edge_index);       // adds the edge to links_ and joins its ends
  void Join(uint32_t a, uint32_t b);
};

// Every node's connected component, labelled by the smallest node id in it. Read from the graph's
// union-find (PoseGraph::ComponentRoot): O(V log V).
std::map<NodeId, NodeId> ConnectedComponents(const PoseGraph& graph);
// The nodes connected to `node`, `node` included (just `node` if the graph has no such node).
// From the union-find: O(V log V) over the whole graph.
std::set<NodeId> ComponentOf(const PoseGraph& graph, NodeId node);

}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_POSE_GRAPH_H_
