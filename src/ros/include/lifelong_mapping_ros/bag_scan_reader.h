// Reads the scans of a rosbag into the core's scan type without a ROS master: odometry from
// /odom (the message with the scan's own stamp, else interpolated between its neighbours in time)
// or, in a bag without /odom (one recorded from a robot that publishes odometry as TF only), from
// the odom → base_link transforms of /tf; the laser's mounting from /tf_static. This is how the offline runner and the benchmarks feed
// a bag through the same core the node runs.
#ifndef LIFELONG_MAPPING_ROS_BAG_SCAN_READER_H_
#define LIFELONG_MAPPING_ROS_BAG_SCAN_READER_H_

#include <string>
#include <vector>

#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace ros_conversions {

struct BagScanReaderOptions {
  std::string scan_topic = "/scan";
  std::string odom_topic = "/odom";
  std::string odom_frame = "odom";  // the parent of base_frame in /tf, when the bag has no odom_topic
  std::string base_frame = "base_link";
  double max_interpolation_gap = 0.5;  // s; a scan farther than this from any odometry is skipped
  size_t max_scans = 0;                // 0: all
};

// Scans in bag order, each with has_odometry set. Throws std::runtime_error if the bag cannot be
// opened or holds no scan topic. Problems with single messages are appended to `warnings`.
std::vector<sensor::LaserScan> ReadBagScans(const std::string& path, const BagScanReaderOptions& options,
                                            std::vector<std::string>* warnings);

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_BAG_SCAN_READER_H_
