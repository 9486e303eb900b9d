// SE(2) compounding, inverse and first-order covariance propagation against numeric Jacobians.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace geometry {
namespace {

Eigen::Vector3d Diff(const Pose2& a, const Pose2& b) {
  return {a.x - b.x, a.y - b.y, NormalizeAngle(a.theta - b.theta)};
}

template <typename F>
Eigen::Matrix3d NumericJacobian(F f, const Pose2& at) {
  Eigen::Matrix3d j;
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d plus = at.vector(), minus = at.vector();
    plus(k) += h;
    minus(k) -= h;
    j.col(k) = Diff(f(Pose2::FromVector(plus)), f(Pose2::FromVector(minus))) / (2 * h);
  }
  return j;
}

TEST(Pose2, NormalizeAngleIsInHalfOpenInterval) {
  EXPECT_NEAR(NormalizeAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(NormalizeAngle(-3.5 * M_PI), 0.5 * M_PI, 1e-12);
  EXPECT_NEAR(NormalizeAngle(0.25), 0.25, 1e-15);
}

TEST(Pose2, ComposeInverseAndBetweenAreConsistent) {
  const Pose2 a(1.0, -2.0, 0.7), b(0.3, 0.4, -2.9);
  const Pose2 ab = Compose(a, b);
  EXPECT_LT(Diff(Between(a, ab), b).norm(), 1e-12);
  EXPECT_LT(Diff(Compose(a, Inverse(a)), Pose2()).norm(), 1e-12);
  EXPECT_LT(Diff(Compose(Inverse(a), ab), b).norm(), 1e-12);
  // A point maps the same way through the composed transform and through both in turn.
  const Eigen::Vector2d p(0.5, -1.5);
  EXPECT_LT((ab * p - a * (b * p)).norm(), 1e-12);
  // 90 degrees: (1, 0) in a frame rotated by pi/2 at the origin is (0, 1).
  EXPECT_LT((Pose2(0, 0, M_PI / 2) * Eigen::Vector2d(1, 0) - Eigen::Vector2d(0, 1)).norm(), 1e-12);
}

TEST(Pose2, AppendTransformedAppendsTheOnePointTransformOfEachPoint) {
  const Pose2 pose(1.5, -2.0, 2.7);
  const std::vector<Eigen::Vector2d> points = {{0.0, 0.0}, {1.0, 0.0}, {-3.25, 4.5}, {1e-3, -7.0}};
  std::vector<Eigen::Vector2d> out = {{9.0, 9.0}};  // kept: the points are appended
  AppendTransformed(pose, points, &out);
  ASSERT_EQ(out.size(), points.size() + 1);
  EXPECT_EQ(out[0], Eigen::Vector2d(9.0, 9.0));
  for (size_t i = 0; i < points.size(); ++i) EXPECT_EQ(out[i + 1], pose * points[i]) << i;  // bit for bit
  // The first point is the pose's origin; the second lies one metre along its heading.
  EXPECT_NEAR(out[1].x(), 1.5, 1e-15);
  EXPECT_NEAR((out[2] - out[1]).x(), std::cos(2.7), 1e-15);
  EXPECT_NEAR((out[2] - out[1]).y(), std::sin(2.7), 1e-15);
}

TEST(Pose2, JacobiansMatchNumericDifferentiation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose2 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d j1 = NumericJacobian([&](const Pose2& x) { return Compose(x, b); }, a);
    const Eigen::Matrix3d j2 = NumericJacobian([&](const Pose2& x) { return Compose(a, x); }, b);
    const Eigen::Matrix3d ji = NumericJacobian([&](const Pose2& x) { return Inverse(x); }, a);
    EXPECT_LT((j1 - ComposeJacobianFirst(a, b)).norm(), 1e-6);
    EXPECT_LT((j2 - ComposeJacobianSecond(a, b)).norm(), 1e-6);
    EXPECT_LT((ji - InverseJacobian(a)).norm(), 1e-6);
  }
}

TEST(Pose2, CovariancePropagationMatchesMonteCarlo) {
  // Compounding two uncertain poses: the first-order covariance agrees with sampling for small noise.
  UncertainPose2 a{Pose2(1.0, 0.5, 0.3), Eigen::Vector3d(0.01, 0.02, 0.001).asDiagonal()};
  UncertainPose2 b{Pose2(2.0, -1.0, 1.0), Eigen::Vector3d(0.03, 0.01, 0.002).asDiagonal()};
  const UncertainPose2 c = Compose(a, b);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d la = a.covariance.llt().matrixL(), lb = b.covariance.llt().matrixL();
  const int kSamples = 200000;
  Eigen::Matrix3d sample_cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const Pose2 sa = Pose2::FromVector(a.mean.vector() + la * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Pose2 sb = Pose2::FromVector(b.mean.vector() + lb * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Vector3d d = Diff(Compose(sa, sb), c.mean);
    sample_cov += d * d.transpose();
  }
  sample_cov /= kSamples;
  EXPECT_LT((sample_cov - c.covariance).norm() / c.covariance.norm(), 0.03);
  // The inverse's covariance, every entry, against sampling ⊖a (a has a large offset from the
  // origin, so the off-diagonal terms are large and a sign error in them shows).
  const UncertainPose2 inv = Inverse(a);
  Eigen::Matrix3d inverse_cov = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const Pose2 sa = Pose2::FromVector(a.mean.vector() + la * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    const Eigen::Vector3d d = Diff(geometry::Inverse(sa), inv.mean);
    inverse_cov += d * d.transpose();
  }
  inverse_cov /= kSamples;
  EXPECT_GT(std::abs(inv.covariance(0, 1)), 0.1 * inv.covariance.norm()) << "no off-diagonal term to check";
  EXPECT_LT((inverse_cov - inv.covariance).norm() / inv.covariance.norm(), 0.03);
}

}  // namespace
}  // namespace geometry
}  // namespace lifelong_mapping
