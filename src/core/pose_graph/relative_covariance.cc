#include "lifelong_mapping/pose_graph/relative_covariance.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cstdint>
#include <queue>

#include "lifelong_mapping/pose_graph/internal/cost_functions.h"

namespace lifelong_mapping {
namespace pose_graph {

using geometry::UncertainPose2;

namespace {

// The part of Σ = Σ(source, node) that no later step of a path can shrink: the translational
// variance of the best-placed point rigidly attached to the node's frame (the Schur complement
// of Σθθ, tr(Σ_tt − Σ_tθ Σ_tθᵀ / Σθθ)) plus Σθθ. Composing a step (geometry::Compose) moves every
// attached point rigidly and adds the step's own PSD covariance, so this never decreases along a
// path, while tr Σ itself can (heading and position errors that cancel as a path turns back: a
// turn, 4 m out, back again, tr 0.004 → 0.061 → 0.004 m²). It is at most tr Σ: a search that
// stops at it > max_trace loses no node with tr Σ ≤ max_trace beyond (the gate of Sec. III-B).
double NonShrinkingUncertainty(const Eigen::Matrix3d& s) {
  const double theta = s(2, 2);
  const double translation = s(0, 0) + s(1, 1);
  if (!(theta > 0.0)) return translation;
  return translation - (s(0, 2) * s(0, 2) + s(1, 2) * s(1, 2)) / theta + theta;
}

}  // namespace

std::map<NodeId, RelativeUncertainty> PathCovariances(const PoseGraph& graph, NodeId source,
                                                      const PathCovarianceOptions& options) {
  return PathCovariancesFromAny(graph, {source}, options);
}

// Seed 000 Eq. 7 (Σ compounded along the least-trace path; from several sources, min over them).
std::map<NodeId, RelativeUncertainty> PathCovariancesFromAny(const PoseGraph& graph, const std::vector<NodeId>& sources,
                                                             const PathCovarianceOptions& options) {
  // Labels of the nodes reached, in the order reached; slot[number] is a node's, or -1. Nodes
  // are addressed by their numbers (PoseGraph::NumberOf), so no step hashes an id.
  struct Label {
    RelativeUncertainty value;
    uint32_t number = 0;
    int32_t parent = -1;  // the slot it was reached from (record_paths)
    bool settled = false;
  };
  std::vector<Label> labels;
  std::vector<int32_t> slot(graph.NumNodes(), -1);
  std::vector<char> is_target;
  size_t targets_left = 0;
  // A target in no source's component is out of reach: counted, it would keep the search going
  // until the gate had settled the whole component (a loop query near an island of the store).
  std::vector<uint32_t> source_components;
  for (NodeId source : sources) {
    if (graph.HasNode(source)) source_components.push_back(graph.ComponentRoot(graph.NumberOf(source)));
  }
  std::sort(source_components.begin(), source_components.end());
  for (NodeId t : options.targets) {
    if (!graph.HasNode(t)) continue;
    const uint32_t component = graph.ComponentRoot(graph.NumberOf(t));
    if (!std::binary_search(source_components.begin(), source_components.end(), component)) continue;
    if (is_target.empty()) is_target.assign(graph.NumNodes(), 0);
    char& flag = is_target[graph.NumberOf(t)];
    targets_left += flag == 0;
    flag = 1;
  }
  const bool stop_at_targets = !options.targets.empty();
  if (options.settled_count != nullptr) *options.settled_count = 0;
  if (stop_at_targets && targets_left == 0) return {};
  // Ordered by trace, then id (ties settle as they always have).
  struct Entry {
    double trace;
    NodeId id;
    uint32_t number;
    bool operator>(const Entry& o) const { return trace != o.trace ? trace > o.trace : id > o.id; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  for (NodeId source : sources) {
    if (!graph.HasNode(source)) continue;
    const uint32_t number = graph.NumberOf(source);
    if (slot[number] < 0) {
      slot[number] = static_cast<int32_t>(labels.size());
      labels.emplace_back();
      labels.back().number = number;
    }
    RelativeUncertainty& start = labels[slot[number]].value;
    start.to = source;
    start.from = source;
    queue.push({0.0, source, number});
  }
  while (!queue.empty()) {
    const Entry top = queue.top();
    queue.pop();
    const int32_t current = slot[top.number];
    if (labels[current].settled || labels[current].value.trace != top.trace) continue;  // settled, or stale
    labels[current].settled = true;
    if (stop_at_targets && is_target[top.number] && --targets_left == 0) break;
    // Copied: labels grows below.
    const geometry::UncertainPose2 relative = labels[current].value.relative;
    const NodeId from = labels[current].value.from;
    for (const PoseGraph::Link& link : graph.LinksOf(top.number)) {
      int32_t next = slot[link.other];
      if (next >= 0 && labels[next].settled) continue;
      // The edge as a relative pose out of this node, reversed (⊖z, J Σ Jᵀ) when traversed backwards.
      UncertainPose2 step{graph.edges()[link.edge].measurement, graph.EdgeCovariance(link.edge)};
      if (link.backwards) step = geometry::Inverse(step);
      const UncertainPose2 compounded = geometry::Compose(relative, step);
      const double next_trace = compounded.covariance.trace();
      // Paths are cut where no extension can come back under the gate; the nodes beyond it that
      // are reached are settled (their labels lead on) but not reported.
      if (next_trace > options.max_trace && NonShrinkingUncertainty(compounded.covariance) > options.max_trace) continue;
      if (next >= 0 && labels[next].value.trace <= next_trace) continue;
      if (next < 0) {
        next = slot[link.other] = static_cast<int32_t>(labels.size());
        labels.emplace_back();
        labels.back().number = link.other;
      }
      Label& candidate = labels[next];
      candidate.value.to = graph.IdOf(link.other);
      candidate.value.from = from;
      candidate.value.relative = compounded;
      candidate.value.trace = next_trace;
      candidate.parent = current;
      queue.push({next_trace, candidate.value.to, link.other});
    }
  }
  if (options.settled_count != nullptr) {
    *options.settled_count = static_cast<size_t>(std::count_if(labels.begin(), labels.end(), [](const Label& l) { return l.settled; }));
  }
  std::map<NodeId, RelativeUncertainty> settled;
  auto emit = [&](Label& l) {
    if (l.value.trace > options.max_trace) return;
    if (options.record_paths) {  // walked back to the source, then turned round: O(path length)
      for (int32_t n = slot[l.number];; n = labels[n].parent) {
        l.value.path.push_back(graph.IdOf(labels[n].number));
        if (labels[n].parent < 0) break;  // a source
      }
      std::reverse(l.value.path.begin(), l.value.path.end());
    }
    settled.emplace(l.value.to, std::move(l.value));
  };
  if (stop_at_targets) {  // only the targets: a loop query's search settles thousands of nodes
    for (Label& l : labels) {
      if (l.settled && is_target[l.number]) emit(l);
    }
  } else {
    for (Label& l : labels) {
      if (l.settled) emit(l);
    }
  }
  return settled;
}

std::optional<RelativeUncertainty> PathCovariance(const PoseGraph& graph, NodeId a, NodeId b) {
  PathCovarianceOptions options;
  options.record_paths = true;
  options.targets = {b};  // the search stops once b is settled, and only b's path is built
  auto all = PathCovariances(graph, a, options);
  auto it = all.find(b);
  if (it == all.end()) return std::nullopt;
  return it->second;
}

std::optional<Eigen::Matrix3d> ExactRelativeCovariance(const PoseGraph& graph, NodeId a, NodeId b,
                                                       size_t max_dense_nodes) {
  if (!graph.HasNode(a) || !graph.HasNode(b)) return std::nullopt;
  if (!graph.Connected(graph.NumberOf(a), graph.NumberOf(b))) return std::nullopt;
  // Only a's component: the others share no edge with it, so they leave its marginals unchanged.
  ceres::Problem problem;
  std::map<NodeId, Eigen::Vector3d> values;
  for (NodeId id : ComponentOf(graph, a)) values[id] = graph.node(id).pose.vector();
  for (const Edge& edge : graph.edges()) {
    if (!values.count(edge.from)) continue;
    problem.AddResidualBlock(internal::MahalanobisEdgeCost::Create(edge.measurement, edge.information),
                             nullptr, values[edge.from].data(), values[edge.to].data());
  }
  bool gauge_fixed = false;
  for (auto& [id, value] : values) {
    if (graph.node(id).fixed && problem.HasParameterBlock(value.data())) {
      problem.SetParameterBlockConstant(value.data());
      gauge_fixed = true;
    }
  }
  if (!problem.HasParameterBlock(values[a].data()) || !problem.HasParameterBlock(values[b].data())) {
    return std::nullopt;
  }
  double* pa = values[a].data();
  double* pb = values[b].data();
  std::vector<std::pair<const double*, const double*>> blocks = {{pa, pa}, {pb, pb}};
  if (a != b) blocks.push_back({pa, pb});
  // Sparse QR of the Jacobian (SuiteSparse) where a fixed node makes it full rank: O(fill), 0.03 s
  // for 1,500 nodes. A component without one (a loose island) has a 3-dimensional gauge
  // freedom, which only the dense SVD's pseudo-inverse handles: O((3N)^3), 330 s for 1,500 nodes.
  ceres::Covariance::Options sparse_options;
  sparse_options.algorithm_type = ceres::SPARSE_QR;
  ceres::Covariance sparse(sparse_options);
  ceres::Covariance::Options dense_options;
  dense_options.algorithm_type = ceres::DENSE_SVD;
  dense_options.null_space_rank = -1;
  ceres::Covariance dense(dense_options);
  ceres::Covariance* computed = &sparse;
  if (!gauge_fixed || !sparse.Compute(blocks, &problem)) {
    if (values.size() > max_dense_nodes || !dense.Compute(blocks, &problem)) return std::nullopt;
    computed = &dense;
  }
  ceres::Covariance& covariance = *computed;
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
