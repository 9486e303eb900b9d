// Offline runner: feeds a recorded run (rosbag, or a CARMEN log directly) through the same SLAM
// core as slam_graph_node, without a ROS master, as fast as it can. Writes the trajectory of every
// scan, the optimized graph (g2o), the occupancy map (PGM + YAML + PNG) and a summary.
//
//   offline_slam --input run.bag|log.clf[.bz2]|log.rawlog|coreslam.dat --output DIR [--config config/slam.yaml] [--set name=value]...
//                [--max-scans N] [--map-resolution 0.05] [--no-map]
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "lifelong_mapping/evaluation/relations_metric.h"
#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/io/carmen_log.h"
#include "lifelong_mapping/io/coreslam_log.h"
#include "lifelong_mapping/io/graph_file.h"
#include "lifelong_mapping_ros/bag_scan_reader.h"
#include "lifelong_mapping/slam/laser_slam.h"
#ifdef LM_HAVE_MRPT
#include "lifelong_mapping/mrpt/rawlog_reader.h"
#endif

namespace lm = lifelong_mapping;

namespace {

void Usage() {
  std::cerr << "usage: offline_slam --input FILE(.bag|.clf|.clf.bz2|.log|.rawlog|.dat) --output DIR [--config YAML]\n"
               "                    [--set name=value]... [--max-scans N] [--map-resolution M] [--no-map]\n";
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void ApplyOption(const std::string& name, double value, lm::slam::LaserSlamOptions* options) {
  if (!lm::slam::SetOption(name, value, options)) {
    throw std::runtime_error("unknown SLAM parameter '" + name + "'");
  }
}

void LoadConfig(const std::string& path, lm::slam::LaserSlamOptions* options) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error("cannot read config " + path + ": " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error("config " + path + " is not a map of parameters");
  for (const auto& entry : root) {
    const std::string name = entry.first.as<std::string>();
    double value = 0.0;
    try {
      value = entry.second.IsScalar() && (entry.second.as<std::string>() == "true" || entry.second.as<std::string>() == "false")
                  ? (entry.second.as<bool>() ? 1.0 : 0.0)
                  : entry.second.as<double>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error("config " + path + ": parameter '" + name + "' is not a number or boolean");
    }
    ApplyOption(name, value, options);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, output, config;
  std::vector<std::string> sets;
  size_t max_scans = 0;
  double map_resolution = 0.05;
  bool write_map = true;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        Usage();
        std::exit(1);
      }
      return argv[++i];
    };
    if (arg == "--input") input = next();
    else if (arg == "--output") output = next();
    else if (arg == "--config") config = next();
    else if (arg == "--set") sets.push_back(next());
    else if (arg == "--max-scans") max_scans = std::stoul(next());
    else if (arg == "--map-resolution") map_resolution = std::stod(next());
    else if (arg == "--no-map") write_map = false;
    else {
      Usage();
      return 1;
    }
  }
  if (input.empty() || output.empty()) {
    Usage();
    return 1;
  }
  try {
    lm::slam::LaserSlamOptions options;
    if (!config.empty()) LoadConfig(config, &options);
    for (const std::string& s : sets) {
      const size_t eq = s.find('=');
      if (eq == std::string::npos) throw std::runtime_error("--set expects name=value, got '" + s + "'");
      ApplyOption(s.substr(0, eq), std::stod(s.substr(eq + 1)), &options);
    }
    std::filesystem::create_directories(output);
    const auto wall_start = std::chrono::steady_clock::now();
    std::vector<lm::sensor::LaserScan> scans;
    std::vector<std::string> warnings;
    if (EndsWith(input, ".bag")) {
      lm::ros_conversions::BagScanReaderOptions reader;
      reader.max_scans = max_scans;
      scans = lm::ros_conversions::ReadBagScans(input, reader, &warnings);
    } else if (EndsWith(input, ".dat")) {
      scans = lm::io::ReadCoreSlamLog(input);
      if (max_scans && scans.size() > max_scans) scans.resize(max_scans);
    } else if (EndsWith(input, ".rawlog")) {
#ifdef LM_HAVE_MRPT
      lm::io::RawlogData log = lm::io::ReadRawlog(input, max_scans);
      scans = std::move(log.scans);
      warnings = std::move(log.warnings);
#else
      throw std::runtime_error("this build has no MRPT (libmrpt-obs-dev) to read " + input);
#endif
    } else {
      lm::io::CarmenReadOptions reader;
      reader.max_scans = max_scans;
      lm::io::CarmenLog log = lm::io::ReadCarmenLog(input, reader);
      scans = std::move(log.scans);
      warnings = std::move(log.warnings);
    }
    for (const auto& w : warnings) std::cerr << "offline_slam: warning: " << w << "\n";
    if (scans.empty()) throw std::runtime_error("no usable scan in " + input);
    const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    double first_stamp = scans.front().stamp, last_stamp = scans.front().stamp;
    for (const auto& s : scans) {
      first_stamp = std::min(first_stamp, s.stamp);
      last_stamp = std::max(last_stamp, s.stamp);
    }
    lm::slam::LaserSlam slam(options);
    size_t next_report = scans.size() / 10;
    std::map<std::string, size_t> skip_reasons;
    for (size_t i = 0; i < scans.size(); ++i) {
      const lm::slam::AddScanResult r = slam.AddScan(scans[i]);
      if (!r.accepted) ++skip_reasons[r.reason];
      if (i + 1 >= next_report && scans.size() >= 10) {
        std::fprintf(stderr, "offline_slam: %3zu%% scans=%zu keyframes=%zu loop_closures=%zu\n",
                     (i + 1) * 100 / scans.size(), i + 1, slam.stats().keyframes, slam.stats().loop_closures);
        next_report += scans.size() / 10;
      }
    }
    for (const auto& [reason, count] : skip_reasons) {
      std::cerr << "offline_slam: skipped " << count << " scans: " << reason << "\n";
    }
    slam.Finish();
    const double slam_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() - read_seconds;

    lm::evaluation::Trajectory trajectory;
    for (const auto& [stamp, pose] : slam.Trajectory()) trajectory.push_back({stamp, pose});
    lm::evaluation::WriteTrajectory(output + "/trajectory.txt", trajectory);
    lm::io::WriteG2o(output + "/graph.g2o", slam.graph());
    std::vector<std::string> map_files;
    if (write_map) {
      std::vector<std::pair<lm::geometry::Pose2, const lm::sensor::LaserScan*>> keyframe_scans;
      for (const auto& [id, keyframe] : slam.keyframes()) {
        keyframe_scans.emplace_back(slam.graph().node(id).pose, &keyframe.scan);
      }
      lm::grid::RayCastOptions ray;
      ray.max_range = options.max_range;
      const lm::grid::OccupancyGrid grid = lm::grid::BuildGrid(keyframe_scans, map_resolution, ray);
      map_files = lm::grid::WriteMapFiles(output + "/map", grid, ray);
      lm::grid::WriteMapPreview(output + "/map_preview.png", grid, ray, 1600);
      map_files.push_back(output + "/map_preview.png");
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const auto& st = slam.stats();
    const double data_seconds = last_stamp - first_stamp;
    char line[512];
    std::snprintf(line, sizeof(line),
                  "offline_slam scans=%zu skipped=%zu keyframes=%zu loop_closures=%zu local_failures=%zu "
                  "data_s=%.1f read_s=%.2f slam_s=%.2f wall_s=%.2f realtime_factor=%.1f local_s=%.2f loop_s=%.2f "
                  "optimize_s=%.2f optimizations=%zu",
                  st.scans, st.skipped, st.keyframes, st.loop_closures, st.local_match_failures, data_seconds,
                  read_seconds, slam_seconds, wall, data_seconds / std::max(1e-9, slam_seconds), st.local_seconds,
                  st.loop_seconds, st.optimize_seconds, st.optimizations);
    std::cout << line << std::endl;
    std::ofstream summary(output + "/summary.txt");
    summary << line << "\ninput: " << input << "\n";
    for (const auto& f : map_files) summary << "map file: " << f << "\n";
    for (const auto& name : lm::slam::OptionNames()) summary << "param " << name << " = " << lm::slam::GetOption(name, options) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "offline_slam: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
