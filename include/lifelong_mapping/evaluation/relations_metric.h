// The relative-pose error of Kümmerle et al. 2009 ("On measuring the accuracy of SLAM
// algorithms"): the estimated motion between the poses at the two timestamps of every
// ground-truth relation is compared with the relation, so that a map is judged by its local
// consistency, independently of its global frame. Also a plain text trajectory format
// ("stamp x y theta" per line) for the offline runners to hand their result to the evaluator.
#ifndef LIFELONG_MAPPING_EVALUATION_RELATIONS_METRIC_H_
#define LIFELONG_MAPPING_EVALUATION_RELATIONS_METRIC_H_

#include <cstddef>
#include <string>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/io/relations.h"

namespace lifelong_mapping {
namespace evaluation {

struct StampedPose {
  double stamp = 0.0;  // seconds, the scan's (ipc) timestamp
  geometry::Pose2 pose;
};
// One pose per scan, in any order; stamps may repeat.
using Trajectory = std::vector<StampedPose>;

struct RelationsMetricOptions {
  // A relation end matches the trajectory pose with the nearest stamp within this tolerance.
  double stamp_tolerance = 1e-3;  // s
};

// Mean and (population) standard deviation of the errors over the relations used.
struct RelationsMetric {
  double trans_mean = 0.0;        // m, |t_est - t_rel|
  double trans_std = 0.0;
  double rot_mean_deg = 0.0;      // deg, |wrap(theta_est - theta_rel)|
  double rot_std_deg = 0.0;
  double trans_sq_mean = 0.0;     // m², of the squared translational errors
  double trans_sq_std = 0.0;
  double rot_sq_mean_deg2 = 0.0;  // deg², of the squared rotational errors
  double rot_sq_std_deg2 = 0.0;
  size_t relations_used = 0;      // both stamps found in the trajectory
  size_t relations_missing = 0;   // at least one stamp not found (left out of the statistics)
};

// estimated = Between(pose(t1), pose(t2)) for every relation whose two stamps are found.
RelationsMetric EvaluateRelations(const Trajectory& trajectory, const std::vector<io::Relation>& relations,
                                  const RelationsMetricOptions& options = {});

// Nearest-stamp lookup into a trajectory (sorted once; equal stamps resolve to the earliest
// entry in trajectory order).
class StampIndex {
 public:
  StampIndex(const Trajectory& trajectory, double tolerance);
  // Index into the trajectory of the pose nearest to `stamp`, or -1 if none within tolerance.
  long Find(double stamp) const;

 private:
  std::vector<std::pair<double, size_t>> sorted_;
  double tolerance_;
};

// "stamp x y theta" per line (%.6f stamp, %.9g values) with a '#' header. Throws
// std::runtime_error if the file cannot be written.
void WriteTrajectory(const std::string& path, const Trajectory& trajectory);
// Reads what WriteTrajectory writes; '#' comments and blank lines are skipped. Throws
// io::ParseError naming the line for a malformed one.
Trajectory ReadTrajectory(const std::string& path);

}  // namespace evaluation
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_EVALUATION_RELATIONS_METRIC_H_
