// Initial guesses for pose-graph optimization that do not depend on chained odometry, whose drift
// can leave a local solver in a local minimum on large graphs (manhattan, city10000). Chordal
// initialization (Carlone et al., ICRA 2015; the initializer of SE-Sync, Rosen et al. 2019):
// rotations from the linear least-squares relaxation of Σ κ‖R_j − R_i R_ij‖²_F projected onto
// SO(2), then the translations that are optimal for those rotations (another linear problem).
#ifndef LIFELONG_MAPPING_POSE_GRAPH_INITIALIZATION_H_
#define LIFELONG_MAPPING_POSE_GRAPH_INITIALIZATION_H_

#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace pose_graph {

// Overwrites the pose of every non-fixed node with the chordal estimate; fixed nodes anchor the
// gauge (the smallest id if none is fixed). Edge weights are SE-Sync's κ = Ω_θθ and
// τ = 2 / tr(Ω_t⁻¹). Returns false (graph unchanged) if the linear systems are singular, e.g. a
// component of the graph has no fixed node.
bool InitializeChordal(PoseGraph* graph);

// Rotations only (first half of InitializeChordal), keeping the translations; for tests.
bool InitializeChordalRotations(PoseGraph* graph);

}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_INITIALIZATION_H_
