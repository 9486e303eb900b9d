#include "lifelong_mapping/pose_graph/pose_graph.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <atomic>
#include <stdexcept>
#include <unordered_map>
#include <utility>
#include <vector>

namespace lifelong_mapping {
namespace pose_graph {

const char* EdgeTypeName(EdgeType type) {
  switch (type) {
    case EdgeType::kOdometry: return "odometry";
    case EdgeType::kScanMatch: return "scan_match";
    case EdgeType::kLoopClosure: return "loop_closure";
    case EdgeType::kPrior: return "prior";
    case EdgeType::kReducedChain: return "reduced_chain";
    case EdgeType::kReducedLoop: return "reduced_loop";
  }
  return "unknown";
}

Eigen::Matrix3d Edge::Covariance() const { return information.inverse(); }

void PoseGraph::AddNode(const Node& node) {
  Node added = node;
  if (nodes_.empty()) added.fixed = true;
  RestoreNode(added);
}

void PoseGraph::RestoreNode(const Node& node) {
  if (nodes_.count(node.id)) {
    throw std::invalid_argument("pose graph: node " + std::to_string(node.id) + " exists already");
  }
  nodes_.emplace(node.id, node);
  numbers_.emplace(node.id, static_cast<uint32_t>(ids_.size()));
  parent_.push_back(static_cast<uint32_t>(ids_.size()));
  component_size_.push_back(1);
  ids_.push_back(node.id);
  links_.emplace_back();
}

uint32_t PoseGraph::ComponentRoot(uint32_t number) const {
  while (parent_[number] != number) number = parent_[number];
  return number;
}

void PoseGraph::Join(uint32_t a, uint32_t b) {
  uint32_t ra = ComponentRoot(a), rb = ComponentRoot(b);
  if (ra != rb) {
    if (component_size_[ra] < component_size_[rb]) std::swap(ra, rb);
    parent_[rb] = ra;
    component_size_[ra] += component_size_[rb];
  }
  for (uint32_t n : {a, b}) {  // compress both paths (writes happen only here, never on reads)
    while (parent_[n] != ra) {
      const uint32_t up = parent_[n];
      parent_[n] = ra;
      n = up;
    }
  }
}

void PoseGraph::IndexEdge(size_t edge_index) {
  const Edge& edge = edges_[edge_index];
  const uint32_t from = numbers_.at(edge.from), to = numbers_.at(edge.to);
  links_[from].push_back({to, static_cast<uint32_t>(edge_index), false});
  links_[to].push_back({from, static_cast<uint32_t>(edge_index), true});
  Join(from, to);
}

uint32_t PoseGraph::NumberOf(NodeId id) const {
  auto it = numbers_.find(id);
  if (it == numbers_.end()) throw std::out_of_range("pose graph: no node " + std::to_string(id));
  return it->second;
}

void PoseGraph::AddEdge(const Edge& edge) {
  if (!HasNode(edge.from) || !HasNode(edge.to)) {
    throw std::invalid_argument("pose graph: edge " + std::to_string(edge.from) + "->" +
                                std::to_string(edge.to) + " names an unknown node");
  }
  if (edge.from == edge.to) {
    throw std::invalid_argument("pose graph: self edge on node " + std::to_string(edge.from));
  }
  if (!IsValidInformation(edge.information)) {
    throw std::invalid_argument("pose graph: edge " + std::to_string(edge.from) + "->" +
                                std::to_string(edge.to) +
                                " has an information matrix that is not symmetric positive definite");
  }
  edges_.push_back(edge);
  covariances_.push_back(edge.Covariance());
  IndexEdge(edges_.size() - 1);
}

bool PoseGraph::IsValidInformation(const Eigen::Matrix3d& info) {
  return info.allFinite() && (info - info.transpose()).cwiseAbs().maxCoeff() <= 1e-6 * (1.0 + info.cwiseAbs().maxCoeff()) &&
         Eigen::LLT<Eigen::Matrix3d>(info).info() == Eigen::Success;
}

const Node& PoseGraph::node(NodeId id) const {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) throw std::out_of_range("pose graph: no node " + std::to_string(id));
  return it->second;
}

Node& PoseGraph::mutable_node(NodeId id) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) throw std::out_of_range("pose graph: no node " + std::to_string(id));
  node_epoch_ = NewEpoch();
  return it->second;
}

size_t PoseGraph::NumLoopClosures() const {
  size_t count = 0;
  for (const Edge& e : edges_) count += e.type == EdgeType::kLoopClosure;
  return count;
}

size_t PoseGraph::RemoveEdges(const std::function<bool(const Edge&)>& remove) {
  std::vector<Edge> kept;
  std::vector<Eigen::Matrix3d> kept_covariances;
  kept.reserve(edges_.size());
  kept_covariances.reserve(edges_.size());
  for (size_t i = 0; i < edges_.size(); ++i) {
    if (remove(edges_[i])) continue;
    kept.push_back(edges_[i]);
    kept_covariances.push_back(covariances_[i]);
  }
  const size_t removed = edges_.size() - kept.size();
  if (removed == 0) return 0;
  edges_ = std::move(kept);
  covariances_ = std::move(kept_covariances);
  for (auto& list : links_) list.clear();
  for (uint32_t n = 0; n < parent_.size(); ++n) {  // a removed edge may split a component
    parent_[n] = n;
    component_size_[n] = 1;
  }
  for (size_t i = 0; i < edges_.size(); ++i) IndexEdge(i);
  removal_epoch_ = NewEpoch();
  return removed;
}

uint64_t PoseGraph::NewEpoch() {
  static std::atomic<uint64_t> next{1};
  return next++;
}

void PoseGraph::Clear() {
  nodes_.clear();
  edges_.clear();
  covariances_.clear();
  numbers_.clear();
  ids_.clear();
  links_.clear();
  parent_.clear();
  component_size_.clear();
  removal_epoch_ = NewEpoch();
}

std::map<NodeId, NodeId> ConnectedComponents(const PoseGraph& graph) {
  std::map<NodeId, NodeId> label;
  std::unordered_map<uint32_t, NodeId> label_of_root;
  for (const auto& [id, node] : graph.nodes()) {  // ascending: the first of a root is the smallest
    const NodeId first = label_of_root.emplace(graph.ComponentRoot(graph.NumberOf(id)), id).first->second;
    label.emplace_hint(label.end(), id, first);
  }
  return label;
}

std::set<NodeId> ComponentOf(const PoseGraph& graph, NodeId node) {
  if (!graph.HasNode(node)) return {node};
  const uint32_t root = graph.ComponentRoot(graph.NumberOf(node));
  std::set<NodeId> members;
  for (const auto& [id, unused] : graph.nodes()) {
    if (graph.ComponentRoot(graph.NumberOf(id)) == root) members.emplace_hint(members.end(), id);
  }
  return members;
}

}  // namespace pose_graph
}  // namespace lifelong_mapping
