// rawlog_to_bag: converts an MRPT rawlog (2D laser + odometry) into a rosbag that the nodes can play:
// /scan (sensor_msgs/LaserScan, frame "laser"), /odom (nav_msgs/Odometry odom -> base_link, one per
// scan), /tf (odom -> base_link at each scan's own stamp) and /tf_static (base_link -> laser, latched).
// Header stamps are the log's original ones; see docs/data_tools.md for the record-time rule.
//
//   rawlog_to_bag INPUT.rawlog OUTPUT.bag [--max-scans N] [--lz4]
#include <rosbag/bag.h>
#include <ros/message_traits.h>
#include <sensor_msgs/LaserScan.h>
#include <nav_msgs/Odometry.h>
#include <tf2_msgs/TFMessage.h>

#include <boost/make_shared.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "lifelong_mapping/mrpt/rawlog_reader.h"
#include "lifelong_mapping/ros/conversions.h"

namespace lifelong_mapping {
namespace {

constexpr char kUsage[] =
    "usage: rawlog_to_bag INPUT.rawlog OUTPUT.bag [--max-scans N] [--lz4]\n"
    "  Writes /scan, /odom, /tf (odom->base_link per scan) and /tf_static (base_link->laser, latched)\n"
    "  with the log's original stamps. --max-scans N stops after N scans; --lz4 compresses the bag.\n";

struct Options {
  std::string input;
  std::string output;
  size_t max_scans = 0;
  bool lz4 = false;
};

// Returns false (after printing why) on a usage error.
bool ParseArgs(int argc, char** argv, Options* options) {
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (arg == "--max-scans") {
      if (i + 1 >= argc) return false;
      char* end = nullptr;
      const long long n = std::strtoll(argv[++i], &end, 10);
      if (*end != '\0' || n < 0) {
        std::fprintf(stderr, "rawlog_to_bag: --max-scans needs a non-negative integer, got '%s'\n", argv[i]);
        return false;
      }
      options->max_scans = static_cast<size_t>(n);
    } else if (arg == "--lz4") {
      options->lz4 = true;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "rawlog_to_bag: unknown option '%s'\n", arg.c_str());
      return false;
    } else {
      positional.push_back(arg);
    }
  }
  if (positional.size() != 2) return false;
  options->input = positional[0];
  options->output = positional[1];
  return true;
}

// A connection header that makes `rosbag play` re-publish the topic latched (as tf_static is live).
template <class M>
boost::shared_ptr<ros::M_string> LatchedConnectionHeader(const std::string& topic) {
  auto header = boost::make_shared<ros::M_string>();
  (*header)["topic"] = topic;
  (*header)["type"] = ros::message_traits::datatype<M>();
  (*header)["md5sum"] = ros::message_traits::md5sum<M>();
  (*header)["message_definition"] = ros::message_traits::definition<M>();
  (*header)["callerid"] = "/rawlog_to_bag";
  (*header)["latching"] = "1";
  return header;
}

geometry_msgs::TransformStamped MakeTransform(double stamp, const std::string& parent, const std::string& child,
                                              const geometry::Pose2& pose) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros_conversions::ToRosTime(stamp);
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform = ros_conversions::ToTransform(pose);
  return t;
}

// Writes the scans in the given order. Record times never go backwards (max(stamp, previous + 1 us),
// per message), so playback order equals this order even where the log's stamps step back.
int WriteBag(const std::vector<sensor::LaserScan>& scans, const Options& options, size_t* skipped_scans) {
  rosbag::Bag bag;
  bag.open(options.output, rosbag::bagmode::Write);
  bag.setCompression(options.lz4 ? rosbag::compression::LZ4 : rosbag::compression::Uncompressed);
  ros::Time last_record(0, 0);
  const ros::Duration tick(0, 1000);
  auto record_time = [&](double stamp) {
    ros::Time t = ros_conversions::ToRosTime(stamp);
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
    const std::string why = sensor::ValidateScan(scan);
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
      bag.write("/tf_static", record_time(scan.stamp), tf_static, LatchedConnectionHeader<tf2_msgs::TFMessage>("/tf_static"));
      wrote_static = true;
    } else if ((scan.sensor_pose.translation() - static_pose.translation()).norm() > 1e-3 ||
               std::abs(geometry::NormalizeAngle(scan.sensor_pose.theta - static_pose.theta)) > 1e-3) {
      ++sensor_pose_changes;
    }
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(MakeTransform(scan.stamp, "odom", "base_link", scan.odometry));
    bag.write("/tf", record_time(scan.stamp), tf);
    bag.write("/odom", record_time(scan.stamp),
              ros_conversions::ToOdometryMsg(scan.stamp, scan.odometry, 0.0, 0.0, "odom", "base_link"));
    bag.write("/scan", record_time(scan.stamp), ros_conversions::ToLaserScanMsg(scan, "laser"));
    ++written;
    if (scans.size() >= 1000 && (i + 1) * 10 >= next_report * scans.size()) {
      std::fprintf(stderr, "  %3zu%%  %zu / %zu scans\n", (i + 1) * 100 / scans.size(), i + 1, scans.size());
      while ((i + 1) * 10 >= next_report * scans.size()) ++next_report;
    }
  }
  bag.close();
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

int Main(int argc, char** argv) {
  Options options;
  if (!ParseArgs(argc, argv, &options)) {
    std::fputs(kUsage, stderr);
    return 1;
  }
  io::RawlogData data;
  try {
    std::fprintf(stderr, "reading %s ...\n", options.input.c_str());
    data = io::ReadRawlog(options.input, options.max_scans);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rawlog_to_bag: %s\n", e.what());
    return 2;
  }
  for (const std::string& w : data.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (data.scans.empty()) {
    std::fprintf(stderr, "rawlog_to_bag: '%s' holds no 2D laser scans\n", options.input.c_str());
    return 2;
  }
  size_t skipped = 0;
  int written = 0;
  try {
    written = WriteBag(data.scans, options, &skipped);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rawlog_to_bag: cannot write '%s': %s\n", options.output.c_str(), e.what());
    return 2;
  }
  double first = data.scans.front().stamp, last = first;
  for (const auto& s : data.scans) {
    first = std::min(first, s.stamp);
    last = std::max(last, s.stamp);
  }
  std::fprintf(stderr,
               "wrote %s: %d scans, %d odometry messages, %d tf, 1 tf_static; %.1f s of log (%.6f .. %.6f); "
               "skipped %zu invalid scans; %zu odometry readings in the log\n",
               options.output.c_str(), written, written, written, last - first, first, last, skipped,
               data.odometry.size());
  return 0;
}

}  // namespace
}  // namespace lifelong_mapping

int main(int argc, char** argv) { return lifelong_mapping::Main(argc, argv); }
