#include "lifelong_mapping/scan_matching/branch_and_bound_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "lifelong_mapping/scan_matching/discrete_scan.h"

namespace lifelong_mapping {
namespace scan_matching {

namespace {
// out(r, c) = max(in(r, c), in(r + dy, c + dx)), the second term 0 outside `in` (so out = in
// there: every value is ≥ 0). One of dx, dy is 0.
cv::Mat MaxWithShifted(const cv::Mat& in, int dx, int dy) {
  cv::Mat out(in.size(), in.type());
  const int w = in.cols - dx, h = in.rows - dy;
  if (w <= 0 || h <= 0) {
    in.copyTo(out);
    return out;
  }
  cv::Mat overlap = out(cv::Rect(0, 0, w, h));  // a view: written in place
  cv::max(in(cv::Rect(0, 0, w, h)), in(cv::Rect(dx, dy, w, h)), overlap);
  if (dx > 0) in(cv::Rect(w, 0, dx, in.rows)).copyTo(out(cv::Rect(w, 0, dx, in.rows)));
  if (dy > 0) in(cv::Rect(0, h, in.cols, dy)).copyTo(out(cv::Rect(0, h, in.cols, dy)));
  return out;
}
}  // namespace

BranchAndBoundMatcher::BranchAndBoundMatcher(std::shared_ptr<const LikelihoodField> field, int depth)
    : field_(std::move(field)), depth_(std::max(1, depth)) {
  // Pad so that a block starting left of / above the field still bounds the part of it inside.
  const int pad = Padding(depth_);
  if (field_->padding() == pad) {
    field_level_ = field_->padded_values();  // shared, not copied
  } else {
    cv::copyMakeBorder(field_->values(), field_level_, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  cv::minMaxLoc(field_level_, nullptr, &max_value_);
  if (depth_ == 1) return;
  // The coarse levels only bound scores, so they are kept rounded up to 8 bits (QuantizeUpward).
  // Rounding up commutes with the max, so the levels below are the rounded-up float levels
  // exactly. 1 byte a cell instead of 4 (a matcher cache of 40 submaps held some 400 MB on Intel).
  const cv::Mat quantized = QuantizeUpward(field_level_, max_value_, &unit_);
  // level_h(r, c) = max over padded[r .. r+2^h) × [c .. c+2^h), by doubling: the max of level_{h−1}
  // at (r, c) and s = 2^(h−1) cells right, then of that and s cells down. Two passes per level
  // instead of a 2^h-wide dilation's 2^(h+1); outside the raster counts as 0 (every value is ≥ 0).
  bound_levels_.push_back(cv::Mat());  // level 0 is field_level_, exact
  const cv::Mat* previous = &quantized;
  for (int h = 1; h < depth_; ++h) {
    const int s = 1 << (h - 1);
    bound_levels_.push_back(MaxWithShifted(MaxWithShifted(*previous, s, 0), 0, s));
    previous = &bound_levels_.back();
  }
}

double BranchAndBoundMatcher::ScoreAbove(int level, const DiscreteScan& scan, int dx, int dy, double floor) const {
  // A hair above the rounded sum of the quantized bound, so that no rounding of the two sums can
  // put a block's bound below one of its leaves.
  if (level == 0) return ScoreShiftedAbove(field_level_, scan, dx, dy, floor, max_value_);
  const cv::Mat& bounds = bound_levels_[static_cast<size_t>(level)];
  return ScoreShiftedAboveQuantized(bounds, scan, dx, dy, floor, unit_) * (1.0 + 1e-9);
}

ScanMatchResult BranchAndBoundMatcher::Match(const std::vector<Eigen::Vector2d>& points,
                                             const geometry::Pose2& initial, const SearchWindow& window,
                                             double min_score, const geometry::Pose2* away_from,
                                             double separation) const {
  ScanMatchResult result;
  if (points.empty() || field_->empty()) return result;
  double max_range = 0.0;
  for (const auto& p : points) max_range = std::max(max_range, p.norm());
  const double res = field_->resolution();
  const double step = AngularStep(res, max_range);
  const int n_angles = static_cast<int>(std::ceil(window.angular / step));
  const int n_lin = static_cast<int>(std::ceil(window.linear / res));
  std::vector<DiscreteScan> rotated;  // the scan at each search angle, on the levels' cells
  rotated.reserve(2 * n_angles + 1);
  for (int a = -n_angles; a <= n_angles; ++a) {
    // Every shift scored below is within ±n_lin.
    rotated.push_back(DiscretizeForWindow(points, geometry::Pose2(initial.x, initial.y, initial.theta + a * step),
                                          field_->origin(), res, field_->width(), field_->height(), Padding(depth_),
                                          n_lin));
  }
  // Hess et al. 2016, Algorithm 3: depth-first branch and bound, best child first, on an explicit
  // stack. A node's children go on it worst first, so the best is searched first; a node popped
  // no better than the best leaf so far is cut, as are (each in turn) its worse siblings.
  const int top = depth_ - 1;
  const int top_size = 1 << top;
  // A score is only needed above the best so far (at first min_score): one that cannot get there
  // is given up as soon as that is certain (ScoreShiftedAbove), and the block is cut as it would
  // be when popped.
  std::vector<Candidate> candidates;
  for (size_t a = 0; a < rotated.size(); ++a) {
    for (int dy = -n_lin; dy <= n_lin; dy += top_size) {
      for (int dx = -n_lin; dx <= n_lin; dx += top_size) {
        const double score = ScoreAbove(top, rotated[a], dx, dy, min_score);
        if (score > min_score) candidates.push_back({static_cast<int>(a), dx, dy, top, score});
      }
    }
  }
  // Best first; among equal scores in the order generated (stable), so ties resolve the same way
  // whatever the sort's implementation does with them.
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& l, const Candidate& r) { return l.score > r.score; });
  std::vector<Candidate> stack(candidates.rbegin(), candidates.rend());
  Candidate best{0, 0, 0, 0, min_score};
  bool found = false;
  while (!stack.empty()) {
    const Candidate candidate = stack.back();
    stack.pop_back();
    if (candidate.score <= best.score) continue;
    if (candidate.level == 0) {
      if (away_from == nullptr || (Eigen::Vector2d(initial.x + candidate.dx * res, initial.y + candidate.dy * res) -
                                   away_from->translation()).norm() > separation) {
        best = candidate;
        found = true;
      }
      continue;
    }
    const int level = candidate.level - 1, half = 1 << level;
    std::array<Candidate, 4> children;
    size_t count = 0;
    for (int oy : {0, half}) {
      for (int ox : {0, half}) {
        const int dx = candidate.dx + ox, dy = candidate.dy + oy;
        if (dx > n_lin || dy > n_lin) continue;
        children[count++] = {candidate.angle_index, dx, dy, level,
                             ScoreAbove(level, rotated[candidate.angle_index], dx, dy, best.score)};
      }
    }
    for (size_t i = 1; i < count; ++i) {  // best first: insertion sort of at most 4
      for (size_t j = i; j > 0 && children[j].score > children[j - 1].score; --j) std::swap(children[j], children[j - 1]);
    }
    for (size_t i = count; i-- > 0;) {
      if (children[i].score > best.score) stack.push_back(children[i]);
    }
  }
  if (!found) return result;
  result.success = true;
  result.score = best.score;
  result.pose = geometry::Pose2(initial.x + best.dx * res, initial.y + best.dy * res,
                                initial.theta + (best.angle_index - n_angles) * step);
  const double lin = res * res / 12.0, ang = step * step / 12.0;
  result.covariance = Eigen::Vector3d(lin, lin, ang).asDiagonal();
  return result;
}

}  // namespace scan_matching
}  // namespace lifelong_mapping
