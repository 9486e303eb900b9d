// A synthetic 2D world of wall segments and an ideal laser, for tests that need an exact answer.
#ifndef LIFELONG_MAPPING_TEST_CORE_SYNTHETIC_WORLD_H_
#define LIFELONG_MAPPING_TEST_CORE_SYNTHETIC_WORLD_H_

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace testing_data {

struct Segment {
  Eigen::Vector2d a, b;
};

class SyntheticWorld {
 public:
  void AddWall(double x0, double y0, double x1, double y1) { walls_.push_back({{x0, y0}, {x1, y1}}); }
  void AddBox(double x0, double y0, double x1, double y1) {
    AddWall(x0, y0, x1, y0);
    AddWall(x1, y0, x1, y1);
    AddWall(x1, y1, x0, y1);
    AddWall(x0, y1, x0, y0);
  }

  // Distance along the ray from `origin` in direction `angle` to the nearest wall (inf if none).
  double Cast(const Eigen::Vector2d& origin, double angle) const {
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : walls_) {
      const Eigen::Vector2d e = s.b - s.a;
      const double denom = d.x() * e.y() - d.y() * e.x();
      if (std::abs(denom) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - origin;
      const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
      const double u = (w.x() * d.y() - w.y() * d.x()) / denom;
      if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
    }
    return best;
  }

  // An ideal scan (no noise) with `beams` beams over `fov` centred ahead, from the laser at `pose`.
  sensor::LaserScan Scan(const geometry::Pose2& pose, int beams, double fov, double max_range) const {
    sensor::LaserScan scan;
    scan.angle_min = static_cast<float>(-fov / 2);
    scan.angle_increment = static_cast<float>(fov / (beams - 1));
    scan.range_min = 0.05f;
    scan.range_max = static_cast<float>(max_range);
    for (int i = 0; i < beams; ++i) {
      const double r = Cast(pose.translation(), pose.theta + scan.angle_min + i * scan.angle_increment);
      scan.ranges.push_back(r < max_range ? static_cast<float>(r) : std::numeric_limits<float>::infinity());
    }
    return scan;
  }

 private:
  std::vector<Segment> walls_;
};

// One beam along the laser's x axis with the given range (inf: no return).
inline sensor::LaserScan SingleBeam(float range) {
  sensor::LaserScan scan;
  scan.angle_min = 0.0f;
  scan.angle_increment = 0.01f;
  scan.range_min = 0.0f;
  scan.range_max = 30.0f;
  scan.ranges = {range};
  return scan;
}

// An office-like floor: a 24 m × 14 m ring corridor around a block, with doors and pillars.
inline SyntheticWorld OfficeFloor() {
  SyntheticWorld w;
  w.AddBox(-12, -7, 12, 7);   // outer walls
  w.AddBox(-8, -3, 8, 3);     // the inner block the corridor goes around
  for (double x = -10.5; x <= 10.5; x += 3.0) {
    w.AddBox(x, 5.6, x + 0.4, 6.0);    // pillars along the north wall
    w.AddBox(x, -6.0, x + 0.4, -5.6);  // and the south wall
  }
  w.AddBox(-11.0, -1.0, -10.4, 0.5);
  w.AddBox(10.2, 0.8, 11.0, 1.6);
  w.AddWall(-5, 3, -5, 4.2);  // door frames sticking out of the block
  w.AddWall(2, -3, 2, -4.0);
  return w;
}

}  // namespace testing_data
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TEST_CORE_SYNTHETIC_WORLD_H_
