// A log-odds occupancy grid (Moravec & Elfes; Thrun et al., Probabilistic Robotics Sec. 9.2) with
// ray-cast scan insertion: free cells along each beam, an occupied cell at each return, no-return
// beams cleared up to a limit. It renders to the three-state form of seed 000 Eq. 1
// (free / occupied / unknown) and to map_server's PGM + YAML.
#ifndef LIFELONG_MAPPING_GRID_OCCUPANCY_GRID_H_
#define LIFELONG_MAPPING_GRID_OCCUPANCY_GRID_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/grid/ray_caster.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace grid {

enum class CellState : int8_t { kUnknown = -1, kFree = 0, kOccupied = 100 };

// The finest grid the nodes and tools render, in m per cell: below it a building's grid outgrows memory.
constexpr double kMinResolution = 0.005;


class OccupancyGrid {
 public:
  // Cell (col, row) covers [origin + col·res, origin + (col+1)·res) × the same in y.
  OccupancyGrid(const Eigen::Vector2d& origin, double resolution, int width, int height);
  // A grid covering [lo, hi] plus margin.
  static OccupancyGrid Covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double resolution, double margin);

  // Ray-casts one scan taken with the robot at `robot_pose` (scan.sensor_pose applied). O(beams · range/res).
  void InsertScan(const geometry::Pose2& robot_pose, const sensor::LaserScan& scan, const RayCastOptions& options);

  CellState State(int col, int row, const RayCastOptions& options) const;
  // map_server convention: 0 occupied, 254 free, 205 unknown; row 0 is the TOP (max y) of the map.
  cv::Mat ToImage(const RayCastOptions& options) const;
  // nav_msgs/OccupancyGrid data: row-major from the origin, -1 unknown, 0 free, 100 occupied.
  std::vector<int8_t> ToOccupancyData(const RayCastOptions& options) const;
  size_t CountCells(CellState state, const RayCastOptions& options) const;

  const Eigen::Vector2d& origin() const { return origin_; }
  double resolution() const { return resolution_; }
  int width() const { return log_odds_.cols; }
  int height() const { return log_odds_.rows; }
  const cv::Mat& log_odds() const { return log_odds_; }

 private:
  Eigen::Vector2d origin_;
  double resolution_;
  cv::Mat log_odds_;  // CV_32F, row = y index from the origin
};

// Writes PREFIX.pgm + PREFIX.yaml (map_server format) and PREFIX.png; returns the files written.
// Throws std::runtime_error naming the file when it cannot be written.
std::vector<std::string> WriteMapFiles(const std::string& prefix, const OccupancyGrid& grid, const RayCastOptions& options);
// The same for any map_server image (0 occupied, 254 free, 205 unknown, row 0 at the top) whose
// bottom-left cell starts at `origin`.
std::vector<std::string> WriteMapFiles(const std::string& prefix, const cv::Mat& image, const Eigen::Vector2d& origin,
                                       double resolution);

// Writes the map image scaled down (area averaging) so that its longer side is at most `max_side`
// pixels: large maps (MIT Killian: 9,500 px) stay viewable. Throws like WriteMapFiles.
void WriteMapPreview(const std::string& png_path, const OccupancyGrid& grid, const RayCastOptions& options, int max_side);

// Builds a grid from scans at given robot poses (bounds from the poses ± max_range).
OccupancyGrid BuildGrid(const std::vector<std::pair<geometry::Pose2, const sensor::LaserScan*>>& scans,
                        double resolution, const RayCastOptions& options);

}  // namespace grid
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_GRID_OCCUPANCY_GRID_H_
