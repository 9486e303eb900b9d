#include "lifelong_mapping/local_maps/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace lifelong_mapping {
namespace local_maps {

namespace {

// The local map as 0 unknown, 1 free, 2 occupied (Eq. 1), by whole-matrix comparisons.
cv::Mat StateImage(const LocalMap& map) {
  const grid::RayCastOptions& ray = map.options().ray;
  const double occupied_units = ray.occupied_threshold / LocalMap::kLogOddsPerUnit;
  const double free_units = ray.free_threshold / LocalMap::kLogOddsPerUnit;
  cv::Mat states(map.height(), map.width(), CV_8U, cv::Scalar(0));
  states.setTo(cv::Scalar(2), map.cells() > occupied_units);
  states.setTo(cv::Scalar(1), map.cells() < free_units);
  return states;
}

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
  cv::warpAffine(StateImage(m), out.states, affine, out.roi.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

grid::CellState RenderedGrid::State(int col, int row) const {
  if (occupied.at<uint16_t>(row, col) > 0) return grid::CellState::kOccupied;
  if (free.at<uint16_t>(row, col) > 0) return grid::CellState::kFree;
  return grid::CellState::kUnknown;
}

size_t RenderedGrid::CountCells(grid::CellState state) const {
  if (state == grid::CellState::kOccupied) return static_cast<size_t>(cv::countNonZero(occupied));
  const cv::Mat is_free = (free > 0) & (occupied == 0);
  const size_t free_cells = static_cast<size_t>(cv::countNonZero(is_free));
  if (state == grid::CellState::kFree) return free_cells;
  return occupied.total() - free_cells - static_cast<size_t>(cv::countNonZero(occupied));
}

RenderedGrid Render(const std::vector<PlacedLocalMap>& maps, double resolution) {
  if (maps.empty()) return RenderInto(maps, Eigen::Vector2d::Zero(), resolution, cv::Size(0, 0));
  Eigen::Vector2d lo, hi;
  MapsBounds(maps, &lo, &hi);
  const cv::Size size(static_cast<int>(std::ceil((hi.x() - lo.x()) / resolution)),
                      static_cast<int>(std::ceil((hi.y() - lo.y()) / resolution)));
  return RenderInto(maps, lo, resolution, size);
}

RenderedGrid RenderInto(const std::vector<PlacedLocalMap>& maps, const Eigen::Vector2d& origin, double resolution,
                        const cv::Size& size) {
  RenderedGrid out;
  out.origin = origin;
  out.resolution = resolution;
  out.occupied = cv::Mat(size, CV_16U, cv::Scalar(0));
  out.free = cv::Mat(size, CV_16U, cv::Scalar(0));
  const cv::Rect bounds(0, 0, size.width, size.height);
  for (const PlacedLocalMap& placed : maps) {
    const Rasterized r = Rasterize(placed, origin, resolution, bounds);
    if (r.roi.empty()) continue;
    cv::Mat occupied_roi = out.occupied(r.roi), free_roi = out.free(r.roi);
    cv::add(occupied_roi, cv::Scalar(1), occupied_roi, r.states == 2);
    cv::add(free_roi, cv::Scalar(1), free_roi, r.states == 1);
  }
  return out;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
