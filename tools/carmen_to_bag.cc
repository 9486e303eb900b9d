// carmen_to_bag: converts a CARMEN laser log (.clf/.log, plain or .bz2) into a rosbag that the nodes can play:
// /scan (sensor_msgs/LaserScan, frame "laser"), /odom (nav_msgs/Odometry odom -> base_link, one per
// scan), /tf (odom -> base_link at each scan's own stamp) and /tf_static (base_link -> laser, latched).
// Header stamps are the log's original (ipc) ones; the Intel log is not in time order, so messages
// are written in FILE order with record times that never go back (docs/data_tools.md).
//
//   carmen_to_bag INPUT(.clf|.clf.bz2|.log) OUTPUT.bag [--max-scans N] [--lz4] [--strict]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping_ros/scan_bag_writer.h"

namespace lifelong_mapping {
namespace {

constexpr char kUsage[] =
    "usage: carmen_to_bag INPUT(.clf|.clf.bz2|.log) OUTPUT.bag [--max-scans N] [--lz4] [--strict]\n"
    "  Writes /scan, /odom, /tf (odom->base_link per scan) and /tf_static (base_link->laser, latched)\n"
    "  with the log's original stamps. --max-scans N stops after N scans; --lz4 compresses the bag;\n"
    "  --strict fails on the first malformed line instead of skipping it.\n";

int Main(int argc, char** argv) {
  ros_conversions::ConverterArgs options;
  if (!ros_conversions::ParseConverterArgs(argc, argv, "carmen_to_bag", kUsage, true, &options)) {
    std::fputs(kUsage, stderr);
    return 1;
  }
  io::CarmenLog data;
  try {
    std::fprintf(stderr, "reading %s ...\n", options.input.c_str());
    io::CarmenReadOptions read_options;
    read_options.strict = options.strict;
    read_options.max_scans = options.max_scans;
    data = io::ReadCarmenLog(options.input, read_options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carmen_to_bag: %s\n", e.what());
    return 2;
  }
  for (size_t i = 0; i < data.warnings.size() && i < 10; ++i) {
    std::fprintf(stderr, "warning: %s\n", data.warnings[i].c_str());
  }
  if (data.warnings.size() > 10) {  // the reader keeps the first 100 warnings; skipped_lines counts them all
    std::fprintf(stderr, "... and %s%zu more warnings; %zu malformed lines in all\n", data.warnings.size() >= 100 ? "at least " : "",
                 data.warnings.size() - 10, data.skipped_lines);
  }
  return ros_conversions::WriteScanBagAndReport(data.scans, options, "carmen_to_bag", "FLASER/ROBOTLASER1 scans",
                                                std::to_string(data.skipped_lines) + " malformed lines skipped, " + std::to_string(data.odometry.size()) + " ODOM lines in the log");
}

}  // namespace
}  // namespace lifelong_mapping

int main(int argc, char** argv) { return lifelong_mapping::Main(argc, argv); }
