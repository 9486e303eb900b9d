#include "lifelong_mapping/pose_graph/optimizer.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <chrono>
#include <map>
#include <vector>

#include "lifelong_mapping/pose_graph/internal/cost_functions.h"

namespace lifelong_mapping {
namespace pose_graph {
namespace internal {

ceres::CostFunction* MahalanobisEdgeCost::Create(const geometry::Pose2& z,
                                                 const Eigen::Matrix3d& information) {
  const Eigen::Matrix3d sqrt_information = information.llt().matrixU();
  return new ceres::AutoDiffCostFunction<MahalanobisEdgeCost, 3, 3, 3>(
      new MahalanobisEdgeCost(z, sqrt_information));
}

ceres::CostFunction* SeSyncEdgeCost::Create(const geometry::Pose2& z,
                                            const Eigen::Matrix3d& information) {
  // τ = 2 / tr(Ω_t⁻¹), κ = Ω_θθ: SE-Sync's information-divergence-minimizing isotropic weights.
  const double tau = 2.0 / information.topLeftCorner<2, 2>().inverse().trace();
  const double kappa = information(2, 2);
  return new ceres::AutoDiffCostFunction<SeSyncEdgeCost, 4, 3, 3>(new SeSyncEdgeCost(z, tau, kappa));
}

}  // namespace internal

namespace {

// Ceres' ½‖r‖² in the cost model's own units: χ² = Σ eᵀΩe, SE-Sync's f likewise has no ½.
double ToModelUnits(double ceres_cost) { return 2.0 * ceres_cost; }

struct Problem {
  ceres::Problem problem;
  std::map<NodeId, Eigen::Vector3d> values;
};

void Build(CostModel model, double huber_scale, const PoseGraph& graph, Problem* out,
           const std::set<NodeId>* only = nullptr) {
  for (const auto& [id, node] : graph.nodes()) {
    if (!only || only->count(id)) out->values[id] = node.pose.vector();
  }
  for (const Edge& edge : graph.edges()) {
    if (only && (!only->count(edge.from) || !only->count(edge.to))) continue;
    ceres::CostFunction* cost = model == CostModel::kSeSync
                                    ? internal::SeSyncEdgeCost::Create(edge.measurement, edge.information)
                                    : internal::MahalanobisEdgeCost::Create(edge.measurement, edge.information);
    ceres::LossFunction* loss = nullptr;
    if (edge.type == EdgeType::kLoopClosure && huber_scale > 0.0) loss = new ceres::HuberLoss(huber_scale);
    out->problem.AddResidualBlock(cost, loss, out->values[edge.from].data(), out->values[edge.to].data());
  }
  for (const auto& [id, node] : graph.nodes()) {
    if (node.fixed && out->values.count(id) && out->problem.HasParameterBlock(out->values[id].data())) {
      out->problem.SetParameterBlockConstant(out->values[id].data());
    }
  }
}

}  // namespace

OptimizerSummary Optimize(const OptimizerOptions& options, PoseGraph* graph, const std::set<NodeId>* only) {
  OptimizerSummary summary;
  if (graph->edges().empty()) return summary;
  const auto start = std::chrono::steady_clock::now();
  Problem p;
  Build(options.cost_model, options.loop_closure_huber_scale, *graph, &p, only);
  if (p.problem.NumResidualBlocks() == 0) return summary;
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = options.num_threads;
  if (options.use_dogleg) solver_options.trust_region_strategy_type = ceres::DOGLEG;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &p.problem, &ceres_summary);
  for (auto& [id, value] : p.values) {
    graph->mutable_node(id).pose = geometry::Pose2::FromVector(value);
  }
  summary.initial_cost = ToModelUnits(ceres_summary.initial_cost);
  summary.final_cost = ToModelUnits(ceres_summary.final_cost);
  summary.iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.usable = ceres_summary.IsSolutionUsable();
  summary.report = ceres_summary.BriefReport();
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

double EdgeChiSquared(const PoseGraph& graph, const Edge& edge) {
  const geometry::Pose2 predicted = geometry::Between(graph.node(edge.from).pose, graph.node(edge.to).pose);
  const Eigen::Vector3d e(predicted.x - edge.measurement.x, predicted.y - edge.measurement.y,
                          geometry::NormalizeAngle(predicted.theta - edge.measurement.theta));
  return e.dot(edge.information * e);
}

double EvaluateCost(CostModel model, const PoseGraph& graph) {
  if (graph.edges().empty()) return 0.0;
  Problem p;
  Build(model, 0.0, graph, &p);
  double cost = 0.0;
  p.problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
  return ToModelUnits(cost);
}

}  // namespace pose_graph
}  // namespace lifelong_mapping
