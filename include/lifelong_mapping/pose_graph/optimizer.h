// Nonlinear least-squares optimization of a PoseGraph with Ceres. Loop-closure edges get a robust
// loss so that a wrong closure cannot tear the map (Cartographer and slam_toolbox do the same).
// Two cost models: the usual Mahalanobis form eᵀΩe of g2o, and SE-Sync's isotropic
// maximum-likelihood objective (Rosen et al. 2019, Eq. 10 with τ, κ from the information matrix)
// so that the published optima of the benchmark graphs can be reproduced exactly.
#ifndef LIFELONG_MAPPING_POSE_GRAPH_OPTIMIZER_H_
#define LIFELONG_MAPPING_POSE_GRAPH_OPTIMIZER_H_

#include <set>
#include <string>

#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace pose_graph {

enum class CostModel { kMahalanobis, kSeSync };

struct OptimizerOptions {
  CostModel cost_model = CostModel::kMahalanobis;
  // Huber scale (in units of the whitened residual) applied to loop-closure edges; 0 disables.
  double loop_closure_huber_scale = 1.0;
  int max_iterations = 100;
  double function_tolerance = 1e-9;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  int num_threads = 1;
  bool use_dogleg = false;
};

struct OptimizerSummary {
  double initial_cost = 0.0;  // in the cost model's own units (χ² or SE-Sync objective)
  double final_cost = 0.0;
  int iterations = 0;
  double seconds = 0.0;
  bool converged = false;
  bool usable = true;  // false: Ceres failed (ceres::Solver::Summary::IsSolutionUsable)
  std::string report;
};

// Optimizes every non-fixed node of `graph` in place. Angles come back normalized. With `only`,
// just those nodes and the edges between them: a store of many missions holds components (other
// buildings, sessions that never relocalized) a new session has no edge to, already at their
// optimum, so leaving them out is exact and keeps each solve the size of the session's component.
OptimizerSummary Optimize(const OptimizerOptions& options, PoseGraph* graph, const std::set<NodeId>* only = nullptr);

// eᵀΩe of one edge at the graph's current poses (its Mahalanobis χ², 3 degrees of freedom).
double EdgeChiSquared(const PoseGraph& graph, const Edge& edge);

// The cost of the graph as it stands, without optimizing (same units as OptimizerSummary).
double EvaluateCost(CostModel model, const PoseGraph& graph);

}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_OPTIMIZER_H_
