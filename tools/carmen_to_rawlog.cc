// carmen_to_rawlog: converts a CARMEN laser log into an observation-only MRPT rawlog (one
// CObservationOdometry and one CObservation2DRangeScan per scan, in file order) that keeps the
// ORIGINAL timestamps, so MRPT's own tools (icp-slam, the baseline of docs/data_tools.md) can run on
// the benchmark logs and their output can be matched to the relations by stamp. MRPT 2.5.8's
// carmen2rawlog stamps with the conversion time instead.
//
//   carmen_to_rawlog INPUT.clf[.bz2] OUTPUT.rawlog [--max-scans N] [--stamps STAMPS.txt]
#include <mrpt/core/Clock.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/serialization/CArchive.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping/io/part_file.h"
#include "tool_arguments.h"

namespace lifelong_mapping {
namespace {

constexpr char kUsage[] =
    "usage: carmen_to_rawlog INPUT.clf[.bz2] OUTPUT.rawlog [--max-scans N] [--stamps STAMPS.txt]\n"
    "  Writes CObservationOdometry (label ODOMETRY) + CObservation2DRangeScan (label LASER) per scan,\n"
    "  in file order, stamped with the log's original timestamps. OUTPUT ending in .gz is compressed.\n"
    "  --stamps writes the stamp (%.6f) of every written scan, one a line, in rawlog order.\n";

// MRPT's rays are symmetric about the sensor's x axis (-aperture/2 .. +aperture/2); a CARMEN scan
// whose first beam is not at -(n-1)*increment/2 (even beam counts) gets that offset in the yaw.
mrpt::obs::CObservation2DRangeScan::Ptr ToMrptScan(const sensor::LaserScan& scan) {
  auto obs = std::make_shared<mrpt::obs::CObservation2DRangeScan>();
  const size_t n = scan.ranges.size();
  obs->sensorLabel = "LASER";
  obs->timestamp = mrpt::Clock::fromDouble(scan.stamp);
  obs->aperture = scan.angle_increment * static_cast<float>(n > 0 ? n - 1 : 0);
  obs->rightToLeft = true;
  obs->maxRange = scan.range_max;
  obs->stdError = 0.01f;
  obs->beamAperture = scan.angle_increment;
  const double yaw_offset = scan.angle_min + 0.5 * obs->aperture;
  obs->sensorPose = mrpt::poses::CPose3D(scan.sensor_pose.x, scan.sensor_pose.y, 0.0,
                                         scan.sensor_pose.theta + yaw_offset, 0.0, 0.0);
  obs->resizeScan(n);
  for (size_t i = 0; i < n; ++i) {
    const float r = scan.ranges[i];
    const bool valid = std::isfinite(r) && r > scan.range_min && r < scan.range_max;
    obs->setScanRange(i, valid ? r : scan.range_max);
    obs->setScanRangeValidity(i, valid);
  }
  return obs;
}

mrpt::obs::CObservationOdometry::Ptr ToMrptOdometry(const sensor::LaserScan& scan) {
  auto obs = std::make_shared<mrpt::obs::CObservationOdometry>();
  obs->sensorLabel = "ODOMETRY";
  obs->timestamp = mrpt::Clock::fromDouble(scan.stamp);
  obs->odometry = mrpt::poses::CPose2D(scan.odometry.x, scan.odometry.y, scan.odometry.theta);
  return obs;
}

int Main(int argc, char** argv) {
  std::vector<std::string> positional;
  size_t max_scans = 0;
  std::string stamps_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if ((arg == "--max-scans" || arg == "--stamps") && i + 1 >= argc) {
      std::fprintf(stderr, "carmen_to_rawlog: %s needs a value\n%s", arg.c_str(), kUsage);
      return 1;
    } else if (arg == "--max-scans") {
      char* end = nullptr;
      const long long n = std::strtoll(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || n < 0) {
        std::fprintf(stderr, "carmen_to_rawlog: --max-scans needs a non-negative integer\n%s", kUsage);
        return 1;
      }
      max_scans = static_cast<size_t>(n);
    } else if (arg == "--stamps") {
      stamps_path = argv[++i];
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "carmen_to_rawlog: unknown option '%s'\n%s", arg.c_str(), kUsage);
      return 1;
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) {
    std::fputs(kUsage, stderr);
    return 1;
  }
  const std::string& input = positional[0];
  const std::string& output = positional[1];
  if (tools::SameFile(input, output)) {
    std::fprintf(stderr, "carmen_to_rawlog: the output %s is the input: refused, it would be overwritten\n", output.c_str());
    return 1;
  }
  if (!stamps_path.empty() && (tools::SameFile(stamps_path, input) || tools::SameFile(stamps_path, output))) {
    std::fprintf(stderr, "carmen_to_rawlog: --stamps %s is the %s: refused, it would be overwritten\n", stamps_path.c_str(),
                 tools::SameFile(stamps_path, input) ? "input" : "output");
    return 1;
  }

  io::CarmenLog log;
  try {
    io::CarmenReadOptions options;
    options.max_scans = max_scans;
    log = io::ReadCarmenLog(input, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "carmen_to_rawlog: %s\n", e.what());
    return 2;
  }
  for (const std::string& w : log.warnings) std::fprintf(stderr, "carmen_to_rawlog: warning: %s\n", w.c_str());
  if (log.scans.empty()) {
    std::fprintf(stderr, "carmen_to_rawlog: '%s' holds no FLASER/ROBOTLASER1 scans\n", input.c_str());
    return 2;
  }
  size_t written = 0, skipped = 0;
  for (const sensor::LaserScan& scan : log.scans) skipped += !sensor::ValidateScan(scan).empty();
  if (skipped == log.scans.size()) {
    std::fprintf(stderr, "carmen_to_rawlog: none of the %zu scans in '%s' is valid (%s); '%s' not written\n",
                 log.scans.size(), input.c_str(), sensor::ValidateScan(log.scans.front()).c_str(), output.c_str());
    return 2;
  }
  // Both files are written as OUTPUT.part / STAMPS.part and renamed once complete: a failure (or
  // a kill) midway leaves whatever was there before, never a half-written file.
  io::PartFile part(output);
  std::unique_ptr<io::PartFile> stamps_part = stamps_path.empty() ? nullptr : std::make_unique<io::PartFile>(stamps_path);
  std::FILE* stamps = nullptr;
  try {
    const bool gz = output.size() > 3 && output.compare(output.size() - 3, 3, ".gz") == 0;
    mrpt::io::CFileGZOutputStream out;
    if (!out.open(part.path(), gz ? 1 : 0)) throw std::runtime_error("cannot open " + part.path() + " for writing");
    auto archive = mrpt::serialization::archiveFrom(out);
    if (stamps_part && !(stamps = std::fopen(stamps_part->path().c_str(), "w"))) {
      throw std::runtime_error("cannot open '" + stamps_part->path() + "' for writing");
    }
    for (const sensor::LaserScan& scan : log.scans) {
      if (!sensor::ValidateScan(scan).empty()) continue;
      archive << *ToMrptOdometry(scan) << *ToMrptScan(scan);
      if (stamps) std::fprintf(stamps, "%.6f\n", scan.stamp);
      ++written;
    }
    out.close();
    std::FILE* done = stamps;
    stamps = nullptr;
    if (done && std::fclose(done) != 0) throw std::runtime_error("cannot write '" + stamps_part->path() + "'");
    part.Commit();
    if (stamps_part) stamps_part->Commit();
  } catch (const std::exception& e) {
    if (stamps) std::fclose(stamps);  // the parts go with their PartFiles: only the files of this run
    std::fprintf(stderr, "carmen_to_rawlog: cannot write '%s': %s\n", output.c_str(), e.what());
    return 2;
  }
  std::fprintf(stderr, "wrote %s: %zu scans + %zu odometry observations (original stamps, file order); "
                       "skipped %zu malformed lines, %zu invalid scans\n",
               output.c_str(), written, written, log.skipped_lines, skipped);
  return 0;
}

}  // namespace
}  // namespace lifelong_mapping

int main(int argc, char** argv) { return lifelong_mapping::Main(argc, argv); }
