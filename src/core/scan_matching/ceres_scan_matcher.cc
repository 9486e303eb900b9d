#include "lifelong_mapping/scan_matching/ceres_scan_matcher.h"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include <Eigen/Dense>
#include <cmath>

namespace lifelong_mapping {
namespace scan_matching {
namespace {

using Grid = ceres::Grid2D<float, 1>;
using Interpolator = ceres::BiCubicInterpolator<Grid>;

// All points in one residual block with analytic Jacobians from the interpolator's gradient
// (one block instead of one autodiff block per point: several times faster). Residual i is
// w · d(R(θ) p_i + t) with distance residuals, else w · (1 − L(R(θ) p_i + t)).
class ScanPointsCost : public ceres::CostFunction {
 public:
  ScanPointsCost(const Interpolator& interpolator, const LikelihoodField& field,
                 const std::vector<Eigen::Vector2d>& points, double weight, bool distance)
      : interpolator_(interpolator), field_(field), points_(points), weight_(weight), sign_(distance ? 1.0 : -1.0),
        offset_(distance ? 0.0 : 1.0) {
    set_num_residuals(static_cast<int>(points.size()));
    mutable_parameter_block_sizes()->push_back(3);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* pose = parameters[0];
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    const double inv_res = 1.0 / field_.resolution();
    for (size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector2d& p = points_[i];
      const double x = c * p.x() - s * p.y() + pose[0];
      const double y = s * p.x() + c * p.y() + pose[1];
      double value, d_row, d_col;
      interpolator_.Evaluate(field_.RowOf(y), field_.ColOf(x), &value, &d_row, &d_col);
      residuals[i] = weight_ * (offset_ + sign_ * value);
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        const double g = weight_ * sign_ * inv_res;
        double* row = jacobians[0] + 3 * i;
        row[0] = g * d_col;
        row[1] = g * d_row;
        row[2] = g * (d_col * (-s * p.x() - c * p.y()) + d_row * (c * p.x() - s * p.y()));
      }
    }
    return true;
  }

 private:
  const Interpolator& interpolator_;
  const LikelihoodField& field_;
  const std::vector<Eigen::Vector2d>& points_;
  double weight_, sign_, offset_;
};

class PriorCost {
 public:
  PriorCost(const geometry::Pose2& initial, double translation_weight, double rotation_weight)
      : initial_(initial), tw_(translation_weight), rw_(rotation_weight) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    residual[0] = T(tw_) * (pose[0] - T(initial_.x));
    residual[1] = T(tw_) * (pose[1] - T(initial_.y));
    residual[2] = T(rw_) * (pose[2] - T(initial_.theta));
    return true;
  }

 private:
  geometry::Pose2 initial_;
  double tw_, rw_;
};

}  // namespace

ScanMatchResult CeresRefine(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points,
                            const geometry::Pose2& initial, const CeresScanMatcherOptions& options) {
  ScanMatchResult result;
  if (field.empty() || points.empty()) return result;
  const cv::Mat& values = options.distance_residuals ? field.distances() : field.values();
  CV_Assert(values.isContinuous());
  Grid grid(values.ptr<float>(), 0, values.rows, 0, values.cols);
  Interpolator interpolator(grid);
  double pose[3] = {initial.x, initial.y, initial.theta};
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  // Distances in units of σ (the truncation is 3σ), or 1 − L, averaged over the points.
  const double weight = (options.distance_residuals ? 3.0 / field.max_distance() : 1.0) /
                        std::sqrt(static_cast<double>(points.size()));
  std::vector<ceres::ResidualBlockId> point_blocks = {problem.AddResidualBlock(
      new ScanPointsCost(interpolator, field, points, weight, options.distance_residuals), nullptr, pose)};
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 3, 3>(
                               new PriorCost(initial, options.translation_weight, options.rotation_weight)),
                           nullptr, pose);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.logging_type = ceres::SILENT;
  solver_options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.pose = geometry::Pose2(pose[0], pose[1], pose[2]);
  result.score = field.Score(points, result.pose.x, result.pose.y, result.pose.theta);
  result.success = summary.IsSolutionUsable();
  // Covariance: σ² (JᵀJ)⁻¹ of the point residuals in metres, floored.
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.residual_blocks = point_blocks;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  problem.Evaluate(evaluate, nullptr, &residuals, nullptr, &jacobian);
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  double sum_sq = 0.0;
  for (int r = 0; r < jacobian.num_rows; ++r) {
    Eigen::Vector3d row = Eigen::Vector3d::Zero();
    for (int k = jacobian.rows[r]; k < jacobian.rows[r + 1]; ++k) row(jacobian.cols[k]) = jacobian.values[k];
    row /= weight;
    jtj += row * row.transpose();
    const double unweighted = residuals[r] / weight;
    sum_sq += unweighted * unweighted;
  }
  const double dof = std::max(1.0, static_cast<double>(points.size()) - 3.0);
  const double variance = std::max(sum_sq / dof, 1e-6);
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  if (Eigen::FullPivLU<Eigen::Matrix3d>(jtj).rank() == 3) covariance = variance * jtj.inverse();
  const double min_t = options.min_translation_stddev * options.min_translation_stddev;
  const double min_r = options.min_rotation_stddev * options.min_rotation_stddev;
  covariance += Eigen::Vector3d(min_t, min_t, min_r).asDiagonal();
  result.covariance = 0.5 * (covariance + covariance.transpose());
  return result;
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
