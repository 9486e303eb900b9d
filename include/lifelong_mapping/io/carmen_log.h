// Reader of CARMEN laser logs (the Radish / Freiburg SLAM-benchmark .clf files), plain or
// bzip2-compressed (decompressed in-process while streaming), into the core's sensor types. It
// understands FLASER, ROBOTLASER1 and ODOM and keeps records in file order: the benchmark's
// relations refer to scans by their ipc timestamp, and some logs (Intel) are not in time order.
#ifndef LIFELONG_MAPPING_IO_CARMEN_LOG_H_
#define LIFELONG_MAPPING_IO_CARMEN_LOG_H_

#include <cstddef>
#include <string>
#include <vector>

#include "lifelong_mapping/io/parse_error.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace io {

struct CarmenLog {
  std::vector<sensor::LaserScan> scans;            // FLASER and ROBOTLASER1, in file order
  std::vector<sensor::OdometryReading> odometry;   // ODOM, in file order
  size_t skipped_lines = 0;                        // malformed lines skipped (non-strict mode)
  std::vector<std::string> warnings;               // one per skipped line (capped), "file:line: why"
};

struct CarmenReadOptions {
  // Strict: throw ParseError on the first malformed line; else skip it with a warning naming it.
  bool strict = false;
  // Stop after this many scans; 0 reads them all.
  size_t max_scans = 0;
};

// Reads a whole log; `path` may be plain text or bzip2 (detected from the file's magic bytes).
// Throws ParseError if the file cannot be opened or decompressed (and, if strict, if a line is
// malformed).
CarmenLog ReadCarmenLog(const std::string& path, const CarmenReadOptions& options = {});

// Parses one line (FLASER, ROBOTLASER1 or ODOM) and appends its record to `log`. Returns false for
// any other line (PARAM, NEFF, SYNC, comments, blank lines, unknown messages). Throws ParseError
// naming file:line_number for a malformed known line (wrong field count, non-numeric or NaN field).
//
// FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname logger_timestamp:
//   stamp = ipc_timestamp; odometry = (odom_x, odom_y, odom_theta); sensor_pose = laser pose
//   (x, y, theta) in the odometry frame; the beams span pi from -pi/2 (pi/(n-1) apart when n is
//   odd, pi/n when even); range_max = 81.83 m (CARMEN's "no return").
// ROBOTLASER1 laser_type start_angle fov angular_resolution maximum_range accuracy remission_mode
//   n r1..rn k rem1..remk laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv
//   forward_safety_dist side_safety_dist turn_axis ipc_timestamp ipc_hostname logger_timestamp.
// ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp.
bool ParseCarmenLine(const std::string& line, const std::string& file, size_t line_number, CarmenLog* log);

// CARMEN's maximum range reading: FLASER beams at or beyond it had no return.
constexpr float kCarmenMaxRange = 81.83f;

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_IO_CARMEN_LOG_H_
