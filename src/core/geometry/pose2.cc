#include "lifelong_mapping/geometry/pose2.h"

#include <cmath>
#include <cstdio>

namespace lifelong_mapping {
namespace geometry {

double NormalizeAngle(double angle) {
  angle = std::fmod(angle, 2.0 * M_PI);
  if (angle <= -M_PI) angle += 2.0 * M_PI;
  if (angle > M_PI) angle -= 2.0 * M_PI;
  return angle;
}

Pose2::Pose2(double x_in, double y_in, double theta_in)
    : x(x_in), y(y_in), theta(NormalizeAngle(theta_in)) {}

Eigen::Matrix2d Pose2::rotation() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix2d r;
  r << c, -s, s, c;
  return r;
}

Eigen::Vector2d Pose2::operator*(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * p.x() - s * p.y() + x, s * p.x() + c * p.y() + y};
}

void AppendTransformed(const Pose2& pose, const std::vector<Eigen::Vector2d>& points, std::vector<Eigen::Vector2d>* out) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  out->reserve(out->size() + points.size());
  for (const Eigen::Vector2d& p : points) out->emplace_back(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
}

std::string Pose2::ToString() const {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "(%.4f, %.4f, %.4f)", x, y, theta);
  return buffer;
}

Pose2 Compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return Pose2(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.theta + b.theta);
}

Pose2 Inverse(const Pose2& a) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return Pose2(-c * a.x - s * a.y, s * a.x - c * a.y, -a.theta);
}

Pose2 Between(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return Pose2(c * dx + s * dy, -s * dx + c * dy, b.theta - a.theta);
}

Eigen::Matrix3d ComposeJacobianFirst(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  Eigen::Matrix3d j;
  j << 1, 0, -s * b.x - c * b.y,  //
      0, 1, c * b.x - s * b.y,    //
      0, 0, 1;
  return j;
}

Eigen::Matrix3d ComposeJacobianSecond(const Pose2& a, const Pose2& /*b*/) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  Eigen::Matrix3d j;
  j << c, -s, 0,  //
      s, c, 0,    //
      0, 0, 1;
  return j;
}

Eigen::Matrix3d InverseJacobian(const Pose2& a) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  Eigen::Matrix3d j;
  j << -c, -s, s * a.x - c * a.y,  //
      s, -c, c * a.x + s * a.y,    //
      0, 0, -1;
  return j;
}

UncertainPose2 Compose(const UncertainPose2& a, const UncertainPose2& b) {
  const Eigen::Matrix3d j1 = ComposeJacobianFirst(a.mean, b.mean);
  const Eigen::Matrix3d j2 = ComposeJacobianSecond(a.mean, b.mean);
  UncertainPose2 result;
  result.mean = Compose(a.mean, b.mean);
  result.covariance = j1 * a.covariance * j1.transpose() + j2 * b.covariance * j2.transpose();
  return result;
}

UncertainPose2 Inverse(const UncertainPose2& a) {
  const Eigen::Matrix3d j = InverseJacobian(a.mean);
  UncertainPose2 result;
  result.mean = Inverse(a.mean);
  result.covariance = j * a.covariance * j.transpose();
  return result;
}

}  // namespace geometry
}  // namespace lifelong_mapping
