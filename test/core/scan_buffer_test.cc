// ScanBuffer: scans wait for their graph node in stamp order; a log's own step back in time keeps
// every scan findable (the first 3,000 scans of the real Intel log, taken as keyframes in file
// order some scans late), a larger jump back is a restart, and the capacity drops the oldest.
// NodeScanPairing over it: nodes lost, and nodes given up at a restart (below).
#include <gtest/gtest.h>

#include <vector>

#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping/sensor/node_scan_pairing.h"
#include "lifelong_mapping/sensor/scan_buffer.h"
#include "test_data.h"

namespace lifelong_mapping {
namespace sensor {
namespace {

LaserScan At(double stamp) {
  LaserScan scan;
  scan.stamp = stamp;
  scan.ranges = {1.0f};
  return scan;
}

TEST(ScanBuffer, AScanSteppingBackStaysFindableAfterNewerOnesAreTaken) {
  ScanBuffer buffer(100);
  for (double t : {10.0, 10.1, 10.2, 9.7, 10.3}) EXPECT_TRUE(buffer.Add(At(t))) << t;
  // Keyframes in arrival order: 10.2 first, then the scan that stepped back to 9.7.
  ASSERT_TRUE(buffer.Take(10.2));
  const auto back = buffer.Take(9.7);
  ASSERT_TRUE(back);
  EXPECT_DOUBLE_EQ(back->stamp, 9.7);
  EXPECT_FALSE(buffer.Take(9.7));  // taken once
  EXPECT_EQ(buffer.size(), 3u);     // 10.0, 10.1, 10.3
  // A stamp newer than every scan may still arrive; an old one never will.
  EXPECT_FALSE(buffer.Take(10.5));
  EXPECT_TRUE(buffer.Pending(10.5));
  EXPECT_FALSE(buffer.Take(9.0));
  EXPECT_FALSE(buffer.Pending(9.0));
  // Taking a scan drops those more than the restart jump older: no later node can match them.
  EXPECT_TRUE(buffer.Add(At(11.2)));
  ASSERT_TRUE(buffer.Take(11.2));
  EXPECT_EQ(buffer.size(), 1u);  // 10.3 stays (within 1 s), 10.0 and 10.1 go
  EXPECT_TRUE(buffer.Take(10.3));
}

TEST(ScanBuffer, AJumpBackBeyondTheJitterIsARestartAndTheCapacityDropsTheOldest) {
  ScanBuffer buffer(3);
  for (double t : {100.0, 100.1, 100.2, 100.3, 100.4}) buffer.Add(At(t));
  EXPECT_EQ(buffer.size(), 3u);
  EXPECT_FALSE(buffer.Take(100.1));  // dropped by the capacity
  EXPECT_TRUE(buffer.Take(100.4));
  EXPECT_FALSE(buffer.Add(At(3.0)));  // the bag played again
  EXPECT_EQ(buffer.size(), 1u);
  EXPECT_TRUE(buffer.Take(3.0));
  EXPECT_THROW(ScanBuffer(0), std::invalid_argument);
  EXPECT_THROW(ScanBuffer(10, -1.0), std::invalid_argument);
}

// The Intel log in file order (the order the bags and the SLAM node keep), every 5th scan a
// keyframe whose graph node arrives 20 scans later: each keyframe's scan is found, across the
// log's steps back in time.
TEST(ScanBuffer, EveryKeyframeOfTheRealIntelLogIsFoundAcrossItsStepsBack) {
  const std::string path = testing_data::DatasetPath("intel-lab/intel.clf.bz2");
  LM_REQUIRE_FILE(path);
  io::CarmenReadOptions options;
  options.max_scans = 3000;
  const std::vector<LaserScan> scans = io::ReadCarmenLog(path, options).scans;
  ASSERT_EQ(scans.size(), 3000u);
  size_t steps_back = 0;
  for (size_t i = 1; i < scans.size(); ++i) steps_back += scans[i].stamp < scans[i - 1].stamp;
  ASSERT_GT(steps_back, 20u) << "the sample holds too few steps back to test anything";
  ScanBuffer buffer(2000);
  std::vector<double> keyframes;
  size_t next = 0, found = 0;
  for (size_t i = 0; i < scans.size(); ++i) {
    EXPECT_TRUE(buffer.Add(scans[i])) << "scan " << i << " taken for a restart";
    if (i % 5 == 0) keyframes.push_back(scans[i].stamp);
    for (; next < keyframes.size() && (i >= 5 * next + 20 || i + 1 == scans.size()); ++next) {
      const auto scan = buffer.Take(keyframes[next]);
      EXPECT_TRUE(scan) << "keyframe " << next << " at " << keyframes[next] << " lost";
      found += scan.has_value();
    }
  }
  EXPECT_EQ(found, keyframes.size());
  std::printf("[          ] %zu scans, %zu steps back, %zu keyframes, all found\n", scans.size(), steps_back, found);
}

// NodeScanPairing, over the buffer: a node waits for its scan, a node whose scan the stream has
// passed is lost, and after a restart of the data (a clock step back, a bag played again) the
// nodes of the old clock that waited for scans the restart emptied are given up, so that the new
// clock's nodes pair at once instead of waiting until that clock catches up.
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
