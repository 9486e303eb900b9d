#include "lifelong_mapping/plot/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace lifelong_mapping {
namespace plot {
namespace {

// A value → pixel map along one axis.
struct Axis {
  double lo, hi;
  bool log;
  int p0, p1;  // pixels of lo and hi
  double Transform(double v) const { return log ? std::log10(v) : v; }
  int Pixel(double v) const {
    const double t = (Transform(v) - Transform(lo)) / (Transform(hi) - Transform(lo));
    return static_cast<int>(std::lround(p0 + t * (p1 - p0)));
  }
  // Tick values: decades on a log axis, ~6 round steps on a linear one.
  std::vector<double> Ticks() const {
    std::vector<double> ticks;
    if (log) {
      for (double d = std::pow(10.0, std::floor(std::log10(lo))); d <= hi * 1.0001; d *= 10.0) {
        if (d >= lo * 0.9999) ticks.push_back(d);
      }
      return ticks;
    }
    const double raw = (hi - lo) / 6.0, magnitude = std::pow(10.0, std::floor(std::log10(raw)));
    double step = magnitude;
    for (double m : {1.0, 2.0, 5.0, 10.0}) {
      if (raw <= m * magnitude) {
        step = m * magnitude;
        break;
      }
    }
    for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) ticks.push_back(t);
    return ticks;
  }
};

std::string Format(double v) {
  char text[32];
  if (v != 0.0 && (std::abs(v) >= 1e5 || std::abs(v) < 1e-2)) {
    std::snprintf(text, sizeof(text), "%.0e", v);
  } else {
    std::snprintf(text, sizeof(text), "%g", v);
  }
  return text;
}

void Range(const std::vector<double>& values, bool log, double* lo, double* hi) {
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (log && v <= 0.0) throw std::invalid_argument("plot: a logarithmic axis needs positive values");
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  }
}

}  // namespace

cv::Mat LinePlot::Draw() const {
  double x_lo = std::numeric_limits<double>::max(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const Series& s : series) {
    if (s.x.size() != s.y.size()) throw std::invalid_argument("plot: series '" + s.name + "' has x and y of different lengths");
    Range(s.x, log_x, &x_lo, &x_hi);
    Range(s.y, log_y, &y_lo, &y_hi);
  }
  if (x_lo > x_hi) throw std::invalid_argument("plot '" + title + "': no data");
  for (const ReferenceLine& r : references) Range({r.y}, log_y, &y_lo, &y_hi);
  if (!log_y) y_lo = std::min(0.0, y_lo);
  if (x_hi == x_lo) x_hi = x_lo + 1.0;
  if (y_hi == y_lo) y_hi = y_lo + 1.0;
  if (log_y) {
    y_lo = std::pow(10.0, std::floor(std::log10(y_lo)));
    y_hi = std::pow(10.0, std::ceil(std::log10(y_hi)));
  } else {
    y_hi += 0.05 * (y_hi - y_lo);
  }
  const int left = 90, right = 30, top = 50, bottom = 70;
  const Axis ax{x_lo, x_hi, log_x, left, size.width - right};
  const Axis ay{y_lo, y_hi, log_y, size.height - bottom, top};
  cv::Mat image(size, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grey(215, 215, 215);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  for (double t : ax.Ticks()) {
    const int px = ax.Pixel(t);
    cv::line(image, {px, ay.p1}, {px, ay.p0}, grey, 1);
    cv::putText(image, Format(t), {px - 14, ay.p0 + 22}, font, 0.45, black, 1, cv::LINE_AA);
  }
  for (double t : ay.Ticks()) {
    const int py = ay.Pixel(t);
    cv::line(image, {ax.p0, py}, {ax.p1, py}, grey, 1);
    cv::putText(image, Format(t), {8, py + 5}, font, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(image, {ax.p0, ay.p1}, {ax.p1, ay.p0}, black, 1);
  cv::putText(image, title, {left, 22}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(image, x_label, {(ax.p0 + ax.p1) / 2 - 60, size.height - 20}, font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(image, y_label, {8, top - 6}, font, 0.5, black, 1, cv::LINE_AA);
  int legend_y = top + 20;
  const auto legend = [&](const std::string& name, const cv::Scalar& color, bool dashed) {
    const int x = ax.p0 + 15;
    if (dashed) {
      for (int k = 0; k < 3; ++k) cv::line(image, {x + 10 * k, legend_y - 4}, {x + 10 * k + 6, legend_y - 4}, color, 2);
    } else {
      cv::line(image, {x, legend_y - 4}, {x + 26, legend_y - 4}, color, 2);
    }
    cv::putText(image, name, {x + 34, legend_y}, font, 0.45, black, 1, cv::LINE_AA);
    legend_y += 20;
  };
  for (const ReferenceLine& r : references) {
    const int py = ay.Pixel(r.y);
    for (int x = ax.p0; x < ax.p1; x += 14) cv::line(image, {x, py}, {std::min(x + 8, ax.p1), py}, r.color, 1);
    legend(r.name, r.color, true);
  }
  for (const Series& s : series) {
    std::vector<cv::Point> points;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) points.emplace_back(ax.Pixel(s.x[i]), ay.Pixel(s.y[i]));
    }
    if (points.size() > 1) cv::polylines(image, points, false, s.color, 2, cv::LINE_AA);
    if (points.size() <= 60) {
      for (const cv::Point& p : points) cv::circle(image, p, 4, s.color, cv::FILLED, cv::LINE_AA);
    }
    legend(s.name, s.color, false);
  }
  return image;
}

void LinePlot::WritePng(const std::string& path) const {
  if (!cv::imwrite(path, Draw())) throw std::runtime_error("cannot write " + path);
}

}  // namespace plot
}  // namespace lifelong_mapping
