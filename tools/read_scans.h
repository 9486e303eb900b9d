// The laser scans (with odometry) of any log the tools take: a rosbag (/scan + TF), a CARMEN log
// (plain or .bz2), an MRPT rawlog (when built with libmrpt-obs-dev) or a CoreSLAM .dat file.
#ifndef LIFELONG_MAPPING_TOOLS_READ_SCANS_H_
#define LIFELONG_MAPPING_TOOLS_READ_SCANS_H_

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping/io/coreslam_log.h"
#include "lifelong_mapping/sensor/laser_scan.h"
#include "lifelong_mapping_ros/bag_scan_reader.h"
#ifdef LM_HAVE_MRPT
#include "lifelong_mapping/mrpt/rawlog_reader.h"
#endif

namespace lifelong_mapping {
namespace tools {

inline bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

enum class LogKind { kBag, kCoreSlam, kRawlog, kCarmen };

// Which reader takes `input`, by its name (extensions in any case: LOG.CLF is a CARMEN log too).
// Throws std::runtime_error for a name no reader of this build takes: the tools check every log
// with it before their work starts, not when they come to that log.
inline LogKind KindOfLog(const std::string& input) {
  std::string name = input;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (EndsWith(name, ".bag")) return LogKind::kBag;
  if (EndsWith(name, ".dat")) return LogKind::kCoreSlam;
  if (EndsWith(name, ".rawlog") || EndsWith(name, ".rawlog.gz")) {  // MRPT reads gzip itself
#ifdef LM_HAVE_MRPT
    return LogKind::kRawlog;
#else
    throw std::runtime_error("this build has no MRPT (libmrpt-obs-dev) to read " + input);
#endif
  }
  for (const char* suffix : {".clf", ".log", ".gfs", ".txt"}) {  // plain or bzip2 (ReadCarmenLog tells them apart)
    if (EndsWith(name, suffix) || EndsWith(name, std::string(suffix) + ".bz2")) return LogKind::kCarmen;
  }
  throw std::runtime_error(input + ": unknown kind of log; the tools read .bag, CARMEN .clf, .log, .gfs or .txt " +
                           "(plain or .bz2), MRPT .rawlog (or .rawlog.gz) and CoreSLAM .dat");
}

// At most `max_scans` scans (0: all), in file order; warnings about skipped lines are appended.
// Throws std::runtime_error for an unreadable file or a format this build cannot read.
inline std::vector<sensor::LaserScan> ReadScans(const std::string& input, size_t max_scans,
                                                std::vector<std::string>* warnings) {
  std::vector<sensor::LaserScan> scans;
  if (std::filesystem::is_directory(input)) throw std::runtime_error(input + " is a folder, not a log");
  if (!std::filesystem::exists(input)) throw std::runtime_error("no such file: " + input);
  switch (KindOfLog(input)) {
    case LogKind::kBag: {
      ros_conversions::BagScanReaderOptions reader;
      reader.max_scans = max_scans;
      scans = ros_conversions::ReadBagScans(input, reader, warnings);
      break;
    }
    case LogKind::kCoreSlam:
      scans = io::ReadCoreSlamLog(input);
      if (max_scans && scans.size() > max_scans) scans.resize(max_scans);
      break;
    case LogKind::kRawlog: {
#ifdef LM_HAVE_MRPT
      io::RawlogData log = io::ReadRawlog(input, max_scans);
      scans = std::move(log.scans);
      warnings->insert(warnings->end(), log.warnings.begin(), log.warnings.end());
#endif
      break;
    }
    case LogKind::kCarmen: {
      io::CarmenReadOptions reader;
      reader.max_scans = max_scans;
      io::CarmenLog log = io::ReadCarmenLog(input, reader);
      scans = std::move(log.scans);
      warnings->insert(warnings->end(), log.warnings.begin(), log.warnings.end());
      break;
    }
  }
  return scans;
}

}  // namespace tools
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TOOLS_READ_SCANS_H_
