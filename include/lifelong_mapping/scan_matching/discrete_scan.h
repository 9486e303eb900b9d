// A scan's points, rotated and moved by a pose, on the cells of a raster, and the mean raster
// value over them with the scan shifted by whole cells: how the correlative matcher (Olson 2009)
// and branch and bound (Hess et al. 2016, Algorithm 3) score every shift of a search window. Each
// point's cell is kept twice, as a cell and as an offset into the raster, and each chunk of 32
// points has its bounding box: a chunk that a shift keeps inside the raster is one add per point,
// without a bounds test, one it takes outside is skipped, and only those across the border are
// tested point by point.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_DISCRETE_SCAN_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_DISCRETE_SCAN_H_

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace scan_matching {

struct DiscreteScan {
  static constexpr size_t kChunk = 32;  // points per chunk: a bounding box each, and between two give-up tests
  struct Box {
    int min_col = 0, max_col = -1, min_row = 0, max_row = -1;
  };
  std::vector<Eigen::Vector2i> cells;  // one per point, in the points' order
  std::vector<int> offsets;            // (row + pad) · (cols + 2 pad) + col + pad: into the raster scored
  int pad = 0;
  size_t count = 0;  // points the score is the mean over: cells.size(), more when some were dropped
  std::vector<Box> chunks;  // bounding box of cells [kChunk · k, kChunk · (k + 1))
  Box bounds;               // bounding box of all cells
};

// The cells of a raster whose cell (0, 0) has its corner at `origin`, of `cols` columns plus
// `pad` cells of padding on each side (cell (c, r) is raster element (r + pad, c + pad)), that
// the points moved by `pose` fall in. O(points).
DiscreteScan Discretize(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                        const Eigen::Vector2d& origin, double resolution, int cols, int pad);

// The same for the scores of one search window, shifts within ±`window` cells on a raster of
// `rows` × `cols` cells (plus the padding): without the points that fall outside it at every such
// shift, which add 0 to each score, and stay counted in its mean (`count`). Of a scan that reaches
// past the field, fewer chunks then lie across the raster's border (tested point by point), and the
// early give-up of ScoreShiftedAbove, which counts only the points kept, comes sooner.
DiscreteScan DiscretizeForWindow(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                                 const Eigen::Vector2d& origin, double resolution, int cols, int rows, int pad,
                                 int window);

// Whether every cell of `box`, shifted by (dx, dy), lies inside the (continuous) raster: the case
// the offsets serve, without a bounds test per point.
inline bool FitsInside(const cv::Mat& raster, const DiscreteScan::Box& box, int pad, int dx, int dy) {
  return raster.isContinuous() && box.min_col + dx + pad >= 0 && box.min_row + dy + pad >= 0 &&
         box.max_col + dx + pad < raster.cols && box.max_row + dy + pad < raster.rows;
}
// Whether no cell of `box`, shifted by (dx, dy), lies inside the raster.
inline bool BoxOutside(const cv::Mat& raster, const DiscreteScan::Box& box, int pad, int dx, int dy) {
  return box.max_col + dx + pad < 0 || box.max_row + dy + pad < 0 || box.min_col + dx + pad >= raster.cols ||
         box.min_row + dy + pad >= raster.rows;
}

// The raster value (of element type T) at point i's cell shifted by (dx, dy), 0 outside the raster.
template <typename T>
inline T ValueOrZeroOf(const cv::Mat& raster, const DiscreteScan& scan, size_t i, int dx, int dy) {
  const unsigned c = static_cast<unsigned>(scan.cells[i].x() + dx + scan.pad);
  const unsigned r = static_cast<unsigned>(scan.cells[i].y() + dy + scan.pad);
  return c < static_cast<unsigned>(raster.cols) && r < static_cast<unsigned>(raster.rows) ? raster.at<T>(r, c) : T(0);
}

// Sum of the raster (element type T, summed in Sum) over the cells [begin, end) of chunk `box`,
// shifted by (dx, dy), added to `sum` in the points' order; 0 for a cell outside. Inside the
// raster it is one add per point, across its border a bounds test each, and outside nothing
// (adding 0 would not change the sum).
template <typename T, typename Sum>
inline void AddChunkOf(const cv::Mat& raster, const DiscreteScan& scan, const DiscreteScan::Box& box, size_t begin,
                       size_t end, int dx, int dy, Sum* sum) {
  if (FitsInside(raster, box, scan.pad, dx, dy)) {
    const T* values = raster.ptr<T>(0);
    const int shift = dy * raster.cols + dx;
    Sum s = *sum;
    for (size_t i = begin; i < end; ++i) s += values[scan.offsets[i] + shift];
    *sum = s;
  } else if (!BoxOutside(raster, box, scan.pad, dx, dy)) {
    Sum s = *sum;
    for (size_t i = begin; i < end; ++i) s += ValueOrZeroOf<T>(raster, scan, i, dx, dy);
    *sum = s;
  }
}

// The CV_32F case, summed in double.
inline void AddChunk(const cv::Mat& raster, const DiscreteScan& scan, const DiscreteScan::Box& box, size_t begin,
                     size_t end, int dx, int dy, double* sum) {
  AddChunkOf<float, double>(raster, scan, box, begin, end, dx, dy, sum);
}

// Mean over the scan's points of the CV_32F `raster` (laid out as Discretize was told) at their
// cells shifted by (dx, dy); 0 outside the raster. O(points). Inline: the matchers' innermost
// loop.
inline double ScoreShifted(const cv::Mat& raster, const DiscreteScan& scan, int dx, int dy) {
  if (scan.cells.empty()) return 0.0;
  double sum = 0.0;  // summed in the points' order, chunk by chunk: the same score bit for bit
  const size_t n = scan.cells.size();
  for (size_t k = 0; k < scan.chunks.size(); ++k) {
    AddChunk(raster, scan, scan.chunks[k], k * DiscreteScan::kChunk, std::min(n, (k + 1) * DiscreteScan::kChunk), dx,
             dy, &sum);
  }
  return sum / static_cast<double>(scan.count);
}

// ScoreShifted for a caller that only needs scores above `floor` (branch and bound's cut): the
// same sum in the same order, but given up as soon as the points left could not lift the mean
// above `floor` even at `max_value` each (no raster value is larger, and it is ≥ 0); then a value
// below `floor` is returned. O(points), fewer for the scores given up.
inline double ScoreShiftedAbove(const cv::Mat& raster, const DiscreteScan& scan, int dx, int dy, double floor,
                                double max_value) {
  if (scan.cells.empty()) return 0.0;
  const size_t n = scan.cells.size();
  // The sum must exceed this; a margin far above the sum's rounding keeps the test conservative.
  const double need = floor * static_cast<double>(scan.count) - 1e-6;
  double sum = 0.0;
  for (size_t k = 0; k < scan.chunks.size(); ++k) {
    const size_t end = std::min(n, (k + 1) * DiscreteScan::kChunk);
    AddChunk(raster, scan, scan.chunks[k], k * DiscreteScan::kChunk, end, dx, dy, &sum);
    if (end < n && sum + static_cast<double>(n - end) * max_value < need) return floor - 1.0;
  }
  return sum / static_cast<double>(scan.count);
}

// A CV_32F raster of values in [0, max_value] as CV_8U multiples of *unit (a hair above
// max_value / 255), rounded up: k · unit ≥ the value it stands for, so a score of it bounds the
// exact score from above, by at most one unit. O(cells).
cv::Mat QuantizeUpward(const cv::Mat& values, double max_value, double* unit);

// ScoreShiftedAbove on a CV_8U raster of quantized values, raster value k standing for k · unit:
// the sum is exact (integers), and the mean is returned in the raster's units, k · unit averaged.
// The points left are bounded by 255 each. Branch and bound's coarse levels (an upper bound on
// the field's values, rounded up) are kept this way, in a quarter of the memory.
inline double ScoreShiftedAboveQuantized(const cv::Mat& raster, const DiscreteScan& scan, int dx, int dy,
                                         double floor, double unit) {
  if (scan.cells.empty()) return 0.0;
  const size_t n = scan.cells.size();
  const double need = floor * static_cast<double>(scan.count) / unit - 1e-6;  // in units
  int64_t sum = 0;
  for (size_t k = 0; k < scan.chunks.size(); ++k) {
    const size_t end = std::min(n, (k + 1) * DiscreteScan::kChunk);
    AddChunkOf<uint8_t, int64_t>(raster, scan, scan.chunks[k], k * DiscreteScan::kChunk, end, dx, dy, &sum);
    if (end < n && static_cast<double>(sum + static_cast<int64_t>(n - end) * 255) < need) return floor - 1.0;
  }
  return static_cast<double>(sum) * unit / static_cast<double>(scan.count);
}

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_DISCRETE_SCAN_H_
