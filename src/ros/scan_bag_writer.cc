#include "lifelong_mapping_ros/scan_bag_writer.h"

#include <nav_msgs/Odometry.h>
#include <ros/message_traits.h>
#include <rosbag/bag.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "lifelong_mapping/io/part_file.h"
#include "lifelong_mapping_ros/conversions.h"

namespace lifelong_mapping {
namespace ros_conversions {

// Returns false (after printing why) on a usage error.
bool ParseConverterArgs(int argc, char** argv, const char* tool, const char* usage, bool allow_strict,
                        ConverterArgs* options) {
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(usage, stdout);
      std::exit(0);
    } else if (arg == "--max-scans") {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      const long long n = std::strtoll(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || n < 0) {
        std::fprintf(stderr, "%s: --max-scans needs a non-negative integer, got '%s'\n", tool, argv[i]);
        return false;
      }
      options->max_scans = static_cast<size_t>(n);
    } else if (arg == "--lz4") {
      options->lz4 = true;
    } else if (allow_strict && arg == "--strict") {
      options->strict = true;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "%s: unknown option '%s'\n", tool, arg.c_str());
      return false;
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) return false;
  options->input = positional[0];
  options->output = positional[1];
  std::error_code error;
  if (std::filesystem::equivalent(options->input, options->output, error)) {
    std::fprintf(stderr, "%s: the output %s is the input: refused, it would be overwritten\n", tool,
                 options->output.c_str());
    return false;
  }
  return true;
}

namespace {

// A connection header that makes `rosbag play` re-publish the topic latched (as tf_static is live).
template <class M>
boost::shared_ptr<ros::M_string> LatchedConnectionHeader(const std::string& topic, const std::string& caller_id) {
  auto header = boost::make_shared<ros::M_string>();
  (*header)["topic"] = topic;
  (*header)["type"] = ros::message_traits::datatype<M>();
  (*header)["md5sum"] = ros::message_traits::md5sum<M>();
  (*header)["message_definition"] = ros::message_traits::definition<M>();
  (*header)["callerid"] = caller_id;
  (*header)["latching"] = "1";
  return header;
}

geometry_msgs::TransformStamped MakeTransform(double stamp, const std::string& parent, const std::string& child,
                                              const geometry::Pose2& pose) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ToRosTime(stamp);
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform = ToTransform(pose);
  return t;
}

// Empty for a scan the bag can hold as it is.
std::string WhyNotWritten(const sensor::LaserScan& scan) {
  const std::string invalid = sensor::ValidateScan(scan);
  if (!invalid.empty()) return invalid;
  // ros::Time holds (0, 2^32) s: a stamp beyond would be clamped there, silently changed.
  if (!(scan.stamp > 0.0 && scan.stamp < static_cast<double>(std::numeric_limits<uint32_t>::max()))) {
    return "the stamp lies outside ROS time (0 to 4294967295 s)";
  }
  return "";
}

}  // namespace

// Writes the scans in the given order. Record times never go backwards (max(stamp, previous + 1 us),
// per message), so playback order equals this order even where the log's stamps step back. The
// bag is written beside the output as OUTPUT.part and renamed when complete: a failure midway
// leaves no truncated bag under the output's name.
int WriteScanBag(const std::vector<sensor::LaserScan>& scans, const ConverterArgs& options, const std::string& tool,
                 size_t* skipped_scans) {
  io::PartFile part(options.output);  // removed however this function fails
  rosbag::Bag bag;
  bag.open(part.path(), rosbag::bagmode::Write);
  bag.setCompression(options.lz4 ? rosbag::compression::LZ4 : rosbag::compression::Uncompressed);
  ros::Time last_record(0, 0);
  const ros::Duration tick(0, 1000);
  auto record_time = [&](double stamp) {
    ros::Time t = ToRosTime(stamp);
    if (!last_record.isZero() && t <= last_record) t = last_record + tick;
    last_record = t;
    return t;
  };
  bool wrote_static = false;
  size_t written = 0, next_report = 1;
  size_t backwards = 0, sensor_pose_changes = 0;
  double previous_stamp = -1.0;
  geometry::Pose2 static_pose;
  for (size_t i = 0; i < scans.size(); ++i) {
    const sensor::LaserScan& scan = scans[i];
    const std::string why = WhyNotWritten(scan);
    if (!why.empty()) {
      ++*skipped_scans;
      if (*skipped_scans <= 5) std::fprintf(stderr, "skipping scan %zu (stamp %.6f): %s\n", i, scan.stamp, why.c_str());
      continue;
    }
    if (previous_stamp >= 0.0 && scan.stamp < previous_stamp) ++backwards;
    previous_stamp = scan.stamp;
    if (!wrote_static) {
      static_pose = scan.sensor_pose;
      tf2_msgs::TFMessage tf_static;
      tf_static.transforms.push_back(MakeTransform(scan.stamp, "base_link", "laser", scan.sensor_pose));
      bag.write("/tf_static", record_time(scan.stamp), tf_static, LatchedConnectionHeader<tf2_msgs::TFMessage>("/tf_static", "/" + tool));
      wrote_static = true;
    } else if ((scan.sensor_pose.translation() - static_pose.translation()).norm() > 1e-3 ||
               std::abs(geometry::NormalizeAngle(scan.sensor_pose.theta - static_pose.theta)) > 1e-3) {
      ++sensor_pose_changes;
    }
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(MakeTransform(scan.stamp, "odom", "base_link", scan.odometry));
    bag.write("/tf", record_time(scan.stamp), tf);
    bag.write("/odom", record_time(scan.stamp),
              ToOdometryMsg(scan.stamp, scan.odometry, 0.0, 0.0, "odom", "base_link"));
    bag.write("/scan", record_time(scan.stamp), ToLaserScanMsg(scan, "laser"));
    ++written;
    if (scans.size() >= 1000 && (i + 1) * 10 >= next_report * scans.size()) {
      std::fprintf(stderr, "  %3zu%%  %zu / %zu scans\n", (i + 1) * 100 / scans.size(), i + 1, scans.size());
      while ((i + 1) * 10 >= next_report * scans.size()) ++next_report;
    }
  }
  bag.close();
  if (written == 0) return 0;  // nothing to keep: no bag of only a header
  part.Commit();
  if (backwards > 0) {
    std::fprintf(stderr, "note: %zu scans have a stamp before the previous scan's; kept in file order "
                         "(record time = max(stamp, previous record time + 1 us))\n", backwards);
  }
  if (sensor_pose_changes > 0) {
    std::fprintf(stderr, "warning: %zu scans have a laser pose differing from the first scan's by more than "
                         "1 mm / 1 mrad; /tf_static holds the first one\n", sensor_pose_changes);
  }
  return static_cast<int>(written);
}

int WriteScanBagAndReport(const std::vector<sensor::LaserScan>& scans, const ConverterArgs& options,
                          const std::string& tool, const std::string& what_scans, const std::string& log_note) {
  if (scans.empty()) {
    std::fprintf(stderr, "%s: '%s' holds no %s\n", tool.c_str(), options.input.c_str(), what_scans.c_str());
    return 2;
  }
  size_t skipped = 0;
  int written = 0;
  try {
    written = WriteScanBag(scans, options, tool, &skipped);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: cannot write '%s': %s\n", tool.c_str(), options.output.c_str(), e.what());
    return 2;
  }
  if (written == 0) {
    std::fprintf(stderr, "%s: none of the %zu %s in '%s' is valid (reasons above); '%s' not written\n", tool.c_str(),
                 scans.size(), what_scans.c_str(), options.input.c_str(), options.output.c_str());
    return 2;
  }
  double first = std::numeric_limits<double>::infinity(), last = -first;
  for (const auto& s : scans) {
    if (!WhyNotWritten(s).empty()) continue;  // the span of what was written
    first = std::min(first, s.stamp);
    last = std::max(last, s.stamp);
  }
  std::fprintf(stderr,
               "wrote %s: %d scans, %d odometry messages, %d tf, 1 tf_static; %.1f s of log (%.6f .. %.6f); "
               "skipped %zu invalid scans; %s\n",
               options.output.c_str(), written, written, written, last - first, first, last, skipped, log_note.c_str());
  return 0;
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
