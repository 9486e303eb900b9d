#include "lifelong_mapping/scan_matching/likelihood_field.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace lifelong_mapping {
namespace scan_matching {

LikelihoodField::LikelihoodField(const std::vector<Eigen::Vector2d>& points, double resolution, double sigma,
                                 double margin)
    : resolution_(resolution) {
  if (points.empty()) return;
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = lo - Eigen::Vector2d(margin, margin);
  const int cols = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / resolution)) + 1;
  const int rows = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / resolution)) + 1;
  // distanceTransform measures the distance to the nearest zero pixel: points are zeros.
  cv::Mat free_space(rows, cols, CV_8U, cv::Scalar(255));
  for (const auto& p : points) {
    const int c = static_cast<int>(std::floor((p.x() - origin_.x()) / resolution));
    const int r = static_cast<int>(std::floor((p.y() - origin_.y()) / resolution));
    if (c >= 0 && r >= 0 && c < cols && r < rows) free_space.at<uint8_t>(r, c) = 0;
  }
  cv::Mat distance;
  cv::distanceTransform(free_space, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const double scale = resolution * resolution / (2.0 * sigma * sigma);
  cv::Mat exponent = distance.mul(distance) * (-scale);
  cv::exp(exponent, values_);
}

float LikelihoodField::At(double x, double y) const {
  return AtCell(static_cast<int>(std::floor((x - origin_.x()) / resolution_)),
                static_cast<int>(std::floor((y - origin_.y()) / resolution_)));
}

double LikelihoodField::Score(const std::vector<Eigen::Vector2d>& points, double x, double y, double theta) const {
  if (points.empty()) return 0.0;
  const double c = std::cos(theta), s = std::sin(theta);
  double sum = 0.0;
  for (const auto& p : points) sum += At(c * p.x() - s * p.y() + x, s * p.x() + c * p.y() + y);
  return sum / static_cast<double>(points.size());
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
