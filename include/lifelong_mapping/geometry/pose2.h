// SE(2) poses: compounding (⊕), inverse (⊖) and the relative pose between two poses, with the
// first-order covariance propagation of Smith, Self and Cheeseman (1990) that the relative
// uncertainty of seed 000 (Sec. III-B, Eq. 7) is built from. Angles are always kept in (-pi, pi].
#ifndef LIFELONG_MAPPING_GEOMETRY_POSE2_H_
#define LIFELONG_MAPPING_GEOMETRY_POSE2_H_

#include <Eigen/Core>
#include <string>
#include <vector>

namespace lifelong_mapping {
namespace geometry {

// Wraps an angle into (-pi, pi].
double NormalizeAngle(double angle);

// A rigid 2D transform: a point p in the child frame maps to R(theta) p + (x, y) in the parent.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  Pose2() = default;
  Pose2(double x_in, double y_in, double theta_in);

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const;
  Eigen::Vector3d vector() const { return {x, y, theta}; }
  static Pose2 FromVector(const Eigen::Vector3d& v) { return Pose2(v.x(), v.y(), v(2)); }

  // Transforms a point from this pose's frame into the parent frame.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const;
  std::string ToString() const;
};

// Appends pose * p for every p of `points` to `out` (one cos and sin for all of them; the same
// values as the one-point operator).
void AppendTransformed(const Pose2& pose, const std::vector<Eigen::Vector2d>& points, std::vector<Eigen::Vector2d>* out);

// a ⊕ b: the pose b, given in the frame of a, expressed in a's parent frame.
Pose2 Compose(const Pose2& a, const Pose2& b);
// ⊖a: the parent frame expressed in the frame of a.
Pose2 Inverse(const Pose2& a);
// ⊖a ⊕ b: the pose b expressed in the frame of a.
Pose2 Between(const Pose2& a, const Pose2& b);
inline Pose2 operator*(const Pose2& a, const Pose2& b) { return Compose(a, b); }

// Jacobians of the operations above, with respect to (x, y, theta) of each argument.
Eigen::Matrix3d ComposeJacobianFirst(const Pose2& a, const Pose2& b);
Eigen::Matrix3d ComposeJacobianSecond(const Pose2& a, const Pose2& b);
Eigen::Matrix3d InverseJacobian(const Pose2& a);

// A pose with a 3x3 covariance of (x, y, theta), expressed in the pose's parent frame.
struct UncertainPose2 {
  Pose2 mean;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

// a ⊕ b for independent a and b: Σ = J1 Σa J1ᵀ + J2 Σb J2ᵀ (first order).
UncertainPose2 Compose(const UncertainPose2& a, const UncertainPose2& b);
// ⊖a with Σ = J Σa Jᵀ.
UncertainPose2 Inverse(const UncertainPose2& a);

}  // namespace geometry
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_GEOMETRY_POSE2_H_
