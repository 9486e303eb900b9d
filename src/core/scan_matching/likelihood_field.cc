#include "lifelong_mapping/scan_matching/likelihood_field.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace lifelong_mapping {
namespace scan_matching {

LikelihoodField::LikelihoodField(const std::vector<Eigen::Vector2d>& points, double resolution, double sigma,
                                 double margin, bool with_distances, int padding)
    : resolution_(resolution), padding_(std::max(0, padding)) {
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
  // Every cell within 3σ of a point holds exp(−d²/2σ²) of its exact distance d to the nearest
  // point (cell centre to the true point position, so there is no quantization bias), within a
  // square around each point a little wider than its 3σ disc (`radius` below); farther cells stay
  // 0. O(points · (2 radius + 1)²) to find each cell's nearest d², then
  // one exp per cell: exp is monotone, so the exp of the least d² is the greatest exp, bit for bit.
  padded_ = cv::Mat(rows + 2 * padding_, cols + 2 * padding_, CV_32F, cv::Scalar(0));
  values_ = padded_(cv::Rect(padding_, padding_, cols, rows));
  max_distance_ = 3.0 * sigma;
  if (with_distances) distances_ = cv::Mat(rows, cols, CV_32F, cv::Scalar(static_cast<float>(max_distance_)));
  // Least d² per cell, valid between the first and last column a point reached in each row (the
  // rest of the raster stays at the fills above, and neither needs nor gets a second pass).
  // Its raster is scratch memory kept per thread: a local submap's field is rebuilt at every
  // keyframe, and a fresh 5 MB block each time costed page faults (about 3 % of a run).
  thread_local std::vector<double> scratch;
  scratch.resize(static_cast<size_t>(rows) * static_cast<size_t>(cols));
  cv::Mat nearest(rows, cols, CV_64F, scratch.data());
  std::vector<int> first(rows, cols), last(rows, -1);
  const double infinity = std::numeric_limits<double>::infinity();
  // Cells up to radius from a point's cell in x or y. For σ = res this is 4, not 3: 3σ / res is
  // 3.0000000000000004 in double. The square then reaches a cell past the 3σ disc, and its
  // corners keep the likelihood's tail down to about 1e-9; cut to 3 cells, the benchmarks came
  // out slightly worse (ACES 0.0383 m, Intel 0.0181 m), so it stays.
  const int radius = static_cast<int>(std::ceil(3.0 * sigma / resolution));
  const double inv_two_sigma_sq = 1.0 / (2.0 * sigma * sigma);
  std::vector<double> dx2(static_cast<size_t>(2 * radius + 1));  // per point: (dx)² of its columns
  for (const auto& p : points) {
    const double pc = (p.x() - origin_.x()) / resolution - 0.5;  // continuous cell coordinates
    const double pr = (p.y() - origin_.y()) / resolution - 0.5;
    const int c0 = static_cast<int>(std::lround(pc)), r0 = static_cast<int>(std::lround(pr));
    const int ca = std::max(0, c0 - radius), cb = std::min(cols - 1, c0 + radius);
    for (int c = ca; c <= cb; ++c) {
      const double dx = (c - pc) * resolution;
      dx2[static_cast<size_t>(c - ca)] = dx * dx;
    }
    for (int r = std::max(0, r0 - radius); r <= std::min(rows - 1, r0 + radius); ++r) {
      double* row = nearest.ptr<double>(r);
      if (last[r] < first[r]) {
        std::fill(row + ca, row + cb + 1, infinity);
        first[r] = ca, last[r] = cb;
      } else {
        if (ca < first[r]) std::fill(row + ca, row + first[r], infinity), first[r] = ca;
        if (cb > last[r]) std::fill(row + last[r] + 1, row + cb + 1, infinity), last[r] = cb;
      }
      const double dy = (r - pr) * resolution, dy2 = dy * dy;
      double* cell = row + ca;
      for (int k = 0; k <= cb - ca; ++k) cell[k] = std::min(cell[k], dx2[static_cast<size_t>(k)] + dy2);
    }
  }
  for (int r = 0; r < rows; ++r) {
    const double* d2 = nearest.ptr<double>(r);
    float* row = values_.ptr<float>(r);
    for (int c = first[r]; c <= last[r]; ++c) {
      if (std::isfinite(d2[c])) row[c] = std::exp(static_cast<float>(-d2[c] * inv_two_sigma_sq));
    }
    if (!with_distances) continue;
    float* distance_row = distances_.ptr<float>(r);
    for (int c = first[r]; c <= last[r]; ++c) {
      if (std::isfinite(d2[c])) distance_row[c] = static_cast<float>(std::min(std::sqrt(d2[c]), max_distance_));
    }
  }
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
