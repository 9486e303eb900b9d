// Sub-cell refinement of a scan pose against a likelihood field with Ceres' TinySolver (its
// Levenberg-Marquardt for small dense problems: a 3-parameter problem solved thousands of times
// a run, where the general ceres::Solver's per-problem set-up took ~30 % of it). Minimizes, over the
// points, (1 − L(T·p))² (default) or d(T·p)²/σ² with d the field's truncated distance to its
// nearest point, bicubically interpolated (ceres::BiCubicInterpolator), plus weak priors that
// keep the pose near the initial guess (as Cartographer's 2D matcher). The covariance is the
// inverse Gauss-Newton Hessian scaled by the residual variance, with floors.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_CERES_SCAN_MATCHER_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_CERES_SCAN_MATCHER_H_

#include <vector>

#include "lifelong_mapping/scan_matching/likelihood_field.h"
#include "lifelong_mapping/scan_matching/scan_match_result.h"

namespace lifelong_mapping {
namespace scan_matching {

struct CeresScanMatcherOptions {
  // true: residual d(T·p)/σ (truncated distance); false: 1 − L(T·p) (likelihood, flat at the optimum
  // so the priors weigh more: steadier in corridors).
  bool distance_residuals = false;
  double translation_weight = 2.0;  // prior weight on the translation from the initial guess
  double rotation_weight = 2.0;     // prior weight on the rotation from the initial guess
  int max_iterations = 20;
  // Levenberg-Marquardt stops when the cost changes by less than this fraction of the initial
  // cost, or when a step (from the initial guess, m and rad) is shorter than parameter_tolerance
  // times the distance from the initial guess plus parameter_tolerance.
  double function_tolerance = 1e-4;
  double parameter_tolerance = 1e-8;
  double min_translation_stddev = 0.01;  // m, covariance floor
  double min_rotation_stddev = 0.004;    // rad, covariance floor
};

ScanMatchResult CeresRefine(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points,
                            const geometry::Pose2& initial, const CeresScanMatcherOptions& options);

// σ² (JᵀJ)⁻¹, the covariance of a least-squares match from its normal matrix, made positive
// definite whatever JᵀJ's condition. Up to a condition of 1e9 it is the plain inverse. A nearly
// singular JᵀJ (a featureless corridor) has a plain inverse that need not be positive definite,
// nor accurate across the corridor, and a singular one none: there JᵀJ's eigenvalues are floored
// at 1e-9 of the largest and at σ² (tight across, along it at most 1 m² or 1 rad², the identity
// that a JᵀJ with no positive eigenvalue, nothing observed, gives).
Eigen::Matrix3d MatchCovariance(const Eigen::Matrix3d& jtj, double variance);

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_CERES_SCAN_MATCHER_H_
