// A scan's points, rotated and moved by a pose, on the cells of a raster, and the mean raster
// value over them with the scan shifted by whole cells: how the correlative matcher (Olson 2009)
// and branch and bound (Hess et al. 2016, Algorithm 3) score every shift of a search window. Each
// point's cell is kept twice, as a cell and as an offset into the raster, so that a shift that
// keeps the scan inside is one add per point, without a bounds test.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_DISCRETE_SCAN_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_DISCRETE_SCAN_H_

#include <Eigen/Core>
#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace scan_matching {

struct DiscreteScan {
  std::vector<Eigen::Vector2i> cells;  // one per point, in the points' order
  std::vector<int> offsets;            // (row + pad) · (cols + 2 pad) + col + pad: into the raster scored
  int pad = 0;
  int min_col = 0, max_col = -1, min_row = 0, max_row = -1;  // bounding box of the cells
};

// The cells of a raster whose cell (0, 0) has its corner at `origin`, of `cols` columns plus
// `pad` cells of padding on each side (cell (c, r) is raster element (r + pad, c + pad)), that
// the points moved by `pose` fall in. O(points).
DiscreteScan Discretize(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                        const Eigen::Vector2d& origin, double resolution, int cols, int pad);

// Mean over the scan's points of the CV_32F `raster` (laid out as Discretize was told)
// at their cells shifted by (dx, dy); 0 outside the raster. O(points). Inline: the matchers'
// innermost loop.
// Whether every point of the scan, shifted by (dx, dy), falls inside the (continuous) raster: the
// case the offsets serve, without a bounds test per point.
inline bool FitsInside(const cv::Mat& raster, const DiscreteScan& scan, int dx, int dy) {
  const int pad = scan.pad;
  return raster.isContinuous() && scan.min_col + dx + pad >= 0 && scan.min_row + dy + pad >= 0 &&
         scan.max_col + dx + pad < raster.cols && scan.max_row + dy + pad < raster.rows;
}

inline double ScoreShifted(const cv::Mat& raster, const DiscreteScan& scan, int dx, int dy) {
  if (scan.cells.empty()) return 0.0;
  const int pad = scan.pad;
  double sum = 0.0;  // summed in the points' order either way: the same score bit for bit
  if (FitsInside(raster, scan, dx, dy)) {
    const float* values = raster.ptr<float>(0);
    const int shift = dy * raster.cols + dx;
    for (int offset : scan.offsets) sum += values[offset + shift];
  } else {
    for (const auto& cell : scan.cells) {
      const int c = cell.x() + dx + pad, r = cell.y() + dy + pad;
      if (c >= 0 && r >= 0 && c < raster.cols && r < raster.rows) sum += raster.at<float>(r, c);
    }
  }
  return sum / static_cast<double>(scan.cells.size());
}

// ScoreShifted for a caller that only needs scores above `floor` (branch and bound's cut): the
// same sum in the same order, but given up as soon as the points left could not lift the mean
// above `floor` even at `max_value` each (no raster value is larger); then a value below `floor`
// is returned. O(points), fewer for the scores given up.
inline double ScoreShiftedAbove(const cv::Mat& raster, const DiscreteScan& scan, int dx, int dy, double floor,
                                double max_value) {
  if (scan.cells.empty() || !FitsInside(raster, scan, dx, dy)) return ScoreShifted(raster, scan, dx, dy);
  const float* values = raster.ptr<float>(0);
  const int shift = dy * raster.cols + dx;
  const size_t n = scan.offsets.size();
  // The sum must exceed this; a margin far above the sum's rounding keeps the test conservative.
  const double need = floor * static_cast<double>(n) - 1e-6;
  constexpr size_t kChunk = 32;  // points between two tests
  double sum = 0.0;
  for (size_t i = 0; i < n;) {
    for (const size_t end = std::min(n, i + kChunk); i < end; ++i) sum += values[scan.offsets[i] + shift];
    if (i < n && sum + static_cast<double>(n - i) * max_value < need) return floor - 1.0;
  }
  return sum / static_cast<double>(n);
}

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_DISCRETE_SCAN_H_
