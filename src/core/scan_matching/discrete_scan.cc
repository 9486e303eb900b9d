#include "lifelong_mapping/scan_matching/discrete_scan.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lifelong_mapping {
namespace scan_matching {

namespace {
// floor(v) as an int where it fits one, the same value as static_cast<int>(std::floor(v)) without
// the libm call: truncate, then step down for a negative non-integer.
inline int FloorToInt(double v) {
  const int t = static_cast<int>(v);
  return t - (v < static_cast<double>(t) ? 1 : 0);
}

void Extend(DiscreteScan::Box* box, const Eigen::Vector2i& cell) {
  box->min_col = std::min(box->min_col, cell.x()), box->max_col = std::max(box->max_col, cell.x());
  box->min_row = std::min(box->min_row, cell.y()), box->max_row = std::max(box->max_row, cell.y());
}

// Discretize, keeping a point only when `keep(col, row)` says so.
template <typename Keep>
DiscreteScan DiscretizeKeeping(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                               const Eigen::Vector2d& origin, double resolution, int cols, int pad, Keep keep) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double ox = origin.x(), oy = origin.y(), px = pose.x, py = pose.y;
  const double inverse_resolution = 1.0 / resolution;  // a product instead of two divisions per point
  DiscreteScan scan;
  scan.pad = pad;
  scan.count = points.size();
  scan.cells.resize(points.size());
  scan.offsets.resize(points.size());
  const int stride = cols + 2 * pad;
  size_t n = 0;
  for (const Eigen::Vector2d& p : points) {
    const double x = c * p.x() - s * p.y() + px, y = s * p.x() + c * p.y() + py;
    const int col = FloorToInt((x - ox) * inverse_resolution), row = FloorToInt((y - oy) * inverse_resolution);
    if (!keep(col, row)) continue;
    scan.cells[n] = Eigen::Vector2i(col, row);
    scan.offsets[n] = (row + pad) * stride + col + pad;
    ++n;
  }
  scan.cells.resize(n);
  scan.offsets.resize(n);
  constexpr int kMax = std::numeric_limits<int>::max(), kMin = std::numeric_limits<int>::min();
  const DiscreteScan::Box empty{kMax, kMin, kMax, kMin};
  DiscreteScan::Box all = empty;
  scan.chunks.reserve((n + DiscreteScan::kChunk - 1) / DiscreteScan::kChunk);
  for (size_t begin = 0; begin < n; begin += DiscreteScan::kChunk) {
    DiscreteScan::Box box = empty;
    for (size_t i = begin; i < std::min(n, begin + DiscreteScan::kChunk); ++i) Extend(&box, scan.cells[i]);
    scan.chunks.push_back(box);
    all = {std::min(all.min_col, box.min_col), std::max(all.max_col, box.max_col), std::min(all.min_row, box.min_row),
           std::max(all.max_row, box.max_row)};
  }
  scan.bounds = all;
  return scan;
}
}  // namespace

DiscreteScan Discretize(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                        const Eigen::Vector2d& origin, double resolution, int cols, int pad) {
  return DiscretizeKeeping(points, pose, origin, resolution, cols, pad, [](int, int) { return true; });
}

DiscreteScan DiscretizeForWindow(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                                 const Eigen::Vector2d& origin, double resolution, int cols, int rows, int pad,
                                 int window) {
  // Raster element (row + pad, col + pad) is inside at some shift within ±window: padding and
  // window both widen the range of cells kept.
  const int reach = pad + window;
  return DiscretizeKeeping(points, pose, origin, resolution, cols, pad, [=](int col, int row) {
    return col >= -reach && row >= -reach && col < cols + reach && row < rows + reach;
  });
}

cv::Mat QuantizeUpward(const cv::Mat& values, double max_value, double* unit) {
  *unit = std::max(max_value, 1e-12) / 255.0 * (1.0 + 1e-6);  // so that max_value / unit < 255
  // round(v / unit + 0.501) ≥ v / unit + 0.001: above v even after convertTo's float arithmetic
  // (relative error ~1e-7, at most ~3e-5 of a step here); saturated at 255, which stands for ≥ max.
  cv::Mat quantized;
  values.convertTo(quantized, CV_8U, 1.0 / *unit, 0.501);
  return quantized;
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
