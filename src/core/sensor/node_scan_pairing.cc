#include "lifelong_mapping/sensor/node_scan_pairing.h"

#include <algorithm>

namespace lifelong_mapping {
namespace sensor {

NodeScanPairing::NodeScanPairing(size_t capacity, double restart_jump, double stamp_match)
    : scans_(capacity, restart_jump, stamp_match), restart_jump_(restart_jump) {}

NodeScanPairing::ScanAdded NodeScanPairing::AddScan(LaserScan scan) {
  ScanAdded added;
  const double stamp = scan.stamp;
  added.restarted = !scans_.Add(std::move(scan));
  if (added.restarted) {
    const size_t before = waiting_.size();
    waiting_.erase(std::remove_if(waiting_.begin(), waiting_.end(),
                                  [&](const std::pair<int64_t, double>& node) { return node.second > stamp + restart_jump_; }),
                   waiting_.end());
    added.nodes_dropped = before - waiting_.size();
    lost_ += added.nodes_dropped;
  }
  return added;
}

void NodeScanPairing::AddNode(int64_t id, double stamp) { waiting_.emplace_back(id, stamp); }

NodeScanPairing::Ready NodeScanPairing::TakeReady() {
  Ready ready;
  while (!waiting_.empty()) {
    const auto [id, stamp] = waiting_.front();
    std::optional<LaserScan> scan = scans_.Take(stamp);
    if (!scan) {
      if (scans_.Pending(stamp)) break;  // the scan has not arrived yet
      ready.lost.emplace_back(id, stamp);
      ++lost_;
    } else {
      ready.paired.emplace_back(id, std::move(*scan));
    }
    waiting_.pop_front();
  }
  return ready;
}

}  // namespace sensor
}  // namespace lifelong_mapping
