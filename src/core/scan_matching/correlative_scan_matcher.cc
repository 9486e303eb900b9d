#include "lifelong_mapping/scan_matching/correlative_scan_matcher.h"

#include <algorithm>
#include <cmath>

#include "lifelong_mapping/scan_matching/discrete_scan.h"

namespace lifelong_mapping {
namespace scan_matching {

ScanMatchResult CorrelativeMatch(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points,
                                 const geometry::Pose2& initial, const SearchWindow& window) {
  ScanMatchResult result;
  if (field.empty() || points.empty()) return result;
  double max_range = 0.0;
  for (const auto& p : points) max_range = std::max(max_range, p.norm());
  const double res = field.resolution();
  const double step = window.angular_step > 0.0 ? window.angular_step : AngularStep(res, max_range);
  const int n_angles = static_cast<int>(std::ceil(window.angular / step));
  const int n_lin = static_cast<int>(std::ceil(window.linear / res));
  const double n_points = static_cast<double>(points.size());
  // Scores of every (angle, dx, dy) of the window, kept for the covariance (Olson 2009, Eq. 14-16).
  struct Sample {
    double theta, x, y, score;
  };
  std::vector<Sample> samples;
  samples.reserve(static_cast<size_t>((2 * n_angles + 1) * (2 * n_lin + 1) * (2 * n_lin + 1)));
  Sample best{initial.theta, initial.x, initial.y, -1.0};
  for (int a = -n_angles; a <= n_angles; ++a) {
    const double theta = initial.theta + a * step;
    const DiscreteScan scan = DiscretizeForWindow(points, geometry::Pose2(initial.x, initial.y, theta), field.origin(), res,
                                                  field.width(), field.height(), field.padding(), n_lin);
    for (int dy = -n_lin; dy <= n_lin; ++dy) {
      for (int dx = -n_lin; dx <= n_lin; ++dx) {
        const Sample sample{theta, initial.x + dx * res, initial.y + dy * res, ScoreShifted(field.padded_values(), scan, dx, dy)};
        samples.push_back(sample);
        if (sample.score > best.score) best = sample;
      }
    }
  }
  // Weights exp(N (s − s_max)): the score is a mean per-point likelihood, N points observe it.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  double total = 0.0;
  for (const Sample& sample : samples) {
    const double w = std::exp(0.5 * n_points * (sample.score - best.score));
    const Eigen::Vector3d v(sample.x - best.x, sample.y - best.y, sample.theta - best.theta);
    mean += w * v;
    second += w * v * v.transpose();
    total += w;
  }
  mean /= total;
  Eigen::Matrix3d covariance = second / total - mean * mean.transpose();
  covariance += Eigen::Vector3d(res * res / 12.0, res * res / 12.0, step * step / 12.0).asDiagonal();
  result.success = true;
  result.pose = geometry::Pose2(best.x, best.y, best.theta);
  result.score = best.score;
  result.covariance = covariance;
  return result;
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
