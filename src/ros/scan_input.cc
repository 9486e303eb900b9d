#include "lifelong_mapping_ros/scan_input.h"

#include "lifelong_mapping_ros/conversions.h"

namespace lifelong_mapping {
namespace ros_conversions {

bool ScanInput::Convert(const sensor_msgs::LaserScan& msg, const std::string* odom_frame, sensor::LaserScan* scan,
                        std::string* why) {
  *scan = FromLaserScanMsg(msg);
  const std::string invalid = sensor::ValidateScan(*scan);
  if (!invalid.empty()) {
    *why = invalid;
    return false;
  }
  if (msg.header.frame_id.empty()) {
    *why = "scan without frame_id";
    return false;
  }
  try {
    if (msg.header.frame_id != base_frame_) {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = mounts_.find(msg.header.frame_id);
      if (it == mounts_.end()) {
        const auto t = tf_buffer_.lookupTransform(base_frame_, msg.header.frame_id, ros::Time(0), ros::Duration(tf_wait_));
        it = mounts_.emplace(msg.header.frame_id, LaserMountFromTransform(t.transform, msg.header.frame_id)).first;
      }
      sensor::ApplyMount(it->second, scan);
    }
    if (odom_frame != nullptr) {
      const auto odom = tf_buffer_.lookupTransform(*odom_frame, base_frame_, msg.header.stamp, ros::Duration(tf_wait_));
      scan->odometry = FromTransform(odom.transform);
      scan->has_odometry = true;
    }
  } catch (const tf2::ExtrapolationException& e) {  // odometry later than the scan by more than the wait
    *why = std::string("no transform: ") + e.what() + " (odometry arriving later than tf_wait, " + std::to_string(tf_wait_) +
           " s, after its scan? raise ~tf_wait)";
    return false;
  } catch (const tf2::TransformException& e) {
    *why = std::string("no transform: ") + e.what();
    return false;
  } catch (const std::invalid_argument& e) {  // a tilted laser (LaserMountFromTransform)
    *why = e.what();
    return false;
  }
  return true;
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
