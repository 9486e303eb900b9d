// Reads MRPT rawlog files (.rawlog, gz-compressed or not, MRPT 1.x and 2.x serialization) into the
// core's sensor types, so that MRPT datasets can feed the same converters, runners and tests as the
// CARMEN logs. Both rawlog layouts are understood:
//  - "observations" format: a stream of CObservation objects (2D scans, CObservationOdometry, ...);
//    each scan gets the odometry interpolated at its stamp (held at the first/last reading outside
//    the odometry's time span);
//  - "sensory-frame" format: CActionCollection / CSensoryFrame pairs; the CActionRobotMovement2D
//    increments are integrated into an odometry pose (starting at the origin), which every scan of
//    the following sensory frame carries.
// Only CObservation2DRangeScan is turned into a scan; other observation types are counted in a
// warning. Every returned scan has has_odometry = true (the origin, with a warning, when the log has
// no odometry at all).
#ifndef LIFELONG_MAPPING_MRPT_RAWLOG_READER_H_
#define LIFELONG_MAPPING_MRPT_RAWLOG_READER_H_

#include <cstddef>
#include <string>
#include <vector>

#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace io {

struct RawlogData {
  std::vector<sensor::LaserScan> scans;            // in file order
  std::vector<sensor::OdometryReading> odometry;   // in file order: CObservationOdometry readings, or
                                                   // the integrated pose after each 2D action
  std::vector<std::string> warnings;               // things skipped or assumed, one line each
};

// Reads `path`; stops after `max_scans` scans when it is > 0. Invalid ranges (validRange false) are
// returned as range_max + 1 (beyond range_max, i.e. "no return"). Scans are returned with a positive
// angle increment (right-to-left), reversed if the scanner was left-to-right. Throws
// std::runtime_error naming the file for a missing, unreadable, non-rawlog or corrupt file.
RawlogData ReadRawlog(const std::string& path, size_t max_scans = 0);

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_MRPT_RAWLOG_READER_H_
