#include "lifelong_mapping/local_maps/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <opencv2/imgproc.hpp>

namespace lifelong_mapping {
namespace local_maps {

namespace {

// The map-frame corners of a local map at its anchor pose.
std::vector<Eigen::Vector2d> Corners(const PlacedLocalMap& placed) {
  const LocalMap& m = *placed.map;
  const double w = m.width() * m.resolution(), h = m.height() * m.resolution();
  std::vector<Eigen::Vector2d> corners;
  for (const Eigen::Vector2d& local : {m.origin(), Eigen::Vector2d(m.origin() + Eigen::Vector2d(w, 0)),
                                       Eigen::Vector2d(m.origin() + Eigen::Vector2d(0, h)),
                                       Eigen::Vector2d(m.origin() + Eigen::Vector2d(w, h))}) {
    corners.push_back(placed.anchor_pose * local);
  }
  return corners;
}

}  // namespace

void MapBounds(const PlacedLocalMap& placed, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  *hi = -*lo;
  for (const auto& corner : Corners(placed)) {
    *lo = lo->cwiseMin(corner);
    *hi = hi->cwiseMax(corner);
  }
}

void MapsBounds(const std::vector<PlacedLocalMap>& maps, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  *lo = Eigen::Vector2d(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  *hi = -*lo;
  for (const PlacedLocalMap& placed : maps) {
    Eigen::Vector2d map_lo, map_hi;
    MapBounds(placed, &map_lo, &map_hi);
    *lo = lo->cwiseMin(map_lo);
    *hi = hi->cwiseMax(map_hi);
  }
}

Eigen::Vector2d LatticeFloor(const Eigen::Vector2d& point, double resolution) {
  return (point / resolution).array().floor().matrix() * resolution;
}

namespace {

// {c : lo ≤ x0 + c·d ≤ hi} as [*from, *to] (empty when *from > *to), in exact integer arithmetic.
int64_t FloorDiv(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }
int64_t CeilDiv(int64_t a, int64_t b) { return -FloorDiv(-a, b); }
void SolveSpan(int64_t x0, int64_t d, int64_t lo, int64_t hi, int64_t* from, int64_t* to) {
  if (d == 0) {
    if (x0 < lo || x0 > hi) *from = *to + 1;
    return;
  }
  if (d > 0) {
    *from = std::max(*from, CeilDiv(lo - x0, d));
    *to = std::min(*to, FloorDiv(hi - x0, d));
  } else {
    *from = std::max(*from, CeilDiv(hi - x0, d));
    *to = std::min(*to, FloorDiv(lo - x0, d));
  }
}

// Visits the global cells inside `bounds` whose nearest-neighbour sample falls inside the local
// map: begin_row(row) once per row, then visit(col, units) for each such cell. The inverse affine
// map runs in 16.16 fixed point and each row's span of columns inside the rotated map is solved
// exactly, so only the ~W·H cells the map covers are touched, with no test per cell, in one pass.
constexpr int kFractionBits = 16;
template <typename BeginRow, typename Visit>
cv::Rect ForEachCoveredCell(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                            const cv::Rect& bounds, BeginRow begin_row, Visit visit) {
  const LocalMap& m = *placed.map;
  Eigen::Vector2d lo, hi;  // bounding box of the local map, then in global cells
  MapBounds(placed, &lo, &hi);
  const int c0 = static_cast<int>(std::floor((lo.x() - origin.x()) / resolution));
  const int r0 = static_cast<int>(std::floor((lo.y() - origin.y()) / resolution));
  const int c1 = static_cast<int>(std::ceil((hi.x() - origin.x()) / resolution));
  const int r1 = static_cast<int>(std::ceil((hi.y() - origin.y()) / resolution));
  const cv::Rect roi = cv::Rect(c0, r0, c1 - c0, r1 - r0) & bounds;
  if (roi.empty()) return roi;
  // Global cell (c, r) → continuous local cell: centre p = origin + (c + ½, r + ½) · res,
  // q = anchor⁻¹ p, l = (q − local origin) / local res; the nearest cell is floor(l).
  const geometry::Pose2 inverse = geometry::Inverse(placed.anchor_pose);
  const Eigen::Matrix2d a = inverse.rotation() * (resolution / m.resolution());
  const Eigen::Vector2d b =
      (inverse * (origin + Eigen::Vector2d(0.5 * resolution, 0.5 * resolution)) - m.origin()) / m.resolution();
  const double scale = static_cast<double>(int64_t{1} << kFractionBits);
  const int64_t dx = std::llround(a(0, 0) * scale), dy = std::llround(a(1, 0) * scale);
  const int64_t max_x = (static_cast<int64_t>(m.width()) << kFractionBits) - 1;
  const int64_t max_y = (static_cast<int64_t>(m.height()) << kFractionBits) - 1;
  const uint8_t* cells = m.cells().data;
  const size_t step = m.cells().step;
  for (int r = roi.y; r < roi.y + roi.height; ++r) {
    const int64_t x0 = std::llround((a(0, 1) * r + b.x()) * scale), y0 = std::llround((a(1, 1) * r + b.y()) * scale);
    int64_t from = roi.x, to = roi.x + roi.width - 1;
    SolveSpan(x0, dx, 0, max_x, &from, &to);
    SolveSpan(y0, dy, 0, max_y, &from, &to);
    if (from > to) continue;
    begin_row(r);
    int64_t lx = x0 + from * dx, ly = y0 + from * dy;
    for (int64_t c = from; c <= to; ++c, lx += dx, ly += dy) {
      visit(static_cast<int>(c), static_cast<int8_t>(cells[(ly >> kFractionBits) * step + (lx >> kFractionBits)]));
    }
  }
  return roi;
}

}  // namespace

Rasterized Rasterize(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                     const cv::Rect& bounds) {
  Rasterized out;
  const auto [lo, hi] = [&] {
    Eigen::Vector2d l, u;
    MapBounds(placed, &l, &u);
    return std::make_pair(l, u);
  }();
  const int c0 = static_cast<int>(std::floor((lo.x() - origin.x()) / resolution));
  const int r0 = static_cast<int>(std::floor((lo.y() - origin.y()) / resolution));
  const int c1 = static_cast<int>(std::ceil((hi.x() - origin.x()) / resolution));
  const int r1 = static_cast<int>(std::ceil((hi.y() - origin.y()) / resolution));
  out.roi = cv::Rect(c0, r0, c1 - c0, r1 - r0) & bounds;
  if (out.roi.empty()) return out;
  out.units = cv::Mat(out.roi.size(), CV_16S, cv::Scalar(0));
  const cv::Point corner = out.roi.tl();
  int16_t* row = nullptr;
  ForEachCoveredCell(
      placed, origin, resolution, bounds, [&](int r) { row = out.units.ptr<int16_t>(r - corner.y) - corner.x; },
      [&](int c, int8_t units) { row[c] = units; });
  return out;
}

void Accumulate(const Rasterized& raster, int sign, RenderedGrid* grid) {
  if (raster.roi.empty()) return;
  cv::Mat sum = grid->log_odds(raster.roi), count = grid->count(raster.roi);
  const cv::Mat contributes = raster.units != 0;
  if (sign > 0) {
    cv::add(sum, raster.units, sum, cv::noArray(), CV_32S);
    cv::add(count, cv::Scalar(1), count, contributes);
  } else {
    cv::subtract(sum, raster.units, sum, cv::noArray(), CV_32S);
    cv::subtract(count, cv::Scalar(1), count, contributes);
  }
}

namespace {
// The least sum (units) read as occupied and the greatest read as free, with the same float
// comparison as LocalMap::State so that one aligned map renders exactly as it reads.
int32_t OccupiedFrom(float threshold) {
  int32_t u = static_cast<int32_t>(std::floor(threshold / LocalMap::kLogOddsPerUnit)) - 1;
  while (!(static_cast<float>(u) * LocalMap::kLogOddsPerUnit > threshold)) ++u;
  return u;
}
int32_t FreeUpTo(float threshold) {
  int32_t u = static_cast<int32_t>(std::ceil(threshold / LocalMap::kLogOddsPerUnit)) + 1;
  while (!(static_cast<float>(u) * LocalMap::kLogOddsPerUnit < threshold)) --u;
  return u;
}
}  // namespace

grid::CellState RenderedGrid::State(int col, int row) const {
  const int32_t v = log_odds.at<int32_t>(row, col);
  if (v >= OccupiedFrom(occupied_threshold)) return grid::CellState::kOccupied;
  if (v <= FreeUpTo(free_threshold)) return grid::CellState::kFree;
  return grid::CellState::kUnknown;
}

cv::Mat RenderedGrid::OccupiedMask() const { return log_odds >= OccupiedFrom(occupied_threshold); }
cv::Mat RenderedGrid::FreeMask() const { return log_odds <= FreeUpTo(free_threshold); }

size_t RenderedGrid::CountCells(grid::CellState state) const {
  const size_t occupied = static_cast<size_t>(cv::countNonZero(OccupiedMask()));
  const size_t free = static_cast<size_t>(cv::countNonZero(FreeMask()));
  if (state == grid::CellState::kOccupied) return occupied;
  if (state == grid::CellState::kFree) return free;
  return log_odds.total() - occupied - free;
}

std::vector<int8_t> RenderedGrid::ToOccupancyData() const {
  cv::Mat data(log_odds.size(), CV_8S, cv::Scalar(-1));
  data.setTo(cv::Scalar(0), FreeMask());
  data.setTo(cv::Scalar(100), OccupiedMask());
  return std::vector<int8_t>(data.begin<int8_t>(), data.end<int8_t>());
}

cv::Mat RenderedGrid::ToImage() const {
  cv::Mat image(log_odds.size(), CV_8U, cv::Scalar(205));
  image.setTo(cv::Scalar(254), FreeMask());
  image.setTo(cv::Scalar(0), OccupiedMask());
  cv::flip(image, image, 0);
  return image;
}

RenderedGrid Render(const std::vector<PlacedLocalMap>& maps, double resolution) {
  if (maps.empty()) return RenderInto(maps, Eigen::Vector2d::Zero(), resolution, cv::Size(0, 0));
  Eigen::Vector2d lo, hi;
  MapsBounds(maps, &lo, &hi);
  lo = LatticeFloor(lo, resolution);
  const cv::Size size(static_cast<int>(std::ceil((hi.x() - lo.x()) / resolution)),
                      static_cast<int>(std::ceil((hi.y() - lo.y()) / resolution)));
  return RenderInto(maps, lo, resolution, size);
}

RenderedGrid RenderInto(const std::vector<PlacedLocalMap>& maps, const Eigen::Vector2d& origin, double resolution,
                        const cv::Size& size) {
  RenderedGrid out;
  out.origin = origin;
  out.resolution = resolution;
  out.log_odds = cv::Mat(size, CV_32S, cv::Scalar(0));
  out.count = cv::Mat(size, CV_16U, cv::Scalar(0));
  if (!maps.empty()) {
    out.occupied_threshold = maps.front().map->options().ray.occupied_threshold;
    out.free_threshold = maps.front().map->options().ray.free_threshold;
  }
  const cv::Rect bounds(0, 0, size.width, size.height);
  // One pass per map straight into the sums and counts (no intermediate raster).
  for (const PlacedLocalMap& placed : maps) {
    int32_t* sum = nullptr;
    uint16_t* count = nullptr;
    ForEachCoveredCell(
        placed, origin, resolution, bounds,
        [&](int r) {
          sum = out.log_odds.ptr<int32_t>(r);
          count = out.count.ptr<uint16_t>(r);
        },
        [&](int c, int8_t units) {
          sum[c] += units;
          count[c] += units != 0;
        });
  }
  return out;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
