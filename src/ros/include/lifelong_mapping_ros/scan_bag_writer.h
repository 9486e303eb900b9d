// Writing converted logs as bags the nodes can play: /scan (frame "laser"), /odom and /tf
// (odom -> base_link at each scan's own stamp), /tf_static (base_link -> laser, latched), in the
// given (file) order with the original stamps and record times that never go back
// (docs/data_tools.md). Shared by carmen_to_bag and rawlog_to_bag, with their argument parsing.
#ifndef LIFELONG_MAPPING_ROS_SCAN_BAG_WRITER_H_
#define LIFELONG_MAPPING_ROS_SCAN_BAG_WRITER_H_

#include <string>
#include <vector>

#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace ros_conversions {

struct ConverterArgs {
  std::string input;
  std::string output;
  size_t max_scans = 0;
  bool lz4 = false;
  bool strict = false;  // only where allow_strict
};

// "TOOL INPUT OUTPUT [--max-scans N] [--lz4] [--strict]"; prints `usage` and exits 0 for --help;
// returns false (after saying why) on a usage error.
bool ParseConverterArgs(int argc, char** argv, const char* tool, const char* usage, bool allow_strict,
                        ConverterArgs* options);

// Writes the valid scans (skipping, and counting in *skipped_scans, those sensor::ValidateScan
// refuses) and returns how many were written; progress and notes go to stderr. The bag is
// written as OUTPUT.part and renamed to OUTPUT once complete; with no valid scan nothing is left.
// Throws rosbag::BagException (or std::runtime_error) when the bag cannot be written.
int WriteScanBag(const std::vector<sensor::LaserScan>& scans, const ConverterArgs& options, const std::string& tool,
                 size_t* skipped_scans);

// The converters' common tail: refuses an empty log, writes the bag, prints a one-line summary
// ending with `log_note` (what the log held beyond the scans); returns the exit status (0, or 2
// when there was nothing to write or the bag could not be written).
int WriteScanBagAndReport(const std::vector<sensor::LaserScan>& scans, const ConverterArgs& options,
                          const std::string& tool, const std::string& what_scans, const std::string& log_note);

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_SCAN_BAG_WRITER_H_
