// CARMEN log reader: FLASER / ROBOTLASER1 / ODOM fields, malformed lines (truncated, letters, NaN)
// as ParseErrors naming the line, .bz2 read like plain text, and the record counts of the real
// Intel and ACES logs when ../shared/datasets is there.
#include "lifelong_mapping/io/carmen_log.h"

#include <bzlib.h>
#include <gtest/gtest.h>

#include "test_data.h"
#include "temp_dir.h"
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace lifelong_mapping {
namespace io {
namespace {

using testing_data::DatasetPath;

std::string TempPath(const std::string& name) {
  return testing_files::TempFile("carmen_" + name);
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Writes `text` as bzip2, as `streams` concatenated streams (like pbzip2 does).
void WriteBz2(const std::string& path, const std::string& text, int streams = 1) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  const size_t chunk = (text.size() + streams - 1) / streams;
  for (int s = 0; s < streams; ++s) {
    int error = BZ_OK;
    BZFILE* bz = BZ2_bzWriteOpen(&error, f, 9, 0, 0);
    ASSERT_EQ(error, BZ_OK);
    const size_t begin = std::min(text.size(), s * chunk);
    const size_t n = std::min(chunk, text.size() - begin);
    BZ2_bzWrite(&error, bz, const_cast<char*>(text.data() + begin), static_cast<int>(n));
    ASSERT_EQ(error, BZ_OK);
    BZ2_bzWriteClose(&error, bz, 0, nullptr, nullptr);
    ASSERT_EQ(error, BZ_OK);
  }
  std::fclose(f);
}

std::string FlaserLine(int n, double stamp, double first_range = 1.0) {
  std::ostringstream s;
  s << "FLASER " << n;
  for (int i = 0; i < n; ++i) s << " " << first_range + 0.01 * i;
  // Laser 0.5 m ahead of the robot at odometry pose (1, 2, 0.5).
  s.precision(17);
  s << " " << 1.0 + 0.5 * std::cos(0.5) << " " << 2.0 + 0.5 * std::sin(0.5) << " 0.5 1.0 2.0 0.5 ";
  s.precision(6);
  s << std::fixed << stamp << " nohost 0.123";
  return s.str();
}

const char kOdomLine[] = "ODOM 1.000000 2.000000 0.300000 0.400000 0.050000 0.000000 976052857.337284 nohost 0.000000";

std::string RobotLaserLine(int n, int remissions) {
  std::ostringstream s;
  s << "ROBOTLASER1 0 -1.570796 3.141593 0.017453 81.900000 0.010000 0 " << n;
  for (int i = 0; i < n; ++i) s << " " << 2.0 + 0.01 * i;
  s << " " << remissions;
  for (int i = 0; i < remissions; ++i) s << " 0.5";
  s << " 1.220000 0.000000 0.000000 1.000000 0.000000 0.000000 0.1 0.2 0 0 0 1232658478.161285 zoidberg2 -0.055208";
  return s.str();
}

TEST(CarmenLog, ParsesFlaser) {
  CarmenLog log;
  EXPECT_TRUE(ParseCarmenLine(FlaserLine(180, 976052857.337916), "intel.clf", 5, &log));
  ASSERT_EQ(log.scans.size(), 1u);
  const sensor::LaserScan& scan = log.scans[0];
  EXPECT_DOUBLE_EQ(scan.stamp, 976052857.337916);
  ASSERT_EQ(scan.ranges.size(), 180u);
  EXPECT_FLOAT_EQ(scan.ranges[0], 1.0f);
  EXPECT_FLOAT_EQ(scan.ranges[179], 2.79f);
  EXPECT_NEAR(scan.angle_min, -M_PI / 2, 1e-6);
  EXPECT_NEAR(scan.angle_increment, M_PI / 180, 1e-7);
  EXPECT_FLOAT_EQ(scan.range_max, kCarmenMaxRange);
  EXPECT_EQ(scan.frame_id, "laser");
  EXPECT_TRUE(scan.has_odometry);
  EXPECT_DOUBLE_EQ(scan.odometry.x, 1.0);
  EXPECT_DOUBLE_EQ(scan.odometry.y, 2.0);
  EXPECT_DOUBLE_EQ(scan.odometry.theta, 0.5);
  EXPECT_NEAR(scan.sensor_pose.x, 0.5, 1e-12);
  EXPECT_NEAR(scan.sensor_pose.y, 0.0, 1e-12);
  EXPECT_NEAR(scan.sensor_pose.theta, 0.0, 1e-12);
}

TEST(CarmenLog, OddBeamCountsIncludeBothEnds) {
  CarmenLog log;
  ASSERT_TRUE(ParseCarmenLine(FlaserLine(361, 1.0), "csail.clf", 1, &log));
  EXPECT_NEAR(log.scans[0].angle_increment, M_PI / 360, 1e-7);
  ASSERT_TRUE(ParseCarmenLine(FlaserLine(181, 2.0), "csail.clf", 2, &log));
  EXPECT_NEAR(log.scans[1].angle_increment, M_PI / 180, 1e-7);
  EXPECT_NEAR(log.scans[1].angle_min + 180 * log.scans[1].angle_increment, M_PI / 2, 1e-6);
}

TEST(CarmenLog, ParsesOdom) {
  CarmenLog log;
  EXPECT_TRUE(ParseCarmenLine(kOdomLine, "intel.clf", 3, &log));
  ASSERT_EQ(log.odometry.size(), 1u);
  EXPECT_DOUBLE_EQ(log.odometry[0].stamp, 976052857.337284);
  EXPECT_DOUBLE_EQ(log.odometry[0].pose.x, 1.0);
  EXPECT_DOUBLE_EQ(log.odometry[0].pose.y, 2.0);
  EXPECT_DOUBLE_EQ(log.odometry[0].pose.theta, 0.3);
  EXPECT_DOUBLE_EQ(log.odometry[0].v, 0.4);
  EXPECT_DOUBLE_EQ(log.odometry[0].w, 0.05);
}

TEST(CarmenLog, ParsesRobotLaser) {
  CarmenLog log;
  EXPECT_TRUE(ParseCarmenLine(RobotLaserLine(181, 0), "clinic.clf", 1, &log));
  EXPECT_TRUE(ParseCarmenLine(RobotLaserLine(180, 3), "clinic.clf", 2, &log));
  ASSERT_EQ(log.scans.size(), 2u);
  const sensor::LaserScan& scan = log.scans[0];
  EXPECT_DOUBLE_EQ(scan.stamp, 1232658478.161285);
  EXPECT_EQ(scan.ranges.size(), 181u);
  EXPECT_NEAR(scan.angle_min, -1.570796, 1e-6);
  EXPECT_NEAR(scan.angle_increment, 0.017453, 1e-7);
  EXPECT_FLOAT_EQ(scan.range_max, 81.9f);
  EXPECT_DOUBLE_EQ(scan.odometry.x, 1.0);
  EXPECT_NEAR(scan.sensor_pose.x, 0.22, 1e-12);
  EXPECT_NEAR(scan.sensor_pose.y, 0.0, 1e-12);
  EXPECT_EQ(log.scans[1].ranges.size(), 180u);
}

TEST(CarmenLog, IgnoresOtherLines) {
  CarmenLog log;
  for (const char* line : {"PARAM robot_frontlaser_offset 0.0 nohost 0", "# FLASER num_readings [range_readings]",
                           "NEFF 12.5", "SYNC tag", "", "   ", "\r", "RLASER 3 1 2 3"}) {
    EXPECT_FALSE(ParseCarmenLine(line, "x.clf", 1, &log)) << line;
  }
  EXPECT_TRUE(log.scans.empty());
  EXPECT_TRUE(log.odometry.empty());
}

// Every malformed known line is a ParseError naming file:line, never a crash.
void ExpectParseError(const std::string& line, const std::string& expected_text = "") {
  CarmenLog log;
  try {
    ParseCarmenLine(line, "bad.clf", 42, &log);
    ADD_FAILURE() << "no ParseError for: " << line.substr(0, 80);
  } catch (const ParseError& error) {
    EXPECT_EQ(error.line(), 42u);
    EXPECT_EQ(error.file(), "bad.clf");
    EXPECT_NE(std::string(error.what()).find("bad.clf:42: "), std::string::npos) << error.what();
    if (!expected_text.empty()) {
      EXPECT_NE(std::string(error.what()).find(expected_text), std::string::npos) << error.what();
    }
  }
  EXPECT_TRUE(log.scans.empty());
  EXPECT_TRUE(log.odometry.empty());
}

TEST(CarmenLog, MalformedLinesThrowParseErrorNamingTheLine) {
  ExpectParseError("FLASER 180 1.0 1.0 1.0", "FLASER: expected 180 ranges, got 3");
  ExpectParseError("FLASER");
  ExpectParseError("FLASER abc 1.0");
  ExpectParseError("FLASER -3 1.0 2.0");
  ExpectParseError("FLASER 99999999999999999999 1.0");
  ExpectParseError("FLASER 0 1 2 3 4 5 6 7 nohost 9");
  std::string line = FlaserLine(180, 1.0);
  ExpectParseError(line + " extra");
  std::string letters = line;
  letters.replace(letters.find("1.01"), 4, "1.x1");
  ExpectParseError(letters, "'1.x1' is not a number");
  std::string nan = line;
  nan.replace(nan.find("1.01"), 4, "nan");
  ExpectParseError(nan, "not a finite number");
  ExpectParseError("ODOM 1 2 nan 0 0 0 5 nohost 6", "ODOM");
  ExpectParseError("ODOM 1 2 3 0 0 0 5 nohost");
  ExpectParseError("ODOM 1 2 3 0 0 0 five nohost 6", "ipc_timestamp");
  ExpectParseError("ROBOTLASER1 0 -1.57 3.14 0.0174 81.9 0.01 0 2 1.0 1.0 5 0.5");
  ExpectParseError(RobotLaserLine(181, 0) + " 7");
}

TEST(CarmenLog, EveryTruncationOfAValidLineIsRejectedCleanly) {
  for (const std::string& line : {FlaserLine(180, 976052857.5), RobotLaserLine(181, 2), std::string(kOdomLine)}) {
    const auto fields = SplitFields(line);
    // Cut after every field (and inside the first ones): all shorter lines are malformed.
    std::string prefix;
    for (size_t i = 0; i + 1 < fields.size(); ++i) {
      prefix += (i ? " " : "") + std::string(fields[i]);
      CarmenLog log;
      EXPECT_THROW(ParseCarmenLine(prefix, "cut.clf", 7, &log), ParseError) << prefix.substr(0, 60);
    }
    // Cut inside a field: after the message name and before the last field too few are left, an
    // error naming the line; in the last, a shorter one, which may parse (and a cut name is a
    // message type the reader skips).
    const size_t name_end = line.find(' '), last_field = line.rfind(' ') + 1;
    for (size_t cut = 0; cut < line.size(); cut += 7) {
      CarmenLog log;
      bool refused = false;
      try {
        ParseCarmenLine(line.substr(0, cut), "cut.clf", 7, &log);
      } catch (const ParseError& error) {
        EXPECT_EQ(error.line(), 7u);
        refused = true;
      }
      if (cut >= name_end && cut < last_field) {
        EXPECT_TRUE(refused) << "a line cut at " << cut << " was taken: " << line.substr(0, cut).substr(0, 60);
      }
    }
  }
}

std::string SyntheticLog() {
  std::ostringstream s;
  s << "# CARMEN log\nPARAM robot_frontlaser_offset 0.0 nohost 0\n";
  s << kOdomLine << "\n";
  s << FlaserLine(180, 100.5) << "\n";
  s << FlaserLine(180, 100.2) << "\n";  // out of time order on purpose: kept in file order
  s << "ODOM 1 2 3 0 0 0 5 nohost\n";    // line 6: malformed
  s << FlaserLine(180, 100.9, 2.0) << "\r\n";
  s << RobotLaserLine(180, 0) << "\n";
  s << kOdomLine;  // no final newline
  return s.str();
}

TEST(CarmenLog, ReadsAFileInFileOrderAndSkipsMalformedLines) {
  const std::string path = TempPath("log.clf");
  WriteText(path, SyntheticLog());
  const CarmenLog log = ReadCarmenLog(path);
  ASSERT_EQ(log.scans.size(), 4u);
  EXPECT_EQ(log.odometry.size(), 2u);
  EXPECT_DOUBLE_EQ(log.scans[0].stamp, 100.5);
  EXPECT_DOUBLE_EQ(log.scans[1].stamp, 100.2);
  EXPECT_DOUBLE_EQ(log.scans[2].stamp, 100.9);
  EXPECT_FLOAT_EQ(log.scans[2].ranges[0], 2.0f);
  EXPECT_EQ(log.skipped_lines, 1u);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find(path + ":6: ODOM"), std::string::npos) << log.warnings[0];

  CarmenReadOptions strict;
  strict.strict = true;
  try {
    ReadCarmenLog(path, strict);
    ADD_FAILURE() << "strict read accepted a malformed line";
  } catch (const ParseError& error) {
    EXPECT_EQ(error.line(), 6u);
  }
  CarmenReadOptions two;
  two.max_scans = 2;
  EXPECT_EQ(ReadCarmenLog(path, two).scans.size(), 2u);
  std::remove(path.c_str());
}

TEST(CarmenLog, Bz2IsReadLikePlainText) {
  const std::string plain = TempPath("plain.clf"), packed = TempPath("packed.clf.bz2"),
                    multi = TempPath("multi.clf.bz2");
  std::string text = SyntheticLog();
  for (int i = 0; i < 300; ++i) text += "\n" + FlaserLine(180, 200.0 + i);  // more than one read buffer
  WriteText(plain, text);
  WriteBz2(packed, text);
  WriteBz2(multi, text, 3);
  const CarmenLog a = ReadCarmenLog(plain), b = ReadCarmenLog(packed), c = ReadCarmenLog(multi);
  for (const CarmenLog* other : {&b, &c}) {
    ASSERT_EQ(a.scans.size(), other->scans.size());
    ASSERT_EQ(a.odometry.size(), other->odometry.size());
    EXPECT_EQ(a.skipped_lines, other->skipped_lines);
    for (size_t i = 0; i < a.scans.size(); ++i) {
      EXPECT_EQ(a.scans[i].stamp, other->scans[i].stamp);
      EXPECT_EQ(a.scans[i].ranges, other->scans[i].ranges);
    }
  }
  EXPECT_EQ(a.scans.size(), 304u);
  // A truncated .bz2 is an error, not a silently short log.
  std::ifstream in(packed, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  WriteText(packed, bytes.substr(0, bytes.size() / 2));
  EXPECT_THROW(ReadCarmenLog(packed), ParseError);
  EXPECT_THROW(ReadCarmenLog(TempPath("does-not-exist.clf")), ParseError);
  for (const std::string& p : {plain, packed, multi}) std::remove(p.c_str());
}

TEST(CarmenLog, RealIntelLog) {
  const std::string path = DatasetPath("intel-lab/intel.clf.bz2");
  LM_REQUIRE_FILE(path);
  CarmenReadOptions strict;
  strict.strict = true;
  const CarmenLog log = ReadCarmenLog(path, strict);
  EXPECT_EQ(log.scans.size(), 13631u);
  EXPECT_EQ(log.odometry.size(), 26915u);
  EXPECT_EQ(log.skipped_lines, 0u);
  ASSERT_FALSE(log.scans.empty());
  EXPECT_EQ(log.scans[0].ranges.size(), 180u);
  EXPECT_NEAR(log.scans.front().stamp, 976052857.338, 2e-3);
  EXPECT_NEAR(log.scans[0].sensor_pose.x, 0.0, 1e-9);  // Intel: laser at the robot's origin
}

TEST(CarmenLog, RealAcesLog) {
  const std::string path = DatasetPath("aces/aces.clf.bz2");
  LM_REQUIRE_FILE(path);
  const CarmenLog log = ReadCarmenLog(path);
  EXPECT_EQ(log.scans.size(), 7374u);
  EXPECT_EQ(log.odometry.size(), 7375u);
  EXPECT_EQ(log.skipped_lines, 0u);
}

TEST(CarmenLog, RealClinicRobotLaserLog) {
  const std::string path = DatasetPath("fr-clinic/fr-clinic_robotlaser.clf.bz2");
  LM_REQUIRE_FILE(path);
  const CarmenLog log = ReadCarmenLog(path);
  EXPECT_EQ(log.scans.size(), 6917u);
  EXPECT_EQ(log.skipped_lines, 0u);
  ASSERT_FALSE(log.scans.empty());
  EXPECT_FLOAT_EQ(log.scans[0].range_max, 81.9f);
}

}  // namespace
}  // namespace io
}  // namespace lifelong_mapping
