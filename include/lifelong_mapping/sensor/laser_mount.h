// Where a planar laser sits on the robot, from its 3D mounting (base_link ← laser, as TF or an
// MRPT rawlog gives it): its pose in the robot's plane, and whether it hangs upside down. An
// upside-down laser (its z axis pointing down, e.g. under a table top) sweeps clockwise seen from
// above, so its scan reaches the core with the beam angles negated (MirrorBeams); a laser tilted
// out of the plane is refused, since its beams would not lie in the plane of the map.
#ifndef LIFELONG_MAPPING_SENSOR_LASER_MOUNT_H_
#define LIFELONG_MAPPING_SENSOR_LASER_MOUNT_H_

#include <Eigen/Core>
#include <string>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace sensor {

struct LaserMount {
  geometry::Pose2 pose;      // the laser frame in the base frame, projected onto the plane
  bool upside_down = false;  // its z axis points down: the beams turn clockwise in the base frame
};

// From the rotation and translation of the laser frame in the base frame. Throws
// std::invalid_argument naming `frame` when the laser's z axis is more than `max_tilt` (rad) away
// from the base's z axis or from its opposite.
LaserMount PlanarMount(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation, const std::string& frame,
                       double max_tilt = 0.35);

// The scan as seen with its z axis flipped: every beam's angle negated (angle_min and
// angle_increment), the ranges in the same order.
void MirrorBeams(LaserScan* scan);

// sensor_pose = mount.pose, and MirrorBeams when the mount is upside down.
void ApplyMount(const LaserMount& mount, LaserScan* scan);

}  // namespace sensor
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SENSOR_LASER_MOUNT_H_
