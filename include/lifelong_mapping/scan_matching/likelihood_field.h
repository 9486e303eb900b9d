// A likelihood field (Thrun et al., Probabilistic Robotics Sec. 6.4) over a set of scan points:
// each cell holds exp(-d²/2σ²) with d the exact distance from the cell centre to the nearest point
// (zero a little beyond 3σ). Exact distances, not distances between rasterized cells, so that a wall's
// points are not pulled to cell centres: the matchers reach sub-cell accuracy. It is what the
// correlative, branch-and-bound and Ceres scan matchers score a scan against.
#ifndef LIFELONG_MAPPING_SCAN_MATCHING_LIKELIHOOD_FIELD_H_
#define LIFELONG_MAPPING_SCAN_MATCHING_LIKELIHOOD_FIELD_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace lifelong_mapping {
namespace scan_matching {

class LikelihoodField {
 public:
  LikelihoodField() = default;
  // Covers the bounding box of `points` plus `margin` metres on every side. O(cells). Without
  // `with_distances` only the likelihoods are kept (distances() is empty): all the matchers need
  // unless the Ceres matcher uses distance residuals. `padding` cells of zeros are laid around
  // the likelihoods in the same block (padded_values()): branch and bound's levels need that
  // border (BranchAndBoundMatcher::Padding), and use such a field in place instead of copying it.
  LikelihoodField(const std::vector<Eigen::Vector2d>& points, double resolution, double sigma, double margin,
                  bool with_distances = true, int padding = 0);

  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }  // world position of cell (0, 0)'s corner
  int width() const { return values_.cols; }
  int height() const { return values_.rows; }
  // CV_32F, row = y index, col = x index. A view into padded_values(): continuous only without
  // padding, so code that indexes its memory directly uses padded_values() instead.
  const cv::Mat& values() const { return values_; }
  // values() with padding() cells of zeros on every side, continuous: element (r + padding,
  // c + padding) is values()(r, c).
  const cv::Mat& padded_values() const { return padded_; }
  int padding() const { return padding_; }
  // Distance from each cell centre to the nearest point, truncated at max_distance() (3σ): the
  // Ceres matcher's residual, quadratic near the optimum where the likelihood is flat. Empty for a
  // field made without distances.
  const cv::Mat& distances() const { return distances_; }
  double max_distance() const { return max_distance_; }
  bool empty() const { return values_.empty(); }

  // Continuous cell coordinates of a world point (cell centres at integers).
  double ColOf(double x) const { return (x - origin_.x()) / resolution_ - 0.5; }
  double RowOf(double y) const { return (y - origin_.y()) / resolution_ - 0.5; }
  // Value of the cell containing (x, y); 0 outside.
  float At(double x, double y) const;
  float AtCell(int col, int row) const {
    if (col < 0 || row < 0 || col >= values_.cols || row >= values_.rows) return 0.0f;
    return values_.at<float>(row, col);
  }
  // Mean cell value of the points, each transformed by (x, y, theta).
  double Score(const std::vector<Eigen::Vector2d>& points, double x, double y, double theta) const;

 private:
  double resolution_ = 0.05;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  cv::Mat padded_;  // the block values_ is a view into
  cv::Mat values_;
  int padding_ = 0;
  cv::Mat distances_;
  double max_distance_ = 0.2;
};

}  // namespace scan_matching
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SCAN_MATCHING_LIKELIHOOD_FIELD_H_
