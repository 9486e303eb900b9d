// What a mission leaves in the store is bounded: before a save, the pose graph is reduced to one
// node per place (pose_graph/graph_reduction.h), keeping every node a local map is anchored to,
// and the keyframe scans of the eliminated nodes are dropped with them. With local-map pruning
// (seed 000 Algorithm 1) bounding the anchors, the store then stops growing once the space has
// been seen: later missions only add what is new.
#ifndef LIFELONG_MAPPING_STORE_SNAPSHOT_REDUCTION_H_
#define LIFELONG_MAPPING_STORE_SNAPSHOT_REDUCTION_H_

#include "lifelong_mapping/pose_graph/graph_reduction.h"
#include "lifelong_mapping/store/map_store.h"

namespace lifelong_mapping {
namespace store {

// Reduces snapshot->graph (the local maps' anchors required) and erases the scans of the removed
// nodes. Throws std::invalid_argument for bad options or a local map whose anchor is not in the
// graph (the snapshot would not load again).
pose_graph::GraphReductionResult ReduceSnapshot(const pose_graph::GraphReductionOptions& options, MapSnapshot* snapshot);

}  // namespace store
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_STORE_SNAPSHOT_REDUCTION_H_
