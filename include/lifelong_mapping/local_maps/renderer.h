// The global grid G (seed 000 Eq. 5-6) rendered from any subset of local maps at their anchors'
// current poses, with the per-cell count s(x, y) of contributing local maps that pruning needs
// (Eq. 9). Each local map is resampled into the global raster by cv::warpAffine (nearest
// neighbour, inverse map) over its bounding box only: O(Σ bounding-box cells).
//
// Combination function c (Eq. 5), our choice: the sum of the local maps' log-odds, i.e. Bayes'
// rule for independent evidence, read as free / occupied / unknown with the thresholds of Eq. 1.
// A place seen from two local maps is as certain as if one grid had seen it from both poses, so
// the render equals a single grid built from the same scans wherever the maps are placed
// consistently; and the sum is linear, so one map's contribution can be subtracted exactly (the
// incremental renderer and pruning rely on that). A local map contributes to a cell (s(x, y))
// when its log-odds there are non-zero.
#ifndef LIFELONG_MAPPING_LOCAL_MAPS_RENDERER_H_
#define LIFELONG_MAPPING_LOCAL_MAPS_RENDERER_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/local_maps/local_map.h"

namespace lifelong_mapping {
namespace local_maps {

// A local map with the current pose of its anchor node in the global (map) frame.
struct PlacedLocalMap {
  const LocalMap* map = nullptr;
  geometry::Pose2 anchor_pose;
};

struct RenderedGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // corner of cell (0, 0), map frame
  double resolution = 0.05;
  cv::Mat log_odds;  // CV_32S: Σ of the local maps' log-odds, in LocalMap::kLogOddsPerUnit units
  cv::Mat count;     // CV_16U: s(x, y), the local maps with non-zero log-odds at the cell
  float occupied_threshold = 0.5f;  // Eq. 1 on the sum (log-odds)
  float free_threshold = -0.5f;
  // Eq. 1 / Eq. 6 state of cell (col, row) under the combination function above.
  grid::CellState State(int col, int row) const;
  // s(x, y).
  int Count(int col, int row) const { return count.at<uint16_t>(row, col); }
  size_t CountCells(grid::CellState state) const;
  // Masks (CV_8U, 255 where true) of the occupied and free cells.
  cv::Mat OccupiedMask() const;
  cv::Mat FreeMask() const;
  // nav_msgs/OccupancyGrid data: row-major from the origin, -1 unknown, 0 free, 100 occupied.
  std::vector<int8_t> ToOccupancyData() const;
  // map_server image: 0 occupied, 254 free, 205 unknown, row 0 at the top (grid::WriteMapFiles).
  cv::Mat ToImage() const;
  int width() const { return log_odds.cols; }
  int height() const { return log_odds.rows; }
};

// The map-frame axis-aligned bounding box of a placed local map.
void MapBounds(const PlacedLocalMap& placed, Eigen::Vector2d* lo, Eigen::Vector2d* hi);
// The union of those boxes over a set of maps.
void MapsBounds(const std::vector<PlacedLocalMap>& maps, Eigen::Vector2d* lo, Eigen::Vector2d* hi);

// The lattice point (a multiple of `resolution` in x and y) at or below `point`. Every render
// starts its raster on this lattice, so renders of any subsets, and the incremental renderer's,
// put a local map's cells into the same global cells and compare cell for cell.
Eigen::Vector2d LatticeFloor(const Eigen::Vector2d& point, double resolution);

// One local map resampled into a global raster: its bounding box there and its log-odds units
// inside it (CV_16S, 0 outside the map). O(bounding-box cells).
struct Rasterized {
  cv::Rect roi;
  cv::Mat units;
};
// Adds (sign +1) or subtracts (sign −1) a rasterized map to / from a grid's sums and counts.
void Accumulate(const Rasterized& raster, int sign, RenderedGrid* grid);
Rasterized Rasterize(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                     const cv::Rect& bounds);

// Renders `maps` (any subset) into a grid of `resolution` covering all of them. An empty subset
// gives an empty grid. The maps share their options; the thresholds are the first map's.
RenderedGrid Render(const std::vector<PlacedLocalMap>& maps, double resolution);

// Renders into the given raster (origin, size) instead of one fitted to the maps, so renders of
// different subsets can be compared cell by cell.
RenderedGrid RenderInto(const std::vector<PlacedLocalMap>& maps, const Eigen::Vector2d& origin, double resolution,
                        const cv::Size& size);

}  // namespace local_maps
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_LOCAL_MAPS_RENDERER_H_
