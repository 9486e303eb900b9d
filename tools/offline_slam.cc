// Offline runner: feeds a recorded run (rosbag, or a CARMEN log directly) through the same SLAM
// core as slam_graph_node, without a ROS master, as fast as it can. Writes the trajectory of every
// scan, the optimized graph (g2o), the occupancy map (PGM + YAML + PNG) and a summary.
//
//   offline_slam --input run.bag|log.clf[.bz2]|log.rawlog|coreslam.dat --output DIR [--config config/slam.yaml] [--set name=value]...
//                [--max-scans N] [--map-resolution 0.05] [--no-map]
//                [--local-maps-config config/local_maps.yaml] [--lm-set name=value]...

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "lifelong_mapping/evaluation/map_agreement.h"
#include "lifelong_mapping/evaluation/relations_metric.h"
#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/local_maps/local_maps_options.h"
#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/io/graph_file.h"
#include "lifelong_mapping/slam/laser_slam.h"
#include "lifelong_mapping_ros/huge_page_malloc.h"
#include "read_scans.h"
#include "tool_arguments.h"

namespace lm = lifelong_mapping;

namespace {

void Usage(std::ostream& out = std::cerr) {
  out << "usage: offline_slam --input FILE --output DIR [--config YAML]\n"
               "                    [--set name=value]... [--max-scans N] [--map-resolution M] [--no-map]\n"
               "                    [--local-maps-config config/local_maps.yaml] [--lm-set name=value]...\n"
               "  FILE: a rosbag (.bag: /scan, odometry from /odom or else /tf odom->base_link, the laser's mount\n"
               "  from /tf_static), a CARMEN log (.clf, .log, .gfs, .txt; plain or .bz2), an MRPT .rawlog (or\n"
               "  .rawlog.gz) or a CoreSLAM .dat.\n";
}


void ApplyOption(const std::string& name, double value, lm::slam::LaserSlamOptions* options) {
  if (!lm::slam::SetOption(name, value, options)) {
    throw std::runtime_error("unknown SLAM parameter '" + name + "'");
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (lm::tools::HelpRequested(argc, argv)) {
    std::cout << "offline_slam: feeds a recorded run (rosbag, CARMEN log, MRPT rawlog or CoreSLAM log) through the\n"
                 "SLAM core of slam_graph_node without a ROS master, as fast as it can; writes the trajectory of\n"
                 "every scan, the optimized graph (g2o), the map (PGM + YAML + PNG) and a summary into --output.\n";
    Usage(std::cout);
    return 0;
  }
  lm::ros_conversions::UseHugePageMalloc(argv);  // re-executes once (lifelong_mapping_ros/huge_page_malloc.h)
  std::string input, output, config;
  std::vector<std::string> sets, local_maps_sets;
  std::string local_maps_config;
  std::string max_scans_text = "0", map_resolution_text = "0.05";  // parsed below, where errors are reported
  bool write_map = true;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "offline_slam: %s needs a value\n", arg.c_str());
        Usage();
        std::exit(1);
      }
      return argv[++i];
    };
    if (arg == "--input") input = next();
    else if (arg == "--local-maps-config") local_maps_config = next();
    else if (arg == "--lm-set") local_maps_sets.push_back(next());
    else if (arg == "--output") output = next();
    else if (arg == "--config") config = next();
    else if (arg == "--set") sets.push_back(next());
    else if (arg == "--max-scans") max_scans_text = next();
    else if (arg == "--map-resolution") map_resolution_text = next();
    else if (arg == "--no-map") write_map = false;
    else {
      std::fprintf(stderr, "offline_slam: unknown argument '%s'\n", arg.c_str());
      Usage();
      return 1;
    }
  }
  if (input.empty() || output.empty()) {
    std::fprintf(stderr, "offline_slam: --input and --output are needed\n");
    Usage();
    return 1;
  }
  bool created_output = false;
  try {
    const size_t max_scans = static_cast<size_t>(lm::tools::ParseInteger("--max-scans", max_scans_text, 0));
    const double map_resolution = lm::tools::ParseNumber("--map-resolution", map_resolution_text);
    if (!(map_resolution >= lm::grid::kMinResolution && map_resolution <= 1.0)) {
      throw std::invalid_argument("--map-resolution must lie in [0.005, 1] m");
    }
    lm::slam::LaserSlamOptions options;
    if (!config.empty()) {
      lm::tools::LoadConfig(config, [&](const std::string& name, double value) { return lm::slam::SetOption(name, value, &options); });
    }
    for (const std::string& s : sets) {
      const size_t eq = s.find('=');
      if (eq == std::string::npos) throw std::runtime_error("--set expects name=value, got '" + s + "'");
      ApplyOption(s.substr(0, eq), lm::tools::ParseNumber("--set " + s.substr(0, eq), s.substr(eq + 1)), &options);
    }
    // Refused before the log is read, not after.
    if (const std::string invalid = lm::slam::ValidateOptions(options); !invalid.empty()) {
      throw std::invalid_argument("laser SLAM: " + invalid);
    }
    lm::local_maps::AdaptiveLocalMapsOptions local_maps_options;
    if (!local_maps_config.empty()) {
      lm::tools::LoadConfig(local_maps_config, [&](const std::string& name, double value) {
        return lm::local_maps::SetOption(name, value, &local_maps_options);
      }, lm::tools::LocalMapsNodeParameters());
    }
    for (const std::string& s : local_maps_sets) {
      const size_t eq = s.find('=');
      if (eq == std::string::npos) throw std::runtime_error("--lm-set expects name=value, got '" + s + "'");
      if (!lm::local_maps::SetOption(s.substr(0, eq), lm::tools::ParseNumber("--lm-set " + s.substr(0, eq), s.substr(eq + 1)),
                                     &local_maps_options)) {
        throw std::runtime_error("unknown local maps parameter '" + s.substr(0, eq) + "'");
      }
    }
    const std::string invalid = lm::local_maps::ValidateOptions(local_maps_options);
    if (!invalid.empty()) throw std::runtime_error("local maps: " + invalid);
    if (std::filesystem::exists(output) && !std::filesystem::is_directory(output)) {
      throw std::runtime_error("--output " + output + " is a file, not a folder");
    }
    created_output = std::filesystem::create_directories(output);
    // Writable? Found out now, not after the whole run.
    const std::string probe = output + "/.offline_slam_write_test";
    if (!std::ofstream(probe)) throw std::runtime_error("cannot write to " + output);
    std::filesystem::remove(probe);
    // summary.txt, written last, says a run is complete: an earlier run's goes now, so that a run
    // that fails or is stopped never leaves the old summary beside its own trajectory.
    std::filesystem::remove(output + "/summary.txt");
    const auto wall_start = std::chrono::steady_clock::now();
    std::vector<std::string> warnings;
    std::vector<lm::sensor::LaserScan> scans = lm::tools::ReadScans(input, max_scans, &warnings);
    for (const auto& w : warnings) std::cerr << "offline_slam: warning: " << w << "\n";
    if (scans.empty()) throw std::runtime_error("no usable scan in " + input);
    const double read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    double first_stamp = scans.front().stamp, last_stamp = scans.front().stamp;
    for (const auto& s : scans) {
      first_stamp = std::min(first_stamp, s.stamp);
      last_stamp = std::max(last_stamp, s.stamp);
    }
    // The adaptive local maps follow the SLAM run: each new keyframe's scan goes into its nearby
    // local map (seed 000 Sec. III-B), with the graph's uncertainty as it is at that moment.
    lm::local_maps::AdaptiveLocalMaps local_maps(local_maps_options);
    double local_maps_seconds = 0.0;
    lm::slam::LaserSlam slam(options);
    size_t next_report = scans.size() / 10;
    std::map<std::string, size_t> skip_reasons;
    for (size_t i = 0; i < scans.size(); ++i) {
      const lm::slam::AddScanResult r = slam.AddScan(scans[i]);
      if (!r.accepted) ++skip_reasons[r.reason];
      if (r.keyframe && write_map) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto& [id, keyframe] = *slam.keyframes().rbegin();
        local_maps.Integrate(slam.graph(), id, lm::geometry::Pose2(), keyframe.scan, keyframe.stamp, 0);
        local_maps_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
      if (scans.size() >= 10 && (i + 1 >= next_report || i + 1 == scans.size())) {
        std::fprintf(stderr, "offline_slam: %3zu%% scans=%zu keyframes=%zu loop_closures=%zu\n",
                     (i + 1) * 100 / scans.size(), i + 1, slam.stats().keyframes, slam.stats().loop_closures);
        next_report += scans.size() / 10;
      }
    }
    for (const auto& [reason, count] : skip_reasons) {
      std::cerr << "offline_slam: skipped " << count << " scans: " << reason << "\n";
    }
    if (slam.stats().clock_steps_back > 0) {
      std::cerr << "offline_slam: the stamps stepped back beyond max_time_jitter " << slam.stats().clock_steps_back
                << " time(s) while odometry went on; those scans were taken\n";
    }
    // Nothing mapped (every scan refused, for the reasons above): no empty graph or map is written.
    if (slam.keyframes().empty()) throw std::runtime_error("none of the " + std::to_string(scans.size()) + " scans of " + input + " was mapped");
    slam.Finish();
    // The SLAM alone: the adaptive local maps built alongside are timed apart (local_maps_s; they
    // are issue 3's module, which the SLAM does not need, and bench-maps measures them).
    const double slam_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() -
                                read_seconds - local_maps_seconds;
    slam.ReleaseMatchers();  // the map and the local maps' render below reuse their memory

    lm::evaluation::Trajectory trajectory;
    for (const auto& [stamp, pose] : slam.Trajectory()) trajectory.push_back({stamp, pose});
    lm::evaluation::WriteTrajectory(output + "/trajectory.txt", trajectory);
    lm::io::WriteG2o(output + "/graph.g2o", slam.graph());
    std::vector<std::string> map_files;
    std::string local_maps_line;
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

      // The maps whose scans the loop closures moved, cast again at the final poses.
      const auto rebuild_start = std::chrono::steady_clock::now();
      const size_t rebuilt =
          local_maps.RebuildMoved(slam.graph(), [&](lm::pose_graph::NodeId id) { return slam.KeyframeScan(id); }).size();
      const double rebuild_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - rebuild_start).count();
      // The local maps at the final poses against one grid of the same scans with the same
      // ray casting (issue 3's map-quality benchmark).
      const auto placed = local_maps.Placed(slam.graph());
      const lm::grid::RayCastOptions& lm_ray = local_maps_options.map.ray;
      const lm::grid::OccupancyGrid reference = lm::grid::BuildGrid(keyframe_scans, map_resolution, lm_ray);
      const lm::evaluation::MapAgreement agreement = lm::evaluation::CompareWithReference(placed, reference, lm_ray);
      const auto render_start = std::chrono::steady_clock::now();
      // (One session: newest_evidence would give the same render, every cell's evidence tying.)
      const lm::local_maps::RenderedGrid rendered = lm::local_maps::Render(placed, map_resolution);
      const double render_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();
      for (const auto& f : lm::grid::WriteMapFiles(output + "/local_maps", rendered.ToImage(), rendered.origin, rendered.resolution)) {
        map_files.push_back(f);
      }
      size_t bytes = 0;
      for (const auto& [id, map] : local_maps.maps()) bytes += map.MemoryBytes();
      char lm_line[512];
      const auto& n = agreement.counts;  // [reference][rendered]: unknown, free, occupied
      std::snprintf(lm_line, sizeof(lm_line),
                    "local_maps maps=%zu agreement_known_pct=%.2f agreement_all_pct=%.2f known_cells=%zu "
                    "occ_ref=%zu occ_lm=%zu occ_both=%zu free_ref=%zu free_lm=%zu free_both=%zu integrate_s=%.2f "
                    "rebuilt=%zu rebuild_s=%.2f render_ms=%.1f memory_mb=%.1f",
                    local_maps.maps().size(), agreement.PercentKnown(), agreement.PercentAll(), agreement.known,
                    n[2][0] + n[2][1] + n[2][2], n[0][2] + n[1][2] + n[2][2], n[2][2], n[1][0] + n[1][1] + n[1][2],
                    n[0][1] + n[1][1] + n[2][1], n[1][1], local_maps_seconds, rebuilt, rebuild_seconds, render_ms, bytes / 1e6);
      local_maps_line = lm_line;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const auto& st = slam.stats();
    const double data_seconds = last_stamp - first_stamp;
    char line[1024];
    std::snprintf(line, sizeof(line),
                  "offline_slam scans=%zu skipped=%zu keyframes=%zu loop_closures=%zu local_failures=%zu "
                  "data_s=%.1f read_s=%.2f slam_s=%.2f wall_s=%.2f realtime_factor=%.1f local_s=%.2f loop_s=%.2f "
                  "optimize_s=%.2f optimizations=%zu loop_queries=%zu loop_matches=%zu unique_checks=%zu ambiguous_loops=%zu "
                  "matchers_built=%zu local_maps_s=%.2f",
                  st.scans, st.skipped, st.keyframes, st.loop_closures, st.local_match_failures, data_seconds,
                  read_seconds, slam_seconds, wall, data_seconds / std::max(1e-9, slam_seconds), st.local_seconds,
                  st.loop_seconds, st.optimize_seconds, st.optimizations, st.loop_queries, st.loop_matches_tried,
                  st.loop_unique_checks, st.loop_matches_ambiguous, st.matchers_built, local_maps_seconds);
    std::cout << line << std::endl;
    if (!local_maps_line.empty()) std::cout << local_maps_line << std::endl;
    std::ofstream summary(output + "/summary.txt");
    summary << line << "\n" << local_maps_line << "\ninput: " << input << "\n";
    for (const auto& f : map_files) summary << "map file: " << f << "\n";
    for (const auto& name : lm::slam::OptionNames()) summary << "param " << name << " = " << lm::slam::GetOption(name, options) << "\n";
    summary.close();
    if (!summary) throw std::runtime_error("writing " + output + "/summary.txt failed");
  } catch (const std::exception& e) {
    std::cerr << "offline_slam: error: " << e.what() << "\n";
    // A folder this run made and never wrote into goes too.
    std::error_code ignored;
    if (created_output && std::filesystem::is_empty(output, ignored)) std::filesystem::remove(output, ignored);
    return 2;
  }
  return 0;
}
