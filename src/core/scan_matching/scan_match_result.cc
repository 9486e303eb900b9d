#include "lifelong_mapping/scan_matching/scan_match_result.h"

#include <algorithm>
#include <cmath>

namespace lifelong_mapping {
namespace scan_matching {

double AngularStep(double resolution, double max_point_range) {
  const double r = std::max(max_point_range, 4.0 * resolution);
  return std::acos(1.0 - resolution * resolution / (2.0 * r * r));
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
