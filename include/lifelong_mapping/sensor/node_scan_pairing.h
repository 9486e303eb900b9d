// Pairs pose-graph nodes with the scans they were made from, which arrive on another topic than
// the graph (local_maps_node gets /scan and the SLAM node's graph): a node waits until its scan is
// buffered (ScanBuffer, by stamp), and is given up, counted as lost, once scans newer than its
// stamp have come without it, or once a restart of the data (a bag played again, a clock step)
// emptied the buffer of the scans it waited for. Without that last rule a node of the old clock
// would hold up every later node until the new clock caught up with its stamp.
#ifndef LIFELONG_MAPPING_SENSOR_NODE_SCAN_PAIRING_H_
#define LIFELONG_MAPPING_SENSOR_NODE_SCAN_PAIRING_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include "lifelong_mapping/sensor/laser_scan.h"
#include "lifelong_mapping/sensor/scan_buffer.h"

namespace lifelong_mapping {
namespace sensor {

class NodeScanPairing {
 public:
  // As ScanBuffer's: `restart_jump` is also how far ahead of a restart's first scan a waiting
  // node must lie to be given up.
  NodeScanPairing(size_t capacity, double restart_jump, double stamp_match);

  struct ScanAdded {
    bool restarted = false;    // the scan restarted the data: the buffer was emptied
    size_t nodes_dropped = 0;  // nodes that waited for the scans that went with it (lost)
  };
  ScanAdded AddScan(LaserScan scan);
  // A node to pair, in the order the graph names them.
  void AddNode(int64_t id, double stamp);

  struct Ready {
    std::vector<std::pair<int64_t, LaserScan>> paired;  // in node order
    std::vector<std::pair<int64_t, double>> lost;       // id, stamp: the scan can no longer come
  };
  // The waiting nodes whose scans are buffered, up to the first whose scan may still arrive.
  // O(log n) per node paired (ScanBuffer::Take).
  Ready TakeReady();

  size_t waiting() const { return waiting_.size(); }
  size_t lost() const { return lost_; }

 private:
  ScanBuffer scans_;
  double restart_jump_;
  std::deque<std::pair<int64_t, double>> waiting_;  // id, stamp
  size_t lost_ = 0;
};

}  // namespace sensor
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SENSOR_NODE_SCAN_PAIRING_H_
