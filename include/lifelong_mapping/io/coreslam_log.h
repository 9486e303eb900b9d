// Reader of the CoreSLAM / BreezySLAM "Mines ParisTech" logs (exp1.dat, exp2.dat; Steux & El
// Hamzaoui, ICARCV 2010): one scan per line — timestamp (µs), wheel encoder ticks, 682 Hokuyo
// URG-04LX ranges (mm, 240°, 0 = no valid reading: too near, too dark or too far, so unusable for
// free space either). Odometry is integrated from the two wheel encoders of
// the "MinesRover" (wheel radius 77 mm, half axle 165 mm, π/2000 rad per tick, as BreezySLAM
// describes it); the laser sits 145 mm ahead of the axle.
#ifndef LIFELONG_MAPPING_IO_CORESLAM_LOG_H_
#define LIFELONG_MAPPING_IO_CORESLAM_LOG_H_

#include <string>
#include <vector>

#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace io {

struct CoreSlamRobot {
  double wheel_radius = 0.077;          // m
  double half_axle = 0.165;             // m
  double radians_per_tick = M_PI / 2000.0;
  double laser_offset = 0.145;          // m ahead of the axle
  double max_range = 5.6;               // m (URG-04LX)
};

// Scans in file order, each with the integrated odometry. Throws ParseError naming the line for
// a malformed one (wrong field count, non-numbers).
std::vector<sensor::LaserScan> ReadCoreSlamLog(const std::string& path, const CoreSlamRobot& robot = {});

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_IO_CORESLAM_LOG_H_
