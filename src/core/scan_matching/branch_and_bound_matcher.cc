#include "lifelong_mapping/scan_matching/branch_and_bound_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace lifelong_mapping {
namespace scan_matching {

namespace {
int Padding(int depth) { return 1 << (depth - 1); }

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
  cv::Mat padded;
  cv::copyMakeBorder(field_->values(), padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  levels_.push_back(padded);
  // level_h(r, c) = max over padded[r .. r+2^h) × [c .. c+2^h), by doubling: the max of level_{h−1}
  // at (r, c) and s = 2^(h−1) cells right, then of that and s cells down. Two passes per level
  // instead of a 2^h-wide dilation's 2^(h+1); outside the raster counts as 0 (every value is ≥ 0).
  for (int h = 1; h < depth_; ++h) {
    const int s = 1 << (h - 1);
    const cv::Mat& previous = levels_.back();
    levels_.push_back(MaxWithShifted(MaxWithShifted(previous, s, 0), 0, s));
  }
}

BranchAndBoundMatcher::RotatedScan BranchAndBoundMatcher::Rotate(const std::vector<Eigen::Vector2d>& points, double x0,
                                                                 double y0, double theta) const {
  const double res = field_->resolution();
  const int pad = Padding(depth_), cols = levels_[0].cols;
  const double c = std::cos(theta), s = std::sin(theta);
  RotatedScan scan;
  scan.cells.reserve(points.size());
  scan.offsets.reserve(points.size());
  scan.min_col = scan.min_row = std::numeric_limits<int>::max();
  scan.max_col = scan.max_row = std::numeric_limits<int>::min();
  for (const auto& p : points) {
    const double x = c * p.x() - s * p.y() + x0, y = s * p.x() + c * p.y() + y0;
    const Eigen::Vector2i cell(static_cast<int>(std::floor((x - field_->origin().x()) / res)),
                               static_cast<int>(std::floor((y - field_->origin().y()) / res)));
    scan.cells.push_back(cell);
    scan.offsets.push_back((cell.y() + pad) * cols + cell.x() + pad);
    scan.min_col = std::min(scan.min_col, cell.x()), scan.max_col = std::max(scan.max_col, cell.x());
    scan.min_row = std::min(scan.min_row, cell.y()), scan.max_row = std::max(scan.max_row, cell.y());
  }
  return scan;
}

double BranchAndBoundMatcher::ScoreAt(int level, const RotatedScan& scan, int dx, int dy) const {
  const cv::Mat& grid = levels_[level];
  const int pad = Padding(depth_);
  double sum = 0.0;  // summed in the cells' order either way: the same score bit for bit
  if (scan.min_col + dx + pad >= 0 && scan.min_row + dy + pad >= 0 && scan.max_col + dx + pad < grid.cols &&
      scan.max_row + dy + pad < grid.rows) {
    const float* values = grid.ptr<float>(0);  // continuous: cv::copyMakeBorder and cv::dilate made it
    const int shift = dy * grid.cols + dx;
    for (int offset : scan.offsets) sum += values[offset + shift];
  } else {
    for (const auto& cell : scan.cells) {
      const int c = cell.x() + dx + pad, r = cell.y() + dy + pad;
      if (c >= 0 && r >= 0 && c < grid.cols && r < grid.rows) sum += grid.at<float>(r, c);
    }
  }
  return sum / static_cast<double>(scan.cells.size());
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
  std::vector<RotatedScan> rotated;
  rotated.reserve(2 * n_angles + 1);
  for (int a = -n_angles; a <= n_angles; ++a) {
    rotated.push_back(Rotate(points, initial.x, initial.y, initial.theta + a * step));
  }
  // Hess et al. 2016, Algorithm 3: depth-first branch and bound, best child first.
  const int top = depth_ - 1;
  const int top_size = 1 << top;
  std::vector<Candidate> candidates;
  for (size_t a = 0; a < rotated.size(); ++a) {
    for (int dy = -n_lin; dy <= n_lin; dy += top_size) {
      for (int dx = -n_lin; dx <= n_lin; dx += top_size) {
        candidates.push_back({static_cast<int>(a), dx, dy, ScoreAt(top, rotated[a], dx, dy)});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& l, const Candidate& r) { return l.score > r.score; });
  Candidate best{0, 0, 0, min_score};
  bool found = false;
  std::function<void(const Candidate&, int)> search = [&](const Candidate& candidate, int level) {
    if (candidate.score <= best.score) return;
    if (level == 0) {
      if (away_from != nullptr && (Eigen::Vector2d(initial.x + candidate.dx * res, initial.y + candidate.dy * res) -
                                   away_from->translation()).norm() <= separation) {
        return;
      }
      best = candidate;
      found = true;
      return;
    }
    const int half = 1 << (level - 1);
    std::array<Candidate, 4> children;  // on the stack: this runs for every node of the search
    size_t count = 0;
    for (int oy : {0, half}) {
      for (int ox : {0, half}) {
        const int dx = candidate.dx + ox, dy = candidate.dy + oy;
        if (dx > n_lin || dy > n_lin) continue;
        children[count++] = {candidate.angle_index, dx, dy, ScoreAt(level - 1, rotated[candidate.angle_index], dx, dy)};
      }
    }
    std::sort(children.begin(), children.begin() + static_cast<long>(count),
              [](const Candidate& l, const Candidate& r) { return l.score > r.score; });
    for (size_t i = 0; i < count; ++i) {
      if (children[i].score <= best.score) break;
      search(children[i], level - 1);
    }
  };
  for (const Candidate& candidate : candidates) {
    if (candidate.score <= best.score) break;
    search(candidate, top);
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
