// NodeScanPairing: a node waits for its scan, a node whose scan the stream has passed is lost, and
// after a restart of the data (a clock step back, a bag played again) the nodes of the old clock
// that waited for scans the restart emptied are given up, so that the new clock's nodes pair at
// once instead of waiting until that clock catches up.
#include <gtest/gtest.h>

#include "lifelong_mapping/sensor/node_scan_pairing.h"

namespace lifelong_mapping {
namespace sensor {
namespace {

LaserScan At(double stamp) {
  LaserScan scan;
  scan.stamp = stamp;
  scan.ranges = {1.0f};
  return scan;
}

TEST(NodeScanPairing, ANodeWaitsForItsScanAndOneWhoseScanWasPassedIsLost) {
  NodeScanPairing pairing(100, 1.0, 1e-4);
  pairing.AddNode(1, 10.0);
  EXPECT_TRUE(pairing.TakeReady().paired.empty());  // its scan has not come yet
  EXPECT_EQ(pairing.waiting(), 1u);
  pairing.AddScan(At(10.0));
  pairing.AddScan(At(10.1));
  pairing.AddNode(2, 9.5);   // a scan never buffered, older than those that were
  pairing.AddNode(3, 10.1);
  pairing.AddNode(4, 10.2);  // not come yet
  const NodeScanPairing::Ready ready = pairing.TakeReady();
  ASSERT_EQ(ready.paired.size(), 2u);
  EXPECT_EQ(ready.paired[0].first, 1);
  EXPECT_DOUBLE_EQ(ready.paired[0].second.stamp, 10.0);
  EXPECT_EQ(ready.paired[1].first, 3);
  ASSERT_EQ(ready.lost.size(), 1u);
  EXPECT_EQ(ready.lost[0].first, 2);
  EXPECT_EQ(pairing.waiting(), 1u);
  pairing.AddScan(At(10.2));
  ASSERT_EQ(pairing.TakeReady().paired.size(), 1u);
  EXPECT_EQ(pairing.lost(), 1u);
}

TEST(NodeScanPairing, AfterAClockStepTheOldClocksWaitingNodesDoNotHoldUpTheNewOnes) {
  NodeScanPairing pairing(100, 1.0, 1e-4);
  for (int i = 0; i < 5; ++i) pairing.AddScan(At(500.0 + 0.1 * i));
  // The graph lags: nodes 10 and 11 come after their scans would have (the restart below empties
  // the buffer before they are paired), node 9 is paired in time.
  pairing.AddNode(9, 500.2);
  ASSERT_EQ(pairing.TakeReady().paired.size(), 1u);
  pairing.AddNode(10, 500.3);
  pairing.AddNode(11, 500.5);  // its scan never came
  const NodeScanPairing::ScanAdded added = pairing.AddScan(At(400.0));  // 100 s back
  EXPECT_TRUE(added.restarted);
  EXPECT_EQ(added.nodes_dropped, 2u);
  EXPECT_EQ(pairing.waiting(), 0u);
  // The new clock's nodes pair at once, not at 500.5.
  pairing.AddNode(12, 400.0);
  pairing.AddScan(At(400.1));
  pairing.AddNode(13, 400.1);
  const NodeScanPairing::Ready ready = pairing.TakeReady();
  ASSERT_EQ(ready.paired.size(), 2u);
  EXPECT_EQ(ready.paired[0].first, 12);
  EXPECT_EQ(ready.paired[1].first, 13);
  EXPECT_EQ(pairing.lost(), 2u);
  // A step back within restart_jump (a log's own) is no restart: nothing dropped.
  pairing.AddNode(14, 400.3);
  EXPECT_FALSE(pairing.AddScan(At(399.6)).restarted);
  EXPECT_EQ(pairing.waiting(), 1u);
}

}  // namespace
}  // namespace sensor
}  // namespace lifelong_mapping
