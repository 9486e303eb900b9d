#include "lifelong_mapping/sensor/laser_scan.h"

#include <cmath>

namespace lifelong_mapping {
namespace sensor {

std::vector<Eigen::Vector2d> ScanToPoints(const LaserScan& scan, double max_range) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.ranges.size());
  const double limit = std::min<double>(max_range, scan.range_max);
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r <= scan.range_min || r >= limit) continue;
    const double a = scan.angle_min + scan.angle_increment * static_cast<double>(i);
    points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return points;
}

std::vector<Eigen::Vector2d> ScanToRobotFramePoints(const LaserScan& scan, double max_range) {
  std::vector<Eigen::Vector2d> points;
  geometry::AppendTransformed(scan.sensor_pose, ScanToPoints(scan, max_range), &points);
  return points;
}

std::string ValidateScan(const LaserScan& scan) {
  if (scan.ranges.empty()) return "empty scan";
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) || scan.angle_increment == 0.0f) {
    return "invalid angles";
  }
  if (!std::isfinite(scan.range_max) || scan.range_max <= 0.0f) return "invalid range_max";
  const auto finite_pose = [](const geometry::Pose2& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta);
  };
  // One NaN pose would carry into every later prediction and keyframe: the run never recovers.
  if (!finite_pose(scan.sensor_pose)) return "laser pose in the robot frame not finite";
  if (scan.has_odometry && !finite_pose(scan.odometry)) return "odometry pose not finite";
  size_t finite = 0;
  for (float r : scan.ranges) finite += std::isfinite(r) && r > scan.range_min && r < scan.range_max;
  if (finite == 0) return "no valid range in scan";
  return "";
}

}  // namespace sensor
}  // namespace lifelong_mapping
