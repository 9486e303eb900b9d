#include "lifelong_mapping/scan_matching/ceres_scan_matcher.h"

#include <glog/logging.h>

#include <Eigen/Dense>

// Ceres' interpolator (Grid2D, BiCubicInterpolator, CubicHermiteSpline) is templates this file
// alone instantiates. Declared hidden, those instantiations are no longer interposable symbols of
// this shared library, so they are called directly and can be inlined, instead of through its
// PLT (the spline alone was a tenth of a SLAM run's instructions). Only header-only code may come
// in here: a hidden declaration of anything libceres or glog defines would not link.
#pragma GCC visibility push(hidden)
#include <ceres/cubic_interpolation.h>
#include <ceres/tiny_solver.h>
#pragma GCC visibility pop

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lifelong_mapping {
namespace scan_matching {
namespace {

using Grid = ceres::Grid2D<float, 1>;
using Interpolator = ceres::BiCubicInterpolator<Grid>;

// The scan's alignment as one small dense least-squares problem for ceres::TinySolver (Ceres'
// Levenberg-Marquardt without the general solver's per-problem set-up, ~30 % of the
// time of a 3-parameter problem). Residual i < N is w · d(R(θ) p_i + t) with distance residuals,
// else w · (1 − L(R(θ) p_i + t)), with analytic Jacobians from the interpolator's gradient; the
// last three are the priors keeping the pose near the initial guess.
class ScanAlignment {
 public:
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 3 };

  ScanAlignment(const Interpolator& interpolator, const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points,
                double weight, bool distance, const geometry::Pose2& initial, double translation_weight,
                double rotation_weight)
      : interpolator_(interpolator), field_(field), points_(points), weight_(weight), sign_(distance ? 1.0 : -1.0),
        offset_(distance ? 0.0 : 1.0), initial_(initial), tw_(translation_weight), rw_(rotation_weight) {}

  int NumResiduals() const { return static_cast<int>(points_.size()) + 3; }

  // `jacobian` is column-major, NumResiduals() × 3 (TinySolver's layout), or null. TinySolver
  // evaluates a trial step without the Jacobian and, when it accepts the step, the same point again
  // with it: the last point's residuals and Jacobian are kept, so the interpolation (most of the
  // cost) runs once per point.
  bool operator()(const double* delta, double* residuals, double* jacobian) const {
    if (!cached_ || delta[0] != cached_delta_[0] || delta[1] != cached_delta_[1] || delta[2] != cached_delta_[2]) {
      Evaluate(delta);
    }
    std::copy(cached_residuals_.begin(), cached_residuals_.end(), residuals);
    if (jacobian != nullptr) std::copy(cached_jacobian_.begin(), cached_jacobian_.end(), jacobian);
    return true;
  }

 private:
  // Flattened: the interpolator's six splines per point inlined here (GCC otherwise calls them).
  __attribute__((flatten)) void Evaluate(const double* delta) const {
    const int n = static_cast<int>(points_.size()), rows = n + 3;
    cached_residuals_.resize(static_cast<size_t>(rows));
    cached_jacobian_.resize(static_cast<size_t>(3 * rows));
    double* residuals = cached_residuals_.data();
    double* jacobian = cached_jacobian_.data();
    const double pose[3] = {initial_.x + delta[0], initial_.y + delta[1], initial_.theta + delta[2]};
    const double c = std::cos(pose[2]), s = std::sin(pose[2]);
    const double g = weight_ * sign_ / field_.resolution();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d& p = points_[static_cast<size_t>(i)];
      const double x = c * p.x() - s * p.y() + pose[0];
      const double y = s * p.x() + c * p.y() + pose[1];
      double value, d_row, d_col;
      interpolator_.Evaluate(field_.RowOf(y), field_.ColOf(x), &value, &d_row, &d_col);
      residuals[i] = weight_ * (offset_ + sign_ * value);
      jacobian[i] = g * d_col;
      jacobian[rows + i] = g * d_row;
      jacobian[2 * rows + i] = g * (d_col * (-s * p.x() - c * p.y()) + d_row * (c * p.x() - s * p.y()));
    }
    residuals[n] = tw_ * delta[0];
    residuals[n + 1] = tw_ * delta[1];
    residuals[n + 2] = rw_ * delta[2];
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) jacobian[j * rows + n + k] = j == k ? (k < 2 ? tw_ : rw_) : 0.0;
    }
    std::copy(delta, delta + 3, cached_delta_);
    cached_ = true;
  }

  const Interpolator& interpolator_;
  const LikelihoodField& field_;
  const std::vector<Eigen::Vector2d>& points_;
  double weight_, sign_, offset_;
  geometry::Pose2 initial_;
  double tw_, rw_;
  mutable bool cached_ = false;
  mutable double cached_delta_[3] = {0.0, 0.0, 0.0};
  mutable std::vector<double> cached_residuals_, cached_jacobian_;
};

}  // namespace

ScanMatchResult CeresRefine(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points,
                            const geometry::Pose2& initial, const CeresScanMatcherOptions& options) {
  ScanMatchResult result;
  if (field.empty() || points.empty()) return result;
  // The likelihoods with their zero border (the interpolator clamps to the raster's edge, and the
  // field's own edge is 0 as well: the margin is wider than the likelihood's 3σ reach).
  const cv::Mat& values = options.distance_residuals ? field.distances() : field.padded_values();
  const int pad = options.distance_residuals ? 0 : field.padding();
  if (values.empty()) throw std::invalid_argument("CeresRefine: distance residuals need a field made with distances");
  CV_Assert(values.isContinuous());
  Grid grid(values.ptr<float>(), -pad, values.rows - pad, -pad, values.cols - pad);
  Interpolator interpolator(grid);
  // Distances in units of σ (the truncation is 3σ), or 1 − L, averaged over the points.
  const double weight = (options.distance_residuals ? 3.0 / field.max_distance() : 1.0) /
                        std::sqrt(static_cast<double>(points.size()));
  const ScanAlignment alignment(interpolator, field, points, weight, options.distance_residuals, initial,
                                options.translation_weight, options.rotation_weight);
  const int n = static_cast<int>(points.size()), rows = n + 3;
  Eigen::VectorXd residuals(rows);
  Eigen::MatrixXd jacobian(rows, 3);
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();  // from the initial pose
  alignment(delta.data(), residuals.data(), nullptr);
  ceres::TinySolver<ScanAlignment> solver;
  // function_tolerance is relative, as in ceres::Solver; TinySolver compares 2·Δcost with an
  // absolute tolerance, so it is scaled by the initial cost.
  solver.options.max_num_iterations = options.max_iterations + 1;  // TinySolver counts the first evaluation
  solver.options.function_tolerance = 2.0 * options.function_tolerance * 0.5 * residuals.squaredNorm();
  solver.options.parameter_tolerance = options.parameter_tolerance;
  solver.Solve(alignment, &delta);
  result.pose = geometry::Pose2(initial.x + delta[0], initial.y + delta[1], initial.theta + delta[2]);
  result.score = field.Score(points, result.pose.x, result.pose.y, result.pose.theta);
  result.success = delta.allFinite();
  // Covariance: σ² (JᵀJ)⁻¹ of the point residuals in metres, floored.
  alignment(delta.data(), residuals.data(), jacobian.data());
  const Eigen::MatrixXd point_rows = jacobian.topRows(n) / weight;
  const Eigen::Matrix3d jtj = point_rows.transpose() * point_rows;
  const double sum_sq = residuals.head(n).squaredNorm() / (weight * weight);
  const double dof = std::max(1.0, static_cast<double>(points.size()) - 3.0);
  const double variance = std::max(sum_sq / dof, 1e-6);
  Eigen::Matrix3d covariance = MatchCovariance(jtj, variance);
  const double min_t = options.min_translation_stddev * options.min_translation_stddev;
  const double min_r = options.min_rotation_stddev * options.min_rotation_stddev;
  covariance += Eigen::Vector3d(min_t, min_t, min_r).asDiagonal();
  result.covariance = 0.5 * (covariance + covariance.transpose());
  return result;
}

Eigen::Matrix3d MatchCovariance(const Eigen::Matrix3d& jtj, double variance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(0.5 * (jtj + jtj.transpose()));
  const double largest = eigen.info() == Eigen::Success ? eigen.eigenvalues().maxCoeff() : 0.0;
  if (!(largest > 0.0 && std::isfinite(largest))) return Eigen::Matrix3d::Identity();
  // Conditioned well enough: the plain inverse (what every match but a corridor's takes).
  if (eigen.eigenvalues().minCoeff() >= 1e-9 * largest) return variance * jtj.inverse();
  // Along what was not observed, no looser than the identity (1 m², 1 rad²) a singular JᵀJ gave
  // before: a sequential edge adds odometry's covariance to the match's, and a variance without
  // bound there would leave the edge no information along a corridor.
  const Eigen::Vector3d floored = eigen.eigenvalues().cwiseMax(std::max(1e-9 * largest, variance));
  return variance * eigen.eigenvectors() * floored.cwiseInverse().asDiagonal() * eigen.eigenvectors().transpose();
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
