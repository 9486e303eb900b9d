#include "lifelong_mapping/pruning/map_uncertainty.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "lifelong_mapping/pose_graph/relative_covariance.h"

namespace lifelong_mapping {
namespace pruning {

std::vector<pose_graph::NodeId> LandmarkNodes(const pose_graph::PoseGraph& graph) {
  std::set<pose_graph::NodeId> landmarks;
  for (const pose_graph::Edge& edge : graph.edges()) {
    if (edge.type != pose_graph::EdgeType::kLoopClosure && edge.type != pose_graph::EdgeType::kReducedLoop) continue;
    landmarks.insert(edge.from);
    landmarks.insert(edge.to);
  }
  if (landmarks.empty()) {
    for (const auto& [id, node] : graph.nodes()) {
      if (node.fixed) landmarks.insert(id);
    }
  }
  if (landmarks.empty() && !graph.nodes().empty()) landmarks.insert(graph.nodes().begin()->first);
  return {landmarks.begin(), landmarks.end()};
}

std::string ValidateUnreachableUncertainty(double unreachable) {
  if (!(unreachable >= 0.0) || !std::isfinite(unreachable)) {
    return "the uncertainty of an unreachable local map must be finite and >= 0 (λ · ∞ has no order)";
  }
  return "";
}

std::map<local_maps::LocalMapId, double> LocalMapUncertainties(const pose_graph::PoseGraph& graph,
                                                               const std::vector<const local_maps::LocalMap*>& maps,
                                                               double unreachable) {
  if (const std::string invalid = ValidateUnreachableUncertainty(unreachable); !invalid.empty()) {
    throw std::invalid_argument(invalid);
  }
  // Eq. 7: u(ℓ) = min over landmarks lm of tr(lm Σ anchor(ℓ)), all anchors in one search.
  const auto reached = pose_graph::PathCovariancesFromAny(graph, LandmarkNodes(graph));
  std::map<local_maps::LocalMapId, double> u;
  for (const local_maps::LocalMap* map : maps) {
    auto it = reached.find(map->anchor());
    u[map->id()] = it == reached.end() ? unreachable : it->second.trace;
  }
  return u;
}

}  // namespace pruning
}  // namespace lifelong_mapping
