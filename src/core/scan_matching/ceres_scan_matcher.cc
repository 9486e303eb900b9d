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

// r = w d(R(θ) p + t) for one scan point p, d the truncated distance to the field's points.
class PointCost {
 public:
  PointCost(const Interpolator& interpolator, const LikelihoodField& field, const Eigen::Vector2d& p, double weight,
            bool distance)
      : interpolator_(interpolator), field_(field), p_(p), weight_(weight), distance_(distance) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T x = cos(pose[2]) * T(p_.x()) - sin(pose[2]) * T(p_.y()) + pose[0];
    const T y = sin(pose[2]) * T(p_.x()) + cos(pose[2]) * T(p_.y()) + pose[1];
    const T col = (x - T(field_.origin().x())) / T(field_.resolution()) - T(0.5);
    const T row = (y - T(field_.origin().y())) / T(field_.resolution()) - T(0.5);
    T value;
    interpolator_.Evaluate(row, col, &value);
    residual[0] = T(weight_) * (distance_ ? value : T(1.0) - value);
    return true;
  }

 private:
  const Interpolator& interpolator_;
  const LikelihoodField& field_;
  Eigen::Vector2d p_;
  double weight_;
  bool distance_;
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
  // Distances in units of σ (the truncation is 4σ), or 1 − L, averaged over the points.
  const double weight = (options.distance_residuals ? 4.0 / field.max_distance() : 1.0) /
                        std::sqrt(static_cast<double>(points.size()));
  std::vector<ceres::ResidualBlockId> point_blocks;
  point_blocks.reserve(points.size());
  for (const auto& p : points) {
    point_blocks.push_back(problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PointCost, 1, 3>(new PointCost(interpolator, field, p, weight, options.distance_residuals)), nullptr,
        pose));
  }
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
