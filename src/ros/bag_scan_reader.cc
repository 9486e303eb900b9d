#include "lifelong_mapping_ros/bag_scan_reader.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <map>
#include <stdexcept>

#include "lifelong_mapping_ros/conversions.h"

namespace lifelong_mapping {
namespace ros_conversions {

namespace {
struct OdomSample {
  double stamp;
  size_t sequence;  // position in the bag
  geometry::Pose2 pose;
};
}  // namespace

std::vector<sensor::LaserScan> ReadBagScans(const std::string& path, const BagScanReaderOptions& options,
                                            std::vector<std::string>* warnings) {
  rosbag::Bag bag;
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error("cannot open bag " + path + ": " + e.what());
  }
  std::vector<sensor::LaserScan> scans;
  std::vector<size_t> scan_sequence;
  std::vector<OdomSample> odometry, tf_odometry;  // from odom_topic; from /tf (odom_frame → base_frame)
  std::map<std::string, geometry_msgs::Transform> mounts_in_bag;  // child frame → its transform from the base frame
  rosbag::View view(bag, rosbag::TopicQuery({options.scan_topic, options.odom_topic, "/tf", "/tf_static"}));
  size_t sequence = 0;
  for (const rosbag::MessageInstance& m : view) {
    ++sequence;
    if (m.getTopic() == options.scan_topic) {
      auto msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg) continue;
      if (options.max_scans && scans.size() >= options.max_scans) continue;
      scans.push_back(FromLaserScanMsg(*msg));
      scan_sequence.push_back(sequence);
    } else if (m.getTopic() == options.odom_topic) {
      auto msg = m.instantiate<nav_msgs::Odometry>();
      if (msg) odometry.push_back({msg->header.stamp.toSec(), sequence, FromPose(msg->pose.pose)});
    } else if (m.getTopic() == "/tf") {
      auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;
      for (const auto& t : msg->transforms) {
        if (t.header.frame_id == options.odom_frame && t.child_frame_id == options.base_frame) {
          tf_odometry.push_back({t.header.stamp.toSec(), sequence, FromTransform(t.transform)});
        }
      }
    } else {
      auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;
      for (const auto& t : msg->transforms) {
        if (t.header.frame_id == options.base_frame) mounts_in_bag[t.child_frame_id] = t.transform;
      }
    }
  }
  if (odometry.empty()) odometry = std::move(tf_odometry);
  if (scans.empty()) throw std::runtime_error("bag " + path + " has no " + options.scan_topic + " messages");
  // The mounts of the frames the scans come from (other frames of /tf_static, a tilted camera
  // say, are not lasers and are not checked).
  std::map<std::string, sensor::LaserMount> laser_mounts;
  for (const auto& scan : scans) {
    if (scan.frame_id == options.base_frame || laser_mounts.count(scan.frame_id)) continue;
    auto it = mounts_in_bag.find(scan.frame_id);
    if (it == mounts_in_bag.end()) continue;
    try {
      laser_mounts.emplace(scan.frame_id, LaserMountFromTransform(it->second, scan.frame_id));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("bag " + path + ": " + e.what());
    }
  }
  std::vector<OdomSample> by_time = odometry;
  std::stable_sort(by_time.begin(), by_time.end(),
                   [](const OdomSample& a, const OdomSample& b) { return a.stamp < b.stamp; });
  std::vector<sensor::LaserScan> out;
  out.reserve(scans.size());
  size_t unknown_frame = 0, no_odometry = 0;
  for (size_t i = 0; i < scans.size(); ++i) {
    sensor::LaserScan& scan = scans[i];
    if (scan.frame_id != options.base_frame) {
      auto it = laser_mounts.find(scan.frame_id);
      if (it == laser_mounts.end()) {
        ++unknown_frame;
        continue;
      }
      sensor::ApplyMount(it->second, &scan);
    }
    // Odometry with the scan's own stamp (the nearest such message in the bag), else interpolated.
    auto lo = std::lower_bound(by_time.begin(), by_time.end(), scan.stamp - 1e-6,
                               [](const OdomSample& s, double t) { return s.stamp < t; });
    const OdomSample* exact = nullptr;
    for (auto it = lo; it != by_time.end() && it->stamp <= scan.stamp + 1e-6; ++it) {
      if (!exact || std::abs(static_cast<long>(it->sequence) - static_cast<long>(scan_sequence[i])) <
                        std::abs(static_cast<long>(exact->sequence) - static_cast<long>(scan_sequence[i]))) {
        exact = &*it;
      }
    }
    if (exact) {
      scan.odometry = exact->pose;
    } else {
      if (lo == by_time.begin() || lo == by_time.end()) {
        ++no_odometry;
        continue;
      }
      const OdomSample& b = *lo;
      const OdomSample& a = *(lo - 1);
      if (b.stamp - a.stamp > options.max_interpolation_gap) {
        ++no_odometry;
        continue;
      }
      const double f = (scan.stamp - a.stamp) / (b.stamp - a.stamp);
      const geometry::Pose2 delta = geometry::Between(a.pose, b.pose);
      scan.odometry = geometry::Compose(a.pose, geometry::Pose2(f * delta.x, f * delta.y, f * delta.theta));
    }
    scan.has_odometry = true;
    out.push_back(std::move(scan));
  }
  if (warnings && unknown_frame) {
    warnings->push_back(std::to_string(unknown_frame) + " scans skipped: their frame has no " + options.base_frame +
                        " transform in /tf_static");
  }
  if (warnings && no_odometry) {
    warnings->push_back(std::to_string(no_odometry) + " scans skipped: no odometry near their stamp (from " +
                        options.odom_topic + ", or " + options.odom_frame + " -> " + options.base_frame + " in /tf)");
  }
  return out;
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
