// The sensor data the core consumes, independent of ROS, CARMEN or MRPT: a planar laser scan with
// the odometry pose of the robot at the scan's time, and plain odometry readings.
#ifndef LIFELONG_MAPPING_SENSOR_LASER_SCAN_H_
#define LIFELONG_MAPPING_SENSOR_LASER_SCAN_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace sensor {

struct LaserScan {
  double stamp = 0.0;           // seconds (original log time)
  float angle_min = 0.0f;       // rad, angle of ranges[0] in the laser frame
  float angle_increment = 0.0f; // rad
  float range_min = 0.0f;       // m
  float range_max = 0.0f;       // m; readings at or beyond it are "no return"
  std::vector<float> ranges;    // m
  geometry::Pose2 sensor_pose;  // laser frame in the robot (base_link) frame
  bool has_odometry = false;
  geometry::Pose2 odometry;     // base_link in the odom frame at `stamp`
  std::string frame_id = "laser";
};

struct OdometryReading {
  double stamp = 0.0;
  geometry::Pose2 pose;  // base_link in odom
  double v = 0.0;        // m/s, when known
  double w = 0.0;        // rad/s, when known
};

// Endpoints of the valid returns (range_min < r < range_max, finite) in the laser frame.
std::vector<Eigen::Vector2d> ScanToPoints(const LaserScan& scan, double max_range);

// The scan's returns in the robot frame (sensor_pose applied).
std::vector<Eigen::Vector2d> ScanToRobotFramePoints(const LaserScan& scan, double max_range);

// A short reason if the scan is unusable (empty, inconsistent sizes, no finite ranges, a laser or
// odometry pose that is not finite), else "".
std::string ValidateScan(const LaserScan& scan);

}  // namespace sensor
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SENSOR_LASER_SCAN_H_
