// Turns sensor_msgs/LaserScan into core scans for the nodes: validates the ranges, looks up the
// laser's mounting on the robot (base ← laser, cached per frame) and, when asked, the odometry
// pose at the scan's stamp (odom ← base), both from TF. Says why when a scan cannot be used.
#ifndef LIFELONG_MAPPING_ROS_SCAN_INPUT_H_
#define LIFELONG_MAPPING_ROS_SCAN_INPUT_H_

#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>

#include <map>
#include <mutex>
#include <string>

#include "lifelong_mapping/sensor/laser_mount.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace ros_conversions {

class ScanInput {
 public:
  ScanInput(const tf2_ros::Buffer& tf_buffer, std::string base_frame, double tf_wait_seconds)
      : tf_buffer_(tf_buffer), base_frame_(std::move(base_frame)), tf_wait_(tf_wait_seconds) {}

  // false with `why` set when the scan is invalid or a transform is missing. Thread-safe.
  bool Convert(const sensor_msgs::LaserScan& msg, const std::string* odom_frame, sensor::LaserScan* scan,
               std::string* why);

 private:
  const tf2_ros::Buffer& tf_buffer_;
  std::string base_frame_;
  double tf_wait_;
  std::mutex mutex_;
  std::map<std::string, sensor::LaserMount> mounts_;
};

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_SCAN_INPUT_H_
