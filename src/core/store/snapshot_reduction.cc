#include "lifelong_mapping/store/snapshot_reduction.h"

#include <set>
#include <stdexcept>
#include <string>

namespace lifelong_mapping {
namespace store {

pose_graph::GraphReductionResult ReduceSnapshot(const pose_graph::GraphReductionOptions& options, MapSnapshot* snapshot) {
  std::set<pose_graph::NodeId> anchors;
  for (const local_maps::LocalMap& map : snapshot->local_maps) {
    if (!snapshot->graph.HasNode(map.anchor())) {
      throw std::invalid_argument("snapshot reduction: local map " + std::to_string(map.id()) + " is anchored to node " +
                                  std::to_string(map.anchor()) + ", which is not in the graph");
    }
    anchors.insert(map.anchor());
  }
  const std::set<pose_graph::NodeId> retain = pose_graph::NodesToRetain(snapshot->graph, anchors, options);
  pose_graph::GraphReductionResult result = pose_graph::ReduceGraph(retain, &snapshot->graph);
  for (pose_graph::NodeId id : result.removed) snapshot->scans.erase(id);
  return result;
}

}  // namespace store
}  // namespace lifelong_mapping
