#include "lifelong_mapping/pose_graph/relative_covariance.h"

#include <ceres/ceres.h>

#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "lifelong_mapping/pose_graph/internal/cost_functions.h"

namespace lifelong_mapping {
namespace pose_graph {

using geometry::UncertainPose2;

std::map<NodeId, RelativeUncertainty> PathCovariances(const PoseGraph& graph, NodeId source,
                                                      const PathCovarianceOptions& options) {
  return PathCovariancesFromAny(graph, {source}, options);
}

std::map<NodeId, RelativeUncertainty> PathCovariancesFromAny(const PoseGraph& graph, const std::vector<NodeId>& sources,
                                                             const PathCovarianceOptions& options) {
  struct Label {
    RelativeUncertainty value;
    bool settled = false;
  };
  std::unordered_map<NodeId, Label> labels;  // tentative, then settled
  std::unordered_map<NodeId, NodeId> parent;  // only with record_paths
  std::unordered_set<NodeId> targets;
  for (NodeId t : options.targets) {
    if (graph.HasNode(t)) targets.insert(t);
  }
  const bool stop_at_targets = !options.targets.empty();
  if (stop_at_targets && targets.empty()) return {};
  using Entry = std::pair<double, NodeId>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (NodeId source : sources) {
    if (!graph.HasNode(source)) continue;
    RelativeUncertainty& start = labels[source].value;
    start.to = source;
    start.from = source;
    queue.push({0.0, source});
  }
  while (!queue.empty()) {
    const auto [trace, id] = queue.top();
    queue.pop();
    Label& current = labels.find(id)->second;  // references into the map survive its rehashing
    if (current.settled || current.value.trace != trace) continue;  // settled, or a stale entry
    current.settled = true;
    const RelativeUncertainty& label = current.value;
    if (stop_at_targets && targets.erase(id) && targets.empty()) break;
    for (size_t edge_index : graph.EdgesOf(id)) {
      const Edge& edge = graph.edges()[edge_index];
      // The edge as a relative pose out of `id`, reversed (⊖z, J Σ Jᵀ) when traversed backwards.
      const NodeId next = edge.to == id ? edge.from : edge.to;
      auto it = labels.find(next);
      if (it != labels.end() && it->second.settled) continue;
      UncertainPose2 step{edge.measurement, graph.EdgeCovariance(edge_index)};
      if (edge.to == id) step = geometry::Inverse(step);
      const UncertainPose2 compounded = geometry::Compose(label.relative, step);
      const double next_trace = compounded.covariance.trace();
      if (next_trace > options.max_trace) continue;
      if (it != labels.end() && it->second.value.trace <= next_trace) continue;
      RelativeUncertainty& candidate = it != labels.end() ? it->second.value : labels[next].value;
      candidate.to = next;
      candidate.from = label.from;
      candidate.relative = compounded;
      candidate.trace = next_trace;
      if (options.record_paths) parent[next] = id;
      queue.push({next_trace, next});
    }
  }
  std::map<NodeId, RelativeUncertainty> settled;
  if (stop_at_targets) {  // only the targets: a loop query's search settles thousands of nodes
    for (NodeId t : options.targets) {
      auto it = labels.find(t);
      if (it != labels.end() && it->second.settled) settled.emplace(t, std::move(it->second.value));
    }
  } else {
    for (auto& [id, l] : labels) {
      if (l.settled) settled.emplace(id, std::move(l.value));
    }
  }
  if (options.record_paths) {
    for (auto& [id, label] : settled) {
      for (NodeId n = id;; n = parent.at(n)) {
        label.path.insert(label.path.begin(), n);
        if (parent.count(n) == 0) break;  // a source
      }
    }
  }
  return settled;
}

std::optional<RelativeUncertainty> PathCovariance(const PoseGraph& graph, NodeId a, NodeId b) {
  PathCovarianceOptions options;
  options.record_paths = true;
  auto all = PathCovariances(graph, a, options);
  auto it = all.find(b);
  if (it == all.end()) return std::nullopt;
  return it->second;
}

std::optional<Eigen::Matrix3d> ExactRelativeCovariance(const PoseGraph& graph, NodeId a, NodeId b) {
  if (!graph.HasNode(a) || !graph.HasNode(b)) return std::nullopt;
  ceres::Problem problem;
  std::map<NodeId, Eigen::Vector3d> values;
  for (const auto& [id, node] : graph.nodes()) values[id] = node.pose.vector();
  for (const Edge& edge : graph.edges()) {
    problem.AddResidualBlock(internal::MahalanobisEdgeCost::Create(edge.measurement, edge.information),
                             nullptr, values[edge.from].data(), values[edge.to].data());
  }
  for (const auto& [id, node] : graph.nodes()) {
    if (node.fixed && problem.HasParameterBlock(values[id].data())) {
      problem.SetParameterBlockConstant(values[id].data());
    }
  }
  if (!problem.HasParameterBlock(values[a].data()) || !problem.HasParameterBlock(values[b].data())) {
    return std::nullopt;
  }
  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = -1;
  ceres::Covariance covariance(covariance_options);
  double* pa = values[a].data();
  double* pb = values[b].data();
  std::vector<std::pair<const double*, const double*>> blocks = {{pa, pa}, {pb, pb}};
  if (a != b) blocks.push_back({pa, pb});
  if (!covariance.Compute(blocks, &problem)) return std::nullopt;
  Eigen::Matrix<double, 6, 6> joint = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> block;
  covariance.GetCovarianceBlock(pa, pa, block.data());
  joint.topLeftCorner<3, 3>() = block;
  covariance.GetCovarianceBlock(pb, pb, block.data());
  joint.bottomRightCorner<3, 3>() = block;
  if (a != b) {
    covariance.GetCovarianceBlock(pa, pb, block.data());
    joint.topRightCorner<3, 3>() = block;
    joint.bottomLeftCorner<3, 3>() = block.transpose();
  }
  // Σ_rel = J Σ_joint Jᵀ with J the Jacobian of Between(a, b) = ⊖a ⊕ b.
  const geometry::Pose2 pose_a = geometry::Pose2::FromVector(values[a]);
  const geometry::Pose2 pose_b = geometry::Pose2::FromVector(values[b]);
  const geometry::Pose2 inv_a = geometry::Inverse(pose_a);
  Eigen::Matrix<double, 3, 6> j;
  j.leftCols<3>() = geometry::ComposeJacobianFirst(inv_a, pose_b) * geometry::InverseJacobian(pose_a);
  j.rightCols<3>() = geometry::ComposeJacobianSecond(inv_a, pose_b);
  return Eigen::Matrix3d(j * joint * j.transpose());
}

}  // namespace pose_graph
}  // namespace lifelong_mapping
