// Tests of the MRPT rawlog reader on the datasets shipped by mrpt-common and in ../shared/datasets.
#ifdef LM_HAVE_MRPT

#include "lifelong_mapping/mrpt/rawlog_reader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "test_data.h"
#include "temp_dir.h"

namespace lifelong_mapping {
namespace io {
namespace {

const char kSenaLog[] = "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";

std::string UalLog() {
  return testing_data::DatasetPath("ual-almeria-2d-laser-odometry/ual_dataset_2014_05_23_2dlaser_odo.rawlog");
}

std::string TempPath(const std::string& name) {
  return testing_files::TempFile("rawlog_reader_" + name);
}

double PathLength(const RawlogData& data) {
  double length = 0.0;
  for (size_t i = 1; i < data.scans.size(); ++i) {
    length += (data.scans[i].odometry.translation() - data.scans[i - 1].odometry.translation()).norm();
  }
  return length;
}

void ExpectThrowsNaming(const std::string& path) {
  try {
    ReadRawlog(path);
    FAIL() << "no exception for " << path;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(RawlogReaderTest, ReadsSensoryFrameLogWithIntegratedActions) {
  LM_REQUIRE_INSTALLED(kSenaLog);
  const RawlogData data = ReadRawlog(kSenaLog);
  // 449 objects: a first sensory frame without an action, then 224 action/sensory-frame pairs.
  // `rawlog-edit --info` reports 224 scans because MRPT's pair reader drops that first frame; we keep it.
  ASSERT_EQ(data.scans.size(), 225u);
  EXPECT_EQ(data.odometry.size(), 224u);
  EXPECT_GT(PathLength(data), 10.0);
  for (size_t i = 0; i < data.scans.size(); ++i) {
    const sensor::LaserScan& s = data.scans[i];
    ASSERT_TRUE(s.has_odometry);
    EXPECT_TRUE(std::isfinite(s.range_max));
    EXPECT_GT(s.range_max, 0.0f);
    EXPECT_GT(s.angle_increment, 0.0f);
    EXPECT_EQ(ValidateScan(s), "") << "scan " << i;
    if (i > 0) {
      EXPECT_GE(s.stamp, data.scans[i - 1].stamp) << "scan " << i;
    }
  }
  EXPECT_NEAR(data.scans.front().stamp, 1137834225.97, 1.0);
}

TEST(RawlogReaderTest, MaxScansStopsEarly) {
  LM_REQUIRE_INSTALLED(kSenaLog);
  EXPECT_EQ(ReadRawlog(kSenaLog, 10).scans.size(), 10u);
}

TEST(RawlogReaderTest, ReadsOldObservationLogWithOdometry) {
  LM_REQUIRE_FILE(UalLog());
  const RawlogData data = ReadRawlog(UalLog());
  // `rawlog-edit --info`: SICK_FRONT_OBS 3318 scans, ODOMETRY 15351 readings.
  EXPECT_EQ(data.scans.size(), 3318u);
  EXPECT_EQ(data.odometry.size(), 15351u);
  EXPECT_GT(PathLength(data), 10.0);
  for (size_t i = 1; i < data.scans.size(); ++i) ASSERT_GE(data.scans[i].stamp, data.scans[i - 1].stamp);
}

TEST(RawlogReaderTest, MissingFileThrowsWithItsName) { ExpectThrowsNaming(TempPath("does_not_exist.rawlog")); }

TEST(RawlogReaderTest, GarbageFileThrowsWithItsName) {
  const std::string path = TempPath("garbage.rawlog");
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>((i * 7919 + 13) % 251));
  }
  ExpectThrowsNaming(path);
  std::remove(path.c_str());
}

TEST(RawlogReaderTest, TextFileThrowsWithItsName) {
  const std::string path = TempPath("text.rawlog");
  {
    std::ofstream out(path);
    out << "FLASER 3 1.0 2.0 3.0 0 0 0 0 0 0 0 0 0 0\n";
  }
  ExpectThrowsNaming(path);
  std::remove(path.c_str());
}

// A rawlog cut short (a copy interrupted) names the object it ends in, as truncated.
TEST(RawlogReaderTest, ATruncatedLogIsCalledTruncated) {
  LM_REQUIRE_INSTALLED(kSenaLog);
  const std::string path = TempPath("cut.rawlog");
  {
    std::ifstream in(kSenaLog, std::ios::binary);
    std::ofstream out(path, std::ios::binary);
    std::string head(100000, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    out.write(head.data(), in.gcount());
  }
  try {
    ReadRawlog(path);
    ADD_FAILURE() << "read a rawlog cut at 100,000 bytes";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated: the file ends inside object #"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace io
}  // namespace lifelong_mapping

#endif  // LM_HAVE_MRPT
