#include "lifelong_mapping/pose_graph/graph_reduction.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace pose_graph {
namespace {

using geometry::UncertainPose2;

bool LoopDerived(EdgeType type) { return type == EdgeType::kLoopClosure || type == EdgeType::kReducedLoop; }

// The other end of `edge`, as a pose in the frame of `node` with its covariance.
UncertainPose2 OtherInFrameOf(const Edge& edge, NodeId node) {
  const UncertainPose2 forward{edge.measurement, edge.Covariance()};
  return edge.from == node ? forward : geometry::Inverse(forward);
}

std::pair<NodeId, NodeId> Key(NodeId a, NodeId b) { return a < b ? std::make_pair(a, b) : std::make_pair(b, a); }

}  // namespace

std::string ValidateGraphReductionOptions(const GraphReductionOptions& options) {
  if (!(options.place_radius >= 0.0) || !std::isfinite(options.place_radius)) {
    return "place_radius must be >= 0 (0: no reduction)";
  }
  if (!(options.place_heading > 0.0) || !(options.place_heading <= M_PI)) return "place_heading must be in (0, pi]";
  return "";
}

std::set<NodeId> NodesToRetain(const PoseGraph& graph, const std::set<NodeId>& required,
                               const GraphReductionOptions& options) {
  const std::string invalid = ValidateGraphReductionOptions(options);
  if (!invalid.empty()) throw std::invalid_argument("graph reduction: " + invalid);
  std::set<NodeId> retain;
  if (options.place_radius == 0.0) {
    for (const auto& [id, node] : graph.nodes()) retain.insert(id);
    return retain;
  }
  const std::map<NodeId, NodeId> component = ConnectedComponents(graph);
  // The map's gauge (the oldest fixed node) is always kept: relocalization ties to its component.
  std::set<NodeId> must = required;
  for (const auto& [id, node] : graph.nodes()) {
    if (node.fixed) {
      must.insert(id);
      break;
    }
  }
  std::set<NodeId> kept_components;
  for (NodeId id : must) {
    if (graph.HasNode(id)) kept_components.insert(component.at(id));
  }
  // Kept nodes in a hash grid of cells one radius wide, per component: a node's place is
  // searched in the 3 × 3 cells around it.
  using Cell = std::tuple<NodeId, int64_t, int64_t>;
  std::map<Cell, std::vector<NodeId>> grid;
  auto cell_of = [&](NodeId component_id, double x, double y) {
    return Cell{component_id, static_cast<int64_t>(std::floor(x / options.place_radius)),
                static_cast<int64_t>(std::floor(y / options.place_radius))};
  };
  auto keep = [&](const Node& node) {
    retain.insert(node.id);
    grid[cell_of(component.at(node.id), node.pose.x, node.pose.y)].push_back(node.id);
  };
  auto place_taken = [&](const Node& node) {
    const auto [c, cx, cy] = cell_of(component.at(node.id), node.pose.x, node.pose.y);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(Cell{c, cx + dx, cy + dy});
        if (it == grid.end()) continue;
        for (NodeId other : it->second) {
          const Node& o = graph.node(other);
          if ((o.pose.translation() - node.pose.translation()).norm() < options.place_radius &&
              std::abs(geometry::NormalizeAngle(o.pose.theta - node.pose.theta)) < options.place_heading) {
            return true;
          }
        }
      }
    }
    return false;
  };
  for (const auto& [id, node] : graph.nodes()) {
    if (kept_components.count(component.at(id)) && (must.count(id) || node.fixed)) keep(node);
  }
  for (const auto& [id, node] : graph.nodes()) {  // oldest first
    if (!kept_components.count(component.at(id)) || retain.count(id)) continue;
    if (!place_taken(node)) keep(node);
  }
  return retain;
}

GraphReductionResult ReduceGraph(const std::set<NodeId>& retain, PoseGraph* graph) {
  GraphReductionResult result;
  result.edges_before = graph->edges().size();
  // Edge slots: an eliminated node's edges die as its composed edges are made, and a dead slot is
  // reused, so memory follows the edges alive (a few per node) rather than all ever made (on a
  // mission of 2,720 Intel keyframes over a loaded map, 250,000-300,000: up to 70 MB at once).
  // `made` numbers the edges in the order they were made; the reduced graph lists them so.
  std::vector<Edge> edges = graph->edges();
  std::vector<bool> alive(edges.size(), true);
  std::vector<size_t> made(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) made[e] = e;
  size_t next_made = edges.size();
  std::vector<size_t> dead;  // free slots
  std::map<NodeId, std::set<size_t>> incident;
  std::map<std::pair<NodeId, NodeId>, size_t> between;  // the least uncertain edge of each pair
  auto trace_at = [&](size_t e, NodeId frame) { return OtherInFrameOf(edges[e], frame).covariance.trace(); };
  auto index = [&](size_t e) {
    incident[edges[e].from].insert(e);
    incident[edges[e].to].insert(e);
    const auto key = Key(edges[e].from, edges[e].to);
    auto it = between.find(key);
    if (it == between.end() || trace_at(e, key.first) < trace_at(it->second, key.first)) between[key] = e;
  };
  for (size_t e = 0; e < edges.size(); ++e) index(e);
  auto kill = [&](size_t e) {
    alive[e] = false;
    dead.push_back(e);
    incident[edges[e].from].erase(e);
    incident[edges[e].to].erase(e);
    auto it = between.find(Key(edges[e].from, edges[e].to));
    if (it != between.end() && it->second == e) between.erase(it);
  };

  for (const auto& [id, node] : graph->nodes()) {
    if (retain.count(id)) continue;
    result.removed.push_back(id);
    // The neighbours in n's frame, one (least uncertain) edge each.
    struct Neighbour {
      UncertainPose2 in_n;
      bool loop;
    };
    std::map<NodeId, Neighbour> neighbours;
    const std::set<size_t> touching = incident[id];
    for (size_t e : touching) {
      const NodeId other = edges[e].from == id ? edges[e].to : edges[e].from;
      if (other == id) continue;
      const UncertainPose2 in_n = OtherInFrameOf(edges[e], id);
      auto it = neighbours.find(other);
      if (it == neighbours.end() || in_n.covariance.trace() < it->second.in_n.covariance.trace()) {
        neighbours[other] = {in_n, LoopDerived(edges[e].type) || (it != neighbours.end() && it->second.loop)};
      } else {
        it->second.loop = it->second.loop || LoopDerived(edges[e].type);
      }
    }
    for (size_t e : touching) kill(e);
    incident.erase(id);
    if (neighbours.size() < 2) continue;
    auto hub = neighbours.begin();
    for (auto it = neighbours.begin(); it != neighbours.end(); ++it) {
      if (it->second.in_n.covariance.trace() < hub->second.in_n.covariance.trace()) hub = it;
    }
    const UncertainPose2 n_in_hub = geometry::Inverse(hub->second.in_n);
    for (const auto& [other, neighbour] : neighbours) {
      if (other == hub->first) continue;
      const UncertainPose2 composed = geometry::Compose(n_in_hub, neighbour.in_n);  // other in the hub's frame
      Edge edge;
      edge.from = hub->first;
      edge.to = other;
      // The mean at the current estimate, as marginalization linearized there gives it: the
      // reduced graph keeps the full graph's solution instead of re-deriving it from fewer edges.
      edge.measurement = geometry::Between(graph->node(hub->first).pose, graph->node(other).pose);
      edge.information = composed.covariance.inverse();
      edge.information = 0.5 * (edge.information + edge.information.transpose());
      edge.type = (hub->second.loop || neighbour.loop) ? EdgeType::kReducedLoop : EdgeType::kReducedChain;
      auto existing = between.find(Key(edge.from, edge.to));
      if (existing != between.end()) {
        // The tighter of the two stays, and it is loop-derived if either was: its ends carry a
        // loop closure either way (landmarks of seed 000 Eq. 7).
        Edge& old = edges[existing->second];
        if (trace_at(existing->second, edge.from) <= composed.covariance.trace()) {  // the old one is tighter
          if (edge.type == EdgeType::kReducedLoop && !LoopDerived(old.type)) old.type = EdgeType::kReducedLoop;
          continue;
        }
        if (LoopDerived(old.type)) edge.type = EdgeType::kReducedLoop;
        kill(existing->second);
      }
      size_t slot = edges.size();
      if (dead.empty()) {
        edges.push_back(edge);
        alive.push_back(true);
        made.push_back(next_made++);
      } else {
        slot = dead.back();
        dead.pop_back();
        edges[slot] = edge;
        alive[slot] = true;
        made[slot] = next_made++;
      }
      index(slot);
    }
  }

  PoseGraph reduced;
  for (const auto& [id, node] : graph->nodes()) {
    if (retain.count(id)) reduced.RestoreNode(node);
  }
  std::vector<size_t> order;
  for (size_t e = 0; e < edges.size(); ++e) {
    if (alive[e]) order.push_back(e);
  }
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return made[a] < made[b]; });
  for (size_t e : order) reduced.AddEdge(edges[e]);
  *graph = std::move(reduced);
  result.edges_after = graph->edges().size();
  return result;
}

}  // namespace pose_graph
}  // namespace lifelong_mapping
