// Ceres residuals of one relative-pose edge, shared by the optimizer and the exact-marginal oracle.
#ifndef LIFELONG_MAPPING_POSE_GRAPH_INTERNAL_COST_FUNCTIONS_H_
#define LIFELONG_MAPPING_POSE_GRAPH_INTERNAL_COST_FUNCTIONS_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cmath>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace pose_graph {
namespace internal {

template <typename T>
T WrapAngle(const T& a) {
  using std::atan2;
  using std::cos;
  using std::sin;
  return atan2(sin(a), cos(a));
}

// r = Ω^{1/2} [R_aᵀ(t_b − t_a) − t_ab ; wrap(θ_b − θ_a − θ_ab)]  (r is 3-dimensional).
class MahalanobisEdgeCost {
 public:
  MahalanobisEdgeCost(const geometry::Pose2& z, const Eigen::Matrix3d& sqrt_information)
      : z_(z), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    using std::cos;
    using std::sin;
    const T ca = cos(a[2]), sa = sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    Eigen::Matrix<T, 3, 1> e;
    e(0) = ca * dx + sa * dy - T(z_.x);
    e(1) = -sa * dx + ca * dy - T(z_.y);
    e(2) = WrapAngle(b[2] - a[2] - T(z_.theta));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = sqrt_information_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* Create(const geometry::Pose2& z, const Eigen::Matrix3d& information);

 private:
  geometry::Pose2 z_;
  Eigen::Matrix3d sqrt_information_;
};

// SE-Sync (Rosen et al. 2019, Eq. 10): κ‖R_b − R_a R_ab‖²_F + τ‖t_b − t_a − R_a t_ab‖², written as
// four residuals whose squares sum to half of that (Ceres minimizes ½‖r‖²).
class SeSyncEdgeCost {
 public:
  SeSyncEdgeCost(const geometry::Pose2& z, double tau, double kappa)
      : z_(z), sqrt_tau_(std::sqrt(tau)), sqrt_2kappa_(std::sqrt(2.0 * kappa)) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    using std::cos;
    using std::sin;
    const T ca = cos(a[2]), sa = sin(a[2]);
    const T rx = ca * T(z_.x) - sa * T(z_.y);
    const T ry = sa * T(z_.x) + ca * T(z_.y);
    residual[0] = T(sqrt_tau_) * (b[0] - a[0] - rx);
    residual[1] = T(sqrt_tau_) * (b[1] - a[1] - ry);
    const T predicted = a[2] + T(z_.theta);
    residual[2] = T(sqrt_2kappa_) * (cos(b[2]) - cos(predicted));
    residual[3] = T(sqrt_2kappa_) * (sin(b[2]) - sin(predicted));
    return true;
  }

  static ceres::CostFunction* Create(const geometry::Pose2& z, const Eigen::Matrix3d& information);

 private:
  geometry::Pose2 z_;
  double sqrt_tau_;
  double sqrt_2kappa_;
};

}  // namespace internal
}  // namespace pose_graph
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_POSE_GRAPH_INTERNAL_COST_FUNCTIONS_H_
