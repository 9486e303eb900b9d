#include "lifelong_mapping/sensor/scan_buffer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lifelong_mapping {
namespace sensor {

ScanBuffer::ScanBuffer(size_t capacity, double restart_jump, double stamp_match)
    : capacity_(capacity), restart_jump_(restart_jump), stamp_match_(stamp_match) {
  if (capacity < 1 || !(restart_jump >= 0.0) || !std::isfinite(restart_jump) || !(stamp_match > 0.0)) {
    throw std::invalid_argument("scan buffer: capacity must be at least 1, restart_jump finite and >= 0, stamp_match > 0");
  }
}

bool ScanBuffer::Add(LaserScan scan) {
  const bool restart = !scans_.empty() && scan.stamp < scans_.back().stamp - restart_jump_;
  if (restart) scans_.clear();
  const auto at = std::upper_bound(scans_.begin(), scans_.end(), scan.stamp,
                                   [](double stamp, const LaserScan& s) { return stamp < s.stamp; });
  scans_.insert(at, std::move(scan));
  while (scans_.size() > capacity_) scans_.pop_front();
  return !restart;
}

std::optional<LaserScan> ScanBuffer::Take(double stamp) {
  // The first scan at or after stamp − stamp_match, if it lies within stamp_match.
  auto it = std::lower_bound(scans_.begin(), scans_.end(), stamp - stamp_match_,
                             [](const LaserScan& s, double t) { return s.stamp < t; });
  if (it == scans_.end() || std::abs(it->stamp - stamp) >= stamp_match_) return std::nullopt;
  std::optional<LaserScan> taken(std::move(*it));
  scans_.erase(it);
  while (!scans_.empty() && scans_.front().stamp < stamp - restart_jump_) scans_.pop_front();
  return taken;
}

}  // namespace sensor
}  // namespace lifelong_mapping
