// A laser's planar mount from its 3D pose on the robot: a level laser keeps its beams, an
// upside-down one has them mirrored so that every return lands where the 3D transform puts it,
// and a tilted one is refused by name.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lifelong_mapping/sensor/laser_mount.h"

namespace lifelong_mapping {
namespace sensor {
namespace {

LaserScan ThreeBeams() {
  LaserScan scan;
  scan.angle_min = -0.5f;
  scan.angle_increment = 0.5f;  // beams at -0.5, 0, +0.5 rad
  scan.range_max = 30.0f;
  scan.ranges = {2.0f, 3.0f, 4.0f};
  return scan;
}

// Each return through the mount as the core places it, against the 3D transform of the same beam.
void ExpectReturnsWhereTheTransformPutsThem(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  LaserScan scan = ThreeBeams();
  const LaserScan raw = scan;
  ApplyMount(PlanarMount(rotation, translation, "laser"), &scan);
  const auto points = ScanToRobotFramePoints(scan, 30.0);
  ASSERT_EQ(points.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const double a = raw.angle_min + raw.angle_increment * static_cast<double>(i);
    const Eigen::Vector3d in_laser(raw.ranges[i] * std::cos(a), raw.ranges[i] * std::sin(a), 0.0);
    const Eigen::Vector3d in_base = rotation * in_laser + translation;
    EXPECT_NEAR(points[i].x(), in_base.x(), 1e-5) << "beam " << i;
    EXPECT_NEAR(points[i].y(), in_base.y(), 1e-5) << "beam " << i;
  }
}

TEST(LaserMount, ALevelLaserKeepsItsBeams) {
  const Eigen::Matrix3d level = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const LaserMount mount = PlanarMount(level, {0.2, -0.1, 0.3}, "laser");
  EXPECT_FALSE(mount.upside_down);
  EXPECT_NEAR(mount.pose.theta, 0.3, 1e-12);
  ExpectReturnsWhereTheTransformPutsThem(level, {0.2, -0.1, 0.3});
}

TEST(LaserMount, AnUpsideDownLaserIsMirroredNotMappedBackwards) {
  const Eigen::Matrix3d flipped =
      (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())).toRotationMatrix();
  const LaserMount mount = PlanarMount(flipped, {0.2, -0.1, 0.3}, "laser");
  EXPECT_TRUE(mount.upside_down);
  EXPECT_NEAR(mount.pose.theta, 0.3, 1e-12);
  ExpectReturnsWhereTheTransformPutsThem(flipped, {0.2, -0.1, 0.3});
  // A slight roll or pitch (a few degrees) is accepted as level or upside down.
  const Eigen::Matrix3d nearly = (Eigen::AngleAxisd(-1.0, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(M_PI - 0.05, Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY())).toRotationMatrix();
  EXPECT_TRUE(PlanarMount(nearly, Eigen::Vector3d::Zero(), "laser").upside_down);
}

TEST(LaserMount, ATiltedLaserIsRefusedByName) {
  const Eigen::Matrix3d tilted = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  try {
    PlanarMount(tilted, Eigen::Vector3d::Zero(), "front_laser");
    ADD_FAILURE() << "a laser tilted 45 degrees was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("front_laser"), std::string::npos) << what;
    EXPECT_NE(what.find("45.0"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace sensor
}  // namespace lifelong_mapping
