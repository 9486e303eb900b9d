#include "lifelong_mapping/grid/occupancy_grid.h"

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace lifelong_mapping {
namespace grid {

OccupancyGrid::OccupancyGrid(const Eigen::Vector2d& origin, double resolution, int width, int height)
    : origin_(origin), resolution_(resolution), log_odds_(std::max(1, height), std::max(1, width), CV_32F, cv::Scalar(0)) {}

OccupancyGrid OccupancyGrid::Covering(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double resolution,
                                      double margin) {
  // The origin snapped to the resolution lattice, so that grids of the same resolution line up
  // cell for cell (a local map anchored at the identity, or a second run of the same area).
  const Eigen::Vector2d origin = ((lo - Eigen::Vector2d(margin, margin)) / resolution).array().floor().matrix() * resolution;
  const int width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / resolution)) + 1;
  const int height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / resolution)) + 1;
  return OccupancyGrid(origin, resolution, width, height);
}

void OccupancyGrid::InsertScan(const geometry::Pose2& robot_pose, const sensor::LaserScan& scan,
                               const RayCastOptions& options) {
  CastScan(
      robot_pose, scan, options, origin_, resolution_, log_odds_.size(),
      [&](int c, int r) {
        float& v = log_odds_.at<float>(r, c);
        v = std::max(options.min_log_odds, v + options.miss_log_odds);
      },
      [&](int c, int r) {
        float& v = log_odds_.at<float>(r, c);
        v = std::min(options.max_log_odds, v + options.hit_log_odds);
      });
}

CellState OccupancyGrid::State(int col, int row, const RayCastOptions& options) const {
  const float v = log_odds_.at<float>(row, col);
  if (v > options.occupied_threshold) return CellState::kOccupied;
  if (v < options.free_threshold) return CellState::kFree;
  return CellState::kUnknown;
}

cv::Mat OccupancyGrid::ToImage(const RayCastOptions& options) const {
  cv::Mat image(log_odds_.rows, log_odds_.cols, CV_8U, cv::Scalar(205));
  for (int r = 0; r < log_odds_.rows; ++r) {
    uint8_t* out = image.ptr<uint8_t>(log_odds_.rows - 1 - r);
    for (int c = 0; c < log_odds_.cols; ++c) {
      const CellState s = State(c, r, options);
      out[c] = s == CellState::kOccupied ? 0 : (s == CellState::kFree ? 254 : 205);
    }
  }
  return image;
}

std::vector<int8_t> OccupancyGrid::ToOccupancyData(const RayCastOptions& options) const {
  std::vector<int8_t> data(static_cast<size_t>(log_odds_.rows) * log_odds_.cols);
  size_t i = 0;
  for (int r = 0; r < log_odds_.rows; ++r)
    for (int c = 0; c < log_odds_.cols; ++c) data[i++] = static_cast<int8_t>(State(c, r, options));
  return data;
}

size_t OccupancyGrid::CountCells(CellState state, const RayCastOptions& options) const {
  size_t count = 0;
  for (int r = 0; r < log_odds_.rows; ++r)
    for (int c = 0; c < log_odds_.cols; ++c) count += State(c, r, options) == state;
  return count;
}

std::vector<std::string> WriteMapFiles(const std::string& prefix, const OccupancyGrid& grid,
                                       const RayCastOptions& options) {
  return WriteMapFiles(prefix, grid.ToImage(options), grid.origin(), grid.resolution());
}

std::vector<std::string> WriteMapFiles(const std::string& prefix, const cv::Mat& image, const Eigen::Vector2d& origin,
                                       double resolution) {
  const std::string pgm = prefix + ".pgm", png = prefix + ".png", yaml = prefix + ".yaml";
  if (!cv::imwrite(pgm, image)) throw std::runtime_error("cannot write " + pgm);
  if (!cv::imwrite(png, image)) throw std::runtime_error("cannot write " + png);
  std::ofstream out(yaml);
  if (!out) throw std::runtime_error("cannot write " + yaml);
  const std::string base = pgm.substr(pgm.find_last_of('/') + 1);
  out << "image: " << base << "\nresolution: " << resolution << "\norigin: [" << origin.x() << ", " << origin.y()
      << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!out) throw std::runtime_error("cannot write " + yaml);
  return {pgm, yaml, png};
}

void WriteMapPreview(const std::string& png_path, const OccupancyGrid& grid, const RayCastOptions& options, int max_side) {
  cv::Mat image = grid.ToImage(options);
  const int longer = std::max(image.cols, image.rows);
  if (longer > max_side) {
    const double scale = static_cast<double>(max_side) / longer;
    cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
  }
  if (!cv::imwrite(png_path, image)) throw std::runtime_error("cannot write " + png_path);
}

OccupancyGrid BuildGrid(const std::vector<std::pair<geometry::Pose2, const sensor::LaserScan*>>& scans,
                        double resolution, const RayCastOptions& options) {
  Eigen::Vector2d lo(1e18, 1e18), hi(-1e18, -1e18);
  for (const auto& [pose, scan] : scans) {
    lo = lo.cwiseMin(pose.translation());
    hi = hi.cwiseMax(pose.translation());
  }
  double reach = 0.0;  // how far a scan can mark cells
  for (const auto& [pose, scan] : scans) {
    reach = std::max(reach, std::min<double>(options.max_range, scan->range_max) + scan->sensor_pose.translation().norm());
  }
  reach = std::max(reach, options.no_return_free_range);
  if (scans.empty()) lo = hi = Eigen::Vector2d::Zero();
  OccupancyGrid grid = OccupancyGrid::Covering(lo, hi, resolution, reach + 0.5);
  for (const auto& [pose, scan] : scans) grid.InsertScan(pose, *scan, options);
  return grid;
}

}  // namespace grid
}  // namespace lifelong_mapping
