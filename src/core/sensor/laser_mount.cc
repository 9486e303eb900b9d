#include "lifelong_mapping/sensor/laser_mount.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace lifelong_mapping {
namespace sensor {

LaserMount PlanarMount(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation, const std::string& frame,
                       double max_tilt) {
  // The laser's z axis in the base frame is the rotation's third column; its z component is the
  // cosine of the angle to the base's z axis.
  const double cos_tilt = rotation(2, 2);
  const double tilt = std::acos(std::min(1.0, std::abs(cos_tilt)));
  if (tilt > max_tilt) {
    char text[160];
    std::snprintf(text, sizeof(text), "is tilted %.1f° out of the plane (at most %.1f°): a planar laser must be level or upside down",
                  tilt * 180.0 / M_PI, max_tilt * 180.0 / M_PI);
    throw std::invalid_argument("laser frame '" + frame + "' " + text);
  }
  LaserMount mount;
  mount.upside_down = cos_tilt < 0.0;
  // Yaw of the laser's x axis projected onto the plane: atan2(R10, R00), the same for a level
  // mount and for one rolled over (R = Rz(yaw) Rx(π) keeps R00 = cos yaw, R10 = sin yaw).
  mount.pose = geometry::Pose2(translation.x(), translation.y(), std::atan2(rotation(1, 0), rotation(0, 0)));
  return mount;
}

void MirrorBeams(LaserScan* scan) {
  scan->angle_min = -scan->angle_min;
  scan->angle_increment = -scan->angle_increment;
}

void ApplyMount(const LaserMount& mount, LaserScan* scan) {
  scan->sensor_pose = mount.pose;
  if (mount.upside_down) MirrorBeams(scan);
}

}  // namespace sensor
}  // namespace lifelong_mapping
