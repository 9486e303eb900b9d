#include "lifelong_mapping/io/coreslam_log.h"

#include <cmath>
#include <fstream>
#include <limits>

#include "lifelong_mapping/io/parse_error.h"

namespace lifelong_mapping {
namespace io {

namespace {
constexpr size_t kFirstRange = 24;
constexpr size_t kRanges = 682;
constexpr double kFieldOfView = 240.0 * M_PI / 180.0;
}  // namespace

std::vector<sensor::LaserScan> ReadCoreSlamLog(const std::string& path, const CoreSlamRobot& robot) {
  RequireNotDirectory(path);
  std::ifstream in(path);
  if (!in) throw ParseError(path, 0, "cannot open the file");
  std::vector<sensor::LaserScan> scans;
  std::string line;
  size_t line_number = 0;
  bool first = true;
  double last_left = 0.0, last_right = 0.0;
  geometry::Pose2 odometry;
  while (std::getline(in, line)) {
    ++line_number;
    const std::vector<std::string_view> fields = SplitFields(line);
    if (fields.empty()) continue;
    // kFirstRange + kRanges fields, and the logs' trailing one (ignored, as BreezySLAM's reader
    // does); more is two records run together, fewer a cut one.
    if (fields.size() < kFirstRange + kRanges || fields.size() > kFirstRange + kRanges + 1) {
      throw ParseError(path, line_number,
                       "expected " + std::to_string(kFirstRange + kRanges) + " fields (or one more), got " +
                           std::to_string(fields.size()));
    }
    sensor::LaserScan scan;
    scan.stamp = ParseDouble(fields[0], path, line_number, "timestamp") * 1e-6;
    const double left = ParseDouble(fields[2], path, line_number, "left encoder") * robot.radians_per_tick;
    const double right = ParseDouble(fields[3], path, line_number, "right encoder") * robot.radians_per_tick;
    if (!first) {
      // Differential drive: arc length and turn from the wheel rotations since the last scan,
      // applied at the mid-turn heading.
      const double dl = (left - last_left) * robot.wheel_radius, dr = (right - last_right) * robot.wheel_radius;
      const double ds = 0.5 * (dl + dr), dtheta = 0.5 * (dr - dl) / robot.half_axle;
      odometry = geometry::Compose(odometry, geometry::Pose2(ds * std::cos(0.5 * dtheta), ds * std::sin(0.5 * dtheta), dtheta));
    }
    first = false;
    last_left = left;
    last_right = right;
    scan.angle_min = static_cast<float>(-kFieldOfView / 2);
    scan.angle_increment = static_cast<float>(kFieldOfView / (kRanges - 1));
    scan.range_min = 0.02f;
    scan.range_max = static_cast<float>(robot.max_range);
    scan.ranges.reserve(kRanges);
    for (size_t i = 0; i < kRanges; ++i) {
      const double mm = ParseDouble(fields[kFirstRange + i], path, line_number, "range");
      scan.ranges.push_back(mm <= 0.0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(mm * 1e-3));
    }
    scan.sensor_pose = geometry::Pose2(robot.laser_offset, 0.0, 0.0);
    scan.has_odometry = true;
    scan.odometry = odometry;
    scans.push_back(std::move(scan));
  }
  return scans;
}

}  // namespace io
}  // namespace lifelong_mapping
