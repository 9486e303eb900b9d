// Graph reduction for lifelong operation: the pose graph of hundreds of missions in one place must
// not grow with the number of missions. Seed 000 bounds the local maps by pruning (Algorithm 1);
// this bounds the graph under them. A node is worth keeping if it anchors a local map, holds a
// component's gauge, or is the first (oldest) keyframe seen in its place: no node kept before it
// lies within a radius and a heading difference of it, in its connected component (poses of
// different components are in different frames). Every other node is eliminated and the constraints through it are composed
// into constraints between its neighbours (Johannsson et al. 2013, "Temporally scalable visual
// SLAM using a reduced pose graph", keeps one node per place the same way; the star of composed
// edges is the simplest of the tree approximations of Kretzschmar & Stachniss 2012). A component
// that keeps no required node (a mission that never relocalized and whose local maps were all
// pruned) is dropped whole: nothing refers to it and relocalization never ties to it.
#ifndef LIFELONG_MAPPING_POSE_GRAPH_GRAPH_REDUCTION_H_
#define LIFELONG_MAPPING_POSE_GRAPH_GRAPH_REDUCTION_H_

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace pose_graph {

struct GraphReductionOptions {
  double place_radius = 1.0;         // m; a kept node's place. 0 disables the reduction
  double place_heading = M_PI / 4;   // rad; ... and heading (a corridor driven both ways keeps both)
};

// "" or what is wrong with the options.
std::string ValidateGraphReductionOptions(const GraphReductionOptions& options);

// The nodes a reduction keeps: every node of `required`, the oldest fixed node (the map's gauge)
// and every fixed node of a component that holds one of them, then, oldest first, each node of
// those components with no kept node of its component closer than place_radius and
// place_heading. O(V log V + E) for places of bounded density.
std::set<NodeId> NodesToRetain(const PoseGraph& graph, const std::set<NodeId>& required,
                               const GraphReductionOptions& options);

struct GraphReductionResult {
  std::vector<NodeId> removed;  // in elimination order (id order)
  size_t edges_before = 0, edges_after = 0;
};

// Eliminates every node not in `retain`, in id order. The edges of an eliminated node n are
// expressed as poses of its neighbours in n's frame; the neighbour h with the least uncertain
// edge becomes the hub, and every other neighbour m gets the edge h → m with the first-order
// covariance of the composition (⊖ n_h) ⊕ n_m (geometry::Compose) and, as its measurement, the
// pose of m relative to h at the current estimate (marginalization linearized there, as
// Carlevaris-Bianco et al.'s generic linear constraints are), so composed edges hold no residual
// there. Re-optimized, the reduced graph stays at the full graph's optimum where its kept nodes
// share no original edge; an original edge between kept nodes keeps its residual without the
// removed edges that balanced it, and the kept nodes move (14 mm in the test's ring with
// centimetre disagreements; not with freeze_prior, which holds a loaded map fixed). Two edges
// between the same pair are merged into the less uncertain one (bounded edges, no information
// summed twice), loop-derived if either was. Every path of the
// reduced graph composes a path of the full one, so least-trace relative covariances (seed 000
// Eq. 7, the loop gates) are never smaller than the full graph's; jointly the star is not
// conservative: its edges share the hub edge's uncertainty, and the optimizer takes them as
// independent (this matters where a loaded map's nodes are optimized: not with freeze_prior).
// Composed edges are EdgeType::kReducedLoop when a loop closure went into them (their ends stay
// landmarks for seed 000 Eq. 7), else kReducedChain. A node with one neighbour
// or none is simply removed. Kept nodes keep their poses and fixed flags; the edges are listed
// in the order they were made (the input's first). Time O(Σ degree²): eliminating in id order
// hands each node's neighbours on to its hub, so a mission over a loaded map makes far more
// composed edges than it keeps (Intel, 2,720 keyframes: 250,000-300,000 made, 3,300 kept); memory
// O(edges alive), as dead edges' slots are reused.
GraphReductionResult ReduceGraph(const std::set<NodeId>& retain, PoseGraph* graph);

}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_GRAPH_REDUCTION_H_
