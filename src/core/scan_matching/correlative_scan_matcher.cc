#include "lifelong_mapping/scan_matching/correlative_scan_matcher.h"

#include <algorithm>
#include <cmath>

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
  std::vector<Eigen::Vector2i> cells(points.size());
  std::vector<int> offsets(points.size());  // row · cols + col of each cell
  const cv::Mat& values = field.values();
  Sample best{initial.theta, initial.x, initial.y, -1.0};
  for (int a = -n_angles; a <= n_angles; ++a) {
    const double theta = initial.theta + a * step;
    const double c = std::cos(theta), s = std::sin(theta);
    int min_col = values.cols, max_col = -1, min_row = values.rows, max_row = -1;
    for (size_t i = 0; i < points.size(); ++i) {
      const double x = c * points[i].x() - s * points[i].y() + initial.x;
      const double y = s * points[i].x() + c * points[i].y() + initial.y;
      cells[i] = {static_cast<int>(std::floor((x - field.origin().x()) / res)),
                  static_cast<int>(std::floor((y - field.origin().y()) / res))};
      offsets[i] = cells[i].y() * values.cols + cells[i].x();
      min_col = std::min(min_col, cells[i].x()), max_col = std::max(max_col, cells[i].x());
      min_row = std::min(min_row, cells[i].y()), max_row = std::max(max_row, cells[i].y());
    }
    // Inside the field for every shift of the window: no bounds test per point (the same sum in
    // the same order as AtCell's).
    const bool inside = min_col - n_lin >= 0 && min_row - n_lin >= 0 && max_col + n_lin < values.cols &&
                        max_row + n_lin < values.rows && values.isContinuous();
    const float* data = values.ptr<float>(0);
    for (int dy = -n_lin; dy <= n_lin; ++dy) {
      for (int dx = -n_lin; dx <= n_lin; ++dx) {
        double sum = 0.0;
        if (inside) {
          const int shift = dy * values.cols + dx;
          for (int offset : offsets) sum += data[offset + shift];
        } else {
          for (const auto& cell : cells) sum += field.AtCell(cell.x() + dx, cell.y() + dy);
        }
        const Sample sample{theta, initial.x + dx * res, initial.y + dy * res, sum / n_points};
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
