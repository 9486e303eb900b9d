// The CoreSLAM / BreezySLAM log reader: odometry from the wheel encoders, ranges, malformed lines.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "lifelong_mapping/io/coreslam_log.h"
#include "lifelong_mapping/io/parse_error.h"
#include "test_data.h"
#include "temp_dir.h"

namespace lifelong_mapping {
namespace io {
namespace {

// One log line: stamp (µs), an unused field, left and right ticks, 20 unused fields, 682 ranges (mm).
std::string Line(long stamp_us, long left, long right, int range_mm) {
  std::ostringstream out;
  out << stamp_us << " 0 " << left << " " << right;
  for (int i = 0; i < 20; ++i) out << " 0";
  for (int i = 0; i < 682; ++i) out << " " << (i % 10 == 0 ? 0 : range_mm);
  return out.str();
}

std::string WriteTemp(const std::string& text) {
  const std::string path = testing_files::TempFile("coreslam.dat");
  std::ofstream(path) << text;
  return path;
}

TEST(CoreSlamLog, IntegratesWheelOdometry) {
  // 2000 ticks = π rad of wheel rotation = 0.077 π m of travel for both wheels: straight ahead.
  // Then the right wheel alone turns: Δθ = r φ / (2 · half axle).
  const std::string path = WriteTemp(Line(1000000, 0, 0, 1500) + "\n" + Line(1100000, 2000, 2000, 1500) + "\n" +
                                     Line(1200000, 2000, 3000, 1500) + "\n");
  const std::vector<sensor::LaserScan> scans = ReadCoreSlamLog(path);
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_DOUBLE_EQ(scans[1].stamp, 1.1);
  EXPECT_NEAR(scans[1].odometry.x, 0.077 * M_PI, 1e-9);
  EXPECT_NEAR(scans[1].odometry.y, 0.0, 1e-12);
  const double dtheta = 0.5 * (1000 * M_PI / 2000 * 0.077) / 0.165;
  EXPECT_NEAR(scans[2].odometry.theta, dtheta, 1e-9);
  EXPECT_EQ(scans[0].ranges.size(), 682u);
  EXPECT_TRUE(std::isnan(scans[0].ranges[0]));  // 0 mm: no valid reading
  EXPECT_FLOAT_EQ(scans[0].ranges[1], 1.5f);
  EXPECT_NEAR(scans[0].angle_min, -120.0 * M_PI / 180, 1e-6);
  EXPECT_NEAR(scans[0].angle_min + 681 * scans[0].angle_increment, 120.0 * M_PI / 180, 1e-5);
  EXPECT_DOUBLE_EQ(scans[0].sensor_pose.x, 0.145);
  EXPECT_TRUE(scans[2].has_odometry);
}

TEST(CoreSlamLog, MalformedLinesNameTheLine) {
  const std::string good = Line(1000000, 0, 0, 1500);
  try {
    ReadCoreSlamLog(WriteTemp(good + "\n" + good.substr(0, 300) + "\n"));
    FAIL() << "no error for a truncated line";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos);
  }
  std::string letters = good;
  letters.replace(letters.find(" 1500"), 5, " 15x0");
  try {
    ReadCoreSlamLog(WriteTemp(good + "\n" + good + "\n" + letters + "\n"));
    FAIL() << "no error for letters in a range";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
  }
  // The real logs' trailing field is accepted; two records run together on one line are not.
  EXPECT_EQ(ReadCoreSlamLog(WriteTemp(good + " 0\n")).size(), 1u);
  try {
    ReadCoreSlamLog(WriteTemp(good + "\n" + good + " " + good + "\n"));
    FAIL() << "no error for two records on one line";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2u);
  }
  EXPECT_THROW(ReadCoreSlamLog("/nonexistent/exp1.dat"), ParseError);
}

TEST(CoreSlamLog, ReadsTheRealMinesLog) {
  const std::string path = testing_data::DatasetPath("coreslam-mines-paristech/exp1.dat");
  LM_REQUIRE_FILE(path);
  const std::vector<sensor::LaserScan> scans = ReadCoreSlamLog(path);
  EXPECT_EQ(scans.size(), 756u);
  double path_length = 0.0;
  for (size_t i = 1; i < scans.size(); ++i) {
    path_length += (scans[i].odometry.translation() - scans[i - 1].odometry.translation()).norm();
  }
  EXPECT_GT(path_length, 5.0);
  EXPECT_NEAR(scans.back().stamp - scans.front().stamp, 74.6, 0.5);
}

}  // namespace
}  // namespace io
}  // namespace lifelong_mapping
