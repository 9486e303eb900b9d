#include "lifelong_mapping/local_maps/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

Rasterized Rasterize(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                     const cv::Rect& bounds) {
  Rasterized out;
  const LocalMap& m = *placed.map;
  Eigen::Vector2d lo, hi;  // bounding box of the local map, then in global cells
  MapBounds(placed, &lo, &hi);
  const int c0 = static_cast<int>(std::floor((lo.x() - origin.x()) / resolution));
  const int r0 = static_cast<int>(std::floor((lo.y() - origin.y()) / resolution));
  const int c1 = static_cast<int>(std::ceil((hi.x() - origin.x()) / resolution));
  const int r1 = static_cast<int>(std::ceil((hi.y() - origin.y()) / resolution));
  out.roi = cv::Rect(c0, r0, c1 - c0, r1 - r0) & bounds;
  if (out.roi.empty()) return out;
  // Global cell (u, v) of the ROI → local cell: centre p = origin + ((u + roi.x + ½), (v + roi.y + ½)) · res,
  // q = anchor⁻¹ p, cell = (q − local origin) / local res − ½ (nearest neighbour rounds it).
  const geometry::Pose2 inverse = geometry::Inverse(placed.anchor_pose);
  const Eigen::Matrix2d rot = inverse.rotation();
  const double scale = resolution / m.resolution();
  const Eigen::Vector2d p0 = origin + Eigen::Vector2d((out.roi.x + 0.5) * resolution, (out.roi.y + 0.5) * resolution);
  const Eigen::Vector2d cell0 = (inverse * p0 - m.origin()) / m.resolution() - Eigen::Vector2d(0.5, 0.5);
  const cv::Mat affine = (cv::Mat_<double>(2, 3) << rot(0, 0) * scale, rot(0, 1) * scale, cell0.x(),  //
                          rot(1, 0) * scale, rot(1, 1) * scale, cell0.y());
  cv::Mat units;
  m.cells().convertTo(units, CV_16S);
  cv::warpAffine(units, out.units, affine, out.roi.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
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
  for (const PlacedLocalMap& placed : maps) Accumulate(Rasterize(placed, origin, resolution, bounds), +1, &out);
  return out;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
