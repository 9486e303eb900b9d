// Relative uncertainty Σ(a, b) between any two nodes of the pose graph: the covariance of the
// pose of b expressed in the frame of a. Seed 000 (Eq. 7) defines it as the covariance compounded
// along the "shortest" path of the graph; we use the path of least trace, found by a Dijkstra
// search whose label is the compounded covariance (documented in docs/design.md). The exact
// first-order marginal from ceres::Covariance is available as a check.
#ifndef LIFELONG_MAPPING_POSE_GRAPH_RELATIVE_COVARIANCE_H_
#define LIFELONG_MAPPING_POSE_GRAPH_RELATIVE_COVARIANCE_H_

#include <Eigen/Core>
#include <limits>
#include <map>
#include <optional>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace pose_graph {

struct RelativeUncertainty {
  NodeId from = 0;                    // the source the path starts at
  NodeId to = 0;
  geometry::UncertainPose2 relative;  // pose of `to` in the frame of the source, with Σ
  double trace = 0.0;                 // tr(Σ)
  std::vector<NodeId> path;           // source ... to (filled only when requested)
};

struct PathCovarianceOptions {
  // The gate: only nodes with tr(Σ) ≤ max_trace are reported. The search stops following a path
  // once no extension of it can come back under the gate — tr Σ can shrink along a path (errors
  // in heading and position that cancel as it turns back), so it is cut on a lower bound of
  // tr Σ that never shrinks (the translational variance of the best-placed point attached to
  // the node's frame, plus Σθθ), not on tr Σ.
  double max_trace = std::numeric_limits<double>::infinity();
  bool record_paths = false;
  // When not empty, the search stops once every one of these nodes is settled (or out of reach:
  // past the gate's cut, or in no source's component, which PoseGraph::Connected tells at once),
  // and the result holds only them (those reached), with the same labels as without targets.
  std::vector<NodeId> targets;
  // When set, receives how many nodes the search settled: what it cost.
  size_t* settled_count = nullptr;
};

// Single-source search (seed 000 Eq. 7): for every node reachable from `source` with
// tr(Σ) ≤ max_trace, the relative pose compounded from edge measurements along the least-trace
// path and its covariance. O(E log V) per call (less with targets: the nodes less uncertain than
// the last target to settle), plus O(V) to set up an array over the node numbers of
// PoseGraph::LinksOf, which the search walks instead of hashing ids.
std::map<NodeId, RelativeUncertainty> PathCovariances(const PoseGraph& graph, NodeId source,
                                                      const PathCovarianceOptions& options = {});

// The same from several sources at once (a multi-source Dijkstra): for every node, the least-trace
// path from whichever source is least uncertain relative to it — seed 000 Eq. 7's
// min over landmarks lm of tr(lm Σ i) for all nodes i in one O(E log V) pass.
std::map<NodeId, RelativeUncertainty> PathCovariancesFromAny(const PoseGraph& graph, const std::vector<NodeId>& sources,
                                                             const PathCovarianceOptions& options = {});

// Σ(a, b) along the least-trace path; nullopt if b is unreachable from a.
std::optional<RelativeUncertainty> PathCovariance(const PoseGraph& graph, NodeId a, NodeId b);

// Exact first-order marginal covariance of the pose of b in the frame of a at the graph's current
// (optimized) estimate, from the joint covariance of ceres::Covariance with the fixed nodes as
// gauge; nullopt if a and b are not connected. It factors a's whole component: by sparse QR where
// the component holds a fixed node (0.03 s for 1,500 nodes of a ring with loop closures), densely
// by SVD where none fixes its gauge (or the sparse one fails on a rank-deficient Jacobian),
// O((3N)^3): 330 s for the same 1,500 nodes, so nullopt too for a larger component than
// `max_dense_nodes`.
constexpr size_t kMaxDenseCovarianceNodes = 1500;
std::optional<Eigen::Matrix3d> ExactRelativeCovariance(const PoseGraph& graph, NodeId a, NodeId b,
                                                       size_t max_dense_nodes = kMaxDenseCovarianceNodes);

}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_RELATIVE_COVARIANCE_H_
