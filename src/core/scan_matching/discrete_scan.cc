#include "lifelong_mapping/scan_matching/discrete_scan.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lifelong_mapping {
namespace scan_matching {

DiscreteScan Discretize(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& pose,
                        const Eigen::Vector2d& origin, double resolution, int cols, int pad) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  DiscreteScan scan;
  scan.pad = pad;
  scan.cells.reserve(points.size());
  scan.offsets.reserve(points.size());
  scan.min_col = scan.min_row = std::numeric_limits<int>::max();
  scan.max_col = scan.max_row = std::numeric_limits<int>::min();
  for (const auto& p : points) {
    const double x = c * p.x() - s * p.y() + pose.x, y = s * p.x() + c * p.y() + pose.y;
    const Eigen::Vector2i cell(static_cast<int>(std::floor((x - origin.x()) / resolution)),
                               static_cast<int>(std::floor((y - origin.y()) / resolution)));
    scan.cells.push_back(cell);
    scan.offsets.push_back((cell.y() + pad) * (cols + 2 * pad) + cell.x() + pad);
    scan.min_col = std::min(scan.min_col, cell.x()), scan.max_col = std::max(scan.max_col, cell.x());
    scan.min_row = std::min(scan.min_row, cell.y()), scan.max_row = std::max(scan.max_row, cell.y());
  }
  return scan;
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
