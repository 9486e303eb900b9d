// rawlog_to_bag: converts an MRPT rawlog (2D laser + odometry) into a rosbag that the nodes can play:
// /scan (sensor_msgs/LaserScan, frame "laser"), /odom (nav_msgs/Odometry odom -> base_link, one per
// scan), /tf (odom -> base_link at each scan's own stamp) and /tf_static (base_link -> laser, latched).
// Header stamps are the log's original ones; see docs/data_tools.md for the record-time rule.
//
//   rawlog_to_bag INPUT.rawlog OUTPUT.bag [--max-scans N] [--lz4]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "lifelong_mapping/mrpt/rawlog_reader.h"
#include "lifelong_mapping_ros/scan_bag_writer.h"

namespace lifelong_mapping {
namespace {

constexpr char kUsage[] =
    "usage: rawlog_to_bag INPUT.rawlog OUTPUT.bag [--max-scans N] [--lz4]\n"
    "  Writes /scan, /odom, /tf (odom->base_link per scan) and /tf_static (base_link->laser, latched)\n"
    "  with the log's original stamps. --max-scans N stops after N scans; --lz4 compresses the bag.\n";

int Main(int argc, char** argv) {
  ros_conversions::ConverterArgs options;
  if (!ros_conversions::ParseConverterArgs(argc, argv, "rawlog_to_bag", kUsage, false, &options)) {
    std::fputs(kUsage, stderr);
    return 1;
  }
  io::RawlogData data;
  try {
    std::fprintf(stderr, "reading %s ...\n", options.input.c_str());
    data = io::ReadRawlog(options.input, options.max_scans);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rawlog_to_bag: %s\n", e.what());
    return 2;
  }
  for (const std::string& w : data.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return ros_conversions::WriteScanBagAndReport(data.scans, options, "rawlog_to_bag", "2D laser scans",
                                                std::to_string(data.odometry.size()) + " odometry readings in the log");
}

}  // namespace
}  // namespace lifelong_mapping

int main(int argc, char** argv) { return lifelong_mapping::Main(argc, argv); }
