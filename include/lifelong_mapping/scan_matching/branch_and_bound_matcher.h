// Branch-and-bound correlative scan matching for loop closure over large windows (Hess et al.,
// "Real-Time Loop Closure in 2D LIDAR SLAM", ICRA 2016, Algorithm 3 with the precomputed grids of
// Sec. V-C): the same optimum as the exhaustive search, found by bounding whole blocks of
// translations with sliding-window maxima of the likelihood field.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_BRANCH_AND_BOUND_MATCHER_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_BRANCH_AND_BOUND_MATCHER_H_

#include <algorithm>
#include <memory>
#include <vector>

#include "lifelong_mapping/scan_matching/discrete_scan.h"
#include "lifelong_mapping/scan_matching/likelihood_field.h"
#include "lifelong_mapping/scan_matching/scan_match_result.h"

namespace lifelong_mapping {
namespace scan_matching {

class BranchAndBoundMatcher {
 public:
  // Keeps a reference to `field`, which must outlive the matcher. O(depth · cells) to build.
  // A field made with Padding(depth) cells of padding serves as level 0 in place; any other is
  // copied into a padded raster first.
  BranchAndBoundMatcher(std::shared_ptr<const LikelihoodField> field, int depth);
  // The zero border (cells) the levels of a matcher of `depth` need around the field: the widest
  // block, 2^(depth−1) cells, may start that far left of / above it.
  static int Padding(int depth) { return 1 << (std::max(1, depth) - 1); }

  // Best pose within `window` of `initial` whose score is at least `min_score`; success=false if
  // none. The covariance is not computed here (refine with the Ceres matcher).
  ScanMatchResult Match(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& initial,
                        const SearchWindow& window, double min_score) const {
    return Match(points, initial, window, min_score, nullptr, 0.0);
  }
  // The same, among the translations farther than `separation` (m) from `away_from`'s, at any
  // angle: the best rival of a match elsewhere in the window (an uniqueness test; the bounds of
  // blocks that reach into the excluded disc stay valid upper bounds).
  ScanMatchResult Match(const std::vector<Eigen::Vector2d>& points, const geometry::Pose2& initial,
                        const SearchWindow& window, double min_score, const geometry::Pose2* away_from,
                        double separation) const;

  const LikelihoodField& field() const { return *field_; }

 private:
  struct Candidate {
    int angle_index;
    int dx;     // offset in cells from the initial translation
    int dy;
    int level;  // the block is 2^level cells wide; 0: one translation
    double score;
  };
  // The mean over the scan's points of level `level` at the shift (dx, dy), given up below `floor`:
  // the exact score at level 0, an upper bound on every score of the block above it.
  double ScoreAbove(int level, const DiscreteScan& scan, int dx, int dy, double floor) const;

  std::shared_ptr<const LikelihoodField> field_;
  int depth_;
  cv::Mat field_level_;               // level 0: the field's values, padded (CV_32F; the field's own
                                      // padded_values() when its padding fits)
  std::vector<cv::Mat> bound_levels_;  // [h], h ≥ 1: max of the field over [r, r+2^h) × [c, c+2^h), as
                                       // CV_8U multiples of unit_ rounded up ([0] unused)
  double max_value_ = 1.0;             // the field's largest value: what a point not yet scored can add
  double unit_ = 1.0;                  // what one step of the 8-bit levels stands for
};

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_BRANCH_AND_BOUND_MATCHER_H_
