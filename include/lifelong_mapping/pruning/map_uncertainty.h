// u(ℓ), the relative uncertainty of a local map (seed 000 Eq. 7): the trace of the least-trace
// path covariance between the map's anchor node and the nearest "landmark" node of the graph.
//
// Landmarks in our laser graph: the nodes that carry a verified loop-closure edge — places the
// robot has re-observed and tied back into the map, as the paper's visual landmarks are — and the
// ends of the edges graph reduction composed from chains holding one (kReducedLoop). A graph
// without loop closures has its fixed (gauge) nodes as landmarks, or else its first node.
#ifndef LIFELONG_MAPPING_PRUNING_MAP_UNCERTAINTY_H_
#define LIFELONG_MAPPING_PRUNING_MAP_UNCERTAINTY_H_

#include <map>
#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/local_map.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace pruning {

// The landmark nodes as defined above, ascending.
std::vector<pose_graph::NodeId> LandmarkNodes(const pose_graph::PoseGraph& graph);

// "" or what is wrong with `unreachable`, the u(ℓ) given to a map no landmark reaches: it must be
// finite (λ · ∞ has no order) and ≥ 0. What reads it from a parameter checks it at once.
std::string ValidateUnreachableUncertainty(double unreachable);

// u(ℓ) for every local map (Eq. 7), from one multi-source search over the graph: O(E log V).
// Maps whose anchor no landmark reaches (or that is not in the graph) get `unreachable`
// (std::invalid_argument if ValidateUnreachableUncertainty refuses it).
std::map<local_maps::LocalMapId, double> LocalMapUncertainties(const pose_graph::PoseGraph& graph,
                                                               const std::vector<const local_maps::LocalMap*>& maps,
                                                               double unreachable);

}  // namespace pruning
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_PRUNING_MAP_UNCERTAINTY_H_
