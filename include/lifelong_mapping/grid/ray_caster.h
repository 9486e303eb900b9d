// Ray casting of a laser scan through a raster (the inference function I of seed 000 Eq. 2-4):
// every cell a beam crosses before its return is a miss, the cell of the return a hit; beams
// without a return clear up to a limit. Shared by the global occupancy grid and the local maps,
// which differ only in how they store a cell.
#ifndef LIFELONG_MAPPING_GRID_RAY_CASTER_H_
#define LIFELONG_MAPPING_GRID_RAY_CASTER_H_

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace grid {

struct RayCastOptions {
  double max_range = 20.0;        // m, returns beyond are treated as no return
  double no_return_free_range = 5.0;  // m cleared along beams without a return (0: none)
  float hit_log_odds = 0.85f;     // log-odds added at a return
  float miss_log_odds = -0.4f;    // log-odds added along a beam
  float min_log_odds = -4.0f;     // clamp
  float max_log_odds = 4.0f;
  float occupied_threshold = 0.5f;  // log-odds above: occupied (Eq. 1)
  float free_threshold = -0.5f;     // log-odds below: free
};

// Calls beam(start, end, is_hit) for each beam CastScan casts: the cells of the sensor and of the
// beam's end (its return, or the end of a no-return beam's cleared stretch) in a raster whose
// cell (0, 0) starts at `origin` (same frame as `robot_pose`). Ends may lie outside the raster.
template <typename Beam>
void ForEachBeam(const geometry::Pose2& robot_pose, const sensor::LaserScan& scan, const RayCastOptions& options,
                 const Eigen::Vector2d& origin, double resolution, Beam beam) {
  const geometry::Pose2 sensor = geometry::Compose(robot_pose, scan.sensor_pose);
  const cv::Point start(static_cast<int>(std::floor((sensor.x - origin.x()) / resolution)),
                        static_cast<int>(std::floor((sensor.y - origin.y()) / resolution)));
  const double limit = std::min<double>(options.max_range, scan.range_max);
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (std::isnan(r) || r <= scan.range_min) continue;
    const bool is_hit = std::isfinite(r) && r < limit;
    const double length = is_hit ? r : options.no_return_free_range;
    if (length <= 0.0) continue;
    const double a = sensor.theta + scan.angle_min + scan.angle_increment * static_cast<double>(i);
    const cv::Point end(static_cast<int>(std::floor((sensor.x + length * std::cos(a) - origin.x()) / resolution)),
                        static_cast<int>(std::floor((sensor.y + length * std::sin(a) - origin.y()) / resolution)));
    beam(start, end, is_hit);
  }
}

// Calls miss(col, row) for each cell a beam crosses before its end and hit(col, row) for the cell
// of each return, for a raster of `size` cells whose cell (0, 0) starts at `origin` (same frame as
// `robot_pose`). O(beams · range / resolution).
template <typename Miss, typename Hit>
void CastScan(const geometry::Pose2& robot_pose, const sensor::LaserScan& scan, const RayCastOptions& options,
              const Eigen::Vector2d& origin, double resolution, const cv::Size& size, Miss miss, Hit hit) {
  const cv::Rect bounds(0, 0, size.width, size.height);
  ForEachBeam(robot_pose, scan, options, origin, resolution, [&](const cv::Point& start, const cv::Point& end, bool is_hit) {
    cv::Point p0 = start, p1 = end;
    if (!cv::clipLine(bounds, p0, p1)) return;
    cv::LineIterator it(bounds, start, end, 8);
    for (int k = 0; k < it.count; ++k, ++it) {
      const cv::Point cell = it.pos();
      if (cell == end) break;
      miss(cell.x, cell.y);
    }
    if (is_hit && bounds.contains(end)) hit(end.x, end.y);
  });
}

// The rectangle of the raster's cells that CastScan can touch for this scan (every cell it
// visits lies on a segment from the sensor's cell to a beam's end): empty if none. O(beams).
inline cv::Rect CastBounds(const geometry::Pose2& robot_pose, const sensor::LaserScan& scan,
                           const RayCastOptions& options, const Eigen::Vector2d& origin, double resolution,
                           const cv::Size& size) {
  int c0 = 0, r0 = 0, c1 = -1, r1 = -1;  // inclusive; empty while c1 < c0
  ForEachBeam(robot_pose, scan, options, origin, resolution, [&](const cv::Point& start, const cv::Point& end, bool) {
    if (c1 < c0) c0 = c1 = start.x, r0 = r1 = start.y;
    c0 = std::min({c0, start.x, end.x}), c1 = std::max({c1, start.x, end.x});
    r0 = std::min({r0, start.y, end.y}), r1 = std::max({r1, start.y, end.y});
  });
  if (c1 < c0) return cv::Rect();
  return cv::Rect(c0, r0, c1 - c0 + 1, r1 - r0 + 1) & cv::Rect(0, 0, size.width, size.height);
}

}  // namespace grid
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_GRID_RAY_CASTER_H_
