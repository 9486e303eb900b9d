// The scans that wait for the pose-graph node made from them (local_maps_node buffers /scan until
// the SLAM node's graph names the keyframe), found by stamp. Real logs are not in time order
// (Intel: 631 scans stamped up to 0.9 s before the previous one, and the bags keep the log's
// order, docs/data_tools.md), and the SLAM node takes such scans, so keyframes can step back too:
// the buffer keeps its scans in stamp order and a scan taken out leaves the others in place. A
// scan stamped more than `restart_jump` before the newest is a restart of the data (a bag played
// again), whose earlier scans no later node can match: they are dropped.
#ifndef LIFELONG_MAPPING_SENSOR_SCAN_BUFFER_H_
#define LIFELONG_MAPPING_SENSOR_SCAN_BUFFER_H_

#include <cstddef>
#include <deque>
#include <optional>

#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace sensor {

class ScanBuffer {
 public:
  // `capacity` ≥ 1 scans (the oldest go first); `restart_jump` ≥ 0 s, the SLAM node's
  // max_time_jitter; `stamp_match` > 0 s, how close a node's stamp must be to its scan's.
  // Throws std::invalid_argument otherwise.
  explicit ScanBuffer(size_t capacity, double restart_jump = 1.0, double stamp_match = 1e-4);

  // Puts the scan in its place by stamp: O(log n), plus O(n) when it steps back. Returns false
  // when it was a restart (every scan buffered before it was dropped).
  bool Add(LaserScan scan);
  // Takes out the scan stamped within stamp_match of `stamp`, and drops those older than
  // `stamp` − restart_jump (too old for any later node). std::nullopt if there is none: then
  // Pending(stamp) tells whether it may still arrive.
  std::optional<LaserScan> Take(double stamp);
  // Whether a scan of `stamp` may still arrive: nothing as new is buffered yet.
  bool Pending(double stamp) const { return scans_.empty() || scans_.back().stamp < stamp; }

  size_t size() const { return scans_.size(); }
  bool empty() const { return scans_.empty(); }

 private:
  size_t capacity_;
  double restart_jump_, stamp_match_;
  std::deque<LaserScan> scans_;  // ascending stamps
};

}  // namespace sensor
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SENSOR_SCAN_BUFFER_H_
