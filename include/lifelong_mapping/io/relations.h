// Reader of the ground-truth relations of the Freiburg SLAM benchmark (Kümmerle et al. 2009):
// one relative pose between the robot at two scan timestamps per line, "t1 t2 x y z roll pitch
// yaw" (metres, radians), which the relations metric compares a trajectory against.
#ifndef LIFELONG_MAPPING_IO_RELATIONS_H_
#define LIFELONG_MAPPING_IO_RELATIONS_H_

#include <string>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/io/parse_error.h"

namespace lifelong_mapping {
namespace io {

struct Relation {
  double t1 = 0.0;            // ipc timestamp of the first scan
  double t2 = 0.0;            // ipc timestamp of the second scan
  geometry::Pose2 relative;   // robot at t2 in the frame of the robot at t1: (x, y, yaw)
};

// All relations of a file, in file order. Blank lines and '#' comments are skipped; a malformed
// line (not 8 finite numbers) throws ParseError naming it, as does a file that cannot be opened.
std::vector<Relation> ReadRelations(const std::string& path);

}  // namespace io
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_IO_RELATIONS_H_
