// Line charts as PNG for the benchmarks (render time against L, local maps per mission, ...),
// drawn with OpenCV so that no plotting stack is needed: axes with ticks, one polyline with
// markers per series, optional horizontal reference lines (targets), a legend.
#ifndef LIFELONG_MAPPING_PLOT_LINE_PLOT_H_
#define LIFELONG_MAPPING_PLOT_LINE_PLOT_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace lifelong_mapping {
namespace plot {

struct Series {
  std::string name;
  std::vector<double> x, y;
  cv::Scalar color = cv::Scalar(200, 80, 0);  // BGR
};

struct ReferenceLine {
  std::string name;
  double y = 0.0;
  cv::Scalar color = cv::Scalar(0, 0, 200);
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<ReferenceLine> references;
  bool log_x = false, log_y = false;  // logarithmic axes (values must be positive)
  cv::Size size = cv::Size(900, 560);

  // The chart as a BGR image. Throws std::invalid_argument for an empty plot or, on a log axis,
  // non-positive values.
  cv::Mat Draw() const;
  // Draw() written as PNG; throws std::runtime_error naming the file when it cannot be written.
  void WritePng(const std::string& path) const;
};

}  // namespace plot
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_PLOT_LINE_PLOT_H_
