// Real-time correlative scan matching (Olson, "Real-Time Correlative Scan Matching", ICRA 2009):
// exhaustive evaluation of every pose of a discretized window against a likelihood field, and
// the covariance of the match from the score distribution over the window (Olson 2009, Eq. 14-16).
// Used for local matching where the window is small.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_CORRELATIVE_SCAN_MATCHER_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_CORRELATIVE_SCAN_MATCHER_H_

#include <vector>

#include "lifelong_mapping/scan_matching/likelihood_field.h"
#include "lifelong_mapping/scan_matching/scan_match_result.h"

namespace lifelong_mapping {
namespace scan_matching {

// `points` are in the scan's own frame; `initial` is the guess of the scan pose in the field frame.
ScanMatchResult CorrelativeMatch(const LikelihoodField& field, const std::vector<Eigen::Vector2d>& points,
                                 const geometry::Pose2& initial, const SearchWindow& window);

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_CORRELATIVE_SCAN_MATCHER_H_
