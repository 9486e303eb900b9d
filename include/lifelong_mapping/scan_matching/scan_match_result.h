// What every scan matcher returns: the pose of the scan in the field's frame, its score (mean
// likelihood of the scan's points, in [0, 1]) and a covariance, so that each match can become a
// pose-graph edge with an honest uncertainty.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_SCAN_MATCH_RESULT_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_SCAN_MATCH_RESULT_H_

#include <Eigen/Core>

#include "lifelong_mapping/geometry/pose2.h"

namespace lifelong_mapping {
namespace scan_matching {

struct ScanMatchResult {
  bool success = false;
  geometry::Pose2 pose;
  double score = 0.0;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// Search window around an initial guess: ±linear metres in x and y, ±angular radians.
struct SearchWindow {
  double linear = 0.3;
  double angular = 0.2;
  double angular_step = 0.0;  // rad; 0: AngularStep(resolution, farthest point)
};

// Angular step that moves the farthest point by about one cell (Olson 2009, Sec. III-B).
double AngularStep(double resolution, double max_point_range);

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_SCAN_MATCH_RESULT_H_
