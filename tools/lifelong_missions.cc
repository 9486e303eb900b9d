// lifelong_missions: the lifelong experiment of seed 000 Sec. IV through the core, offline. Runs N
// missions in a row on one map store: each mission loads the store, replays one of the logs (in a
// shuffled order) as a new session that relocalizes against the loaded map — or, with probability
// `dropout`, cannot (the paper's lighting failures: new local maps are created) — maps it into the
// adaptive local maps, prunes (variant naive or sorted), reduces the graph to one node per place
// (store/snapshot_reduction.h, every variant alike; the local-maps YAML's store_place_radius and
// store_place_heading) and saves the store. Each mission runs in a
// child process, as a robot's would, so its resident memory is its own. Per mission one CSV row;
// at the end one summary line:
//   lifelong variant=V missions=N maps_m10=N maps_last=N render_ms_m10=X render_ms_last=X
//            store_mb_m10=X store_mb_last=X rss_mb_m10=X rss_mb_last=X prune_s_max=X
//
//   lifelong_missions --store FILE --csv FILE --variant none|naive|sorted --log FILE [--log FILE]...
//                     [--missions 50] [--dropout 0.3] [--seed 1] [--epsilon-q CELLS | --epsilon-q-pct P] [--max-scans N]
//                     [--config config/slam.yaml] [--local-maps-config config/local_maps.yaml] [--resume]
//                     [--memory-phases]
//
// --resume continues an interrupted experiment: the missions the CSV already holds (which must
// follow the same plan, and the store must hold exactly their sessions) are skipped. A mission
// saves STORE.next, renamed over the store once its row is in the CSV, so a kill at any moment
// leaves a state --resume continues from.
// --memory-phases prints each mission's resident and peak memory and its elapsed time after each
// of its phases (loading, mapping, ..., saving): where a mission's peak and time come from.
//
// Each log gets its own region of the map frame (2 km apart), so that logs of different buildings
// share one store without overlapping; a mission starts at its log's first start pose (the dock).
#include <fcntl.h>
#include <malloc.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/local_maps/local_maps_options.h"
#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "lifelong_mapping/slam/laser_slam.h"
#include "lifelong_mapping/store/map_store.h"
#include "lifelong_mapping/store/snapshot_reduction.h"
#include "lifelong_mapping_ros/huge_page_malloc.h"
#include "local_maps_config.h"
#include "read_scans.h"
#include "tool_arguments.h"

namespace lm = lifelong_mapping;

namespace {

struct Arguments {
  std::string store, csv, variant = "sorted", config, local_maps_config;
  std::vector<std::string> logs;
  int missions = 50;
  double dropout = 0.3, epsilon_q = 0.0, epsilon_q_pct = 0.0;
  unsigned seed = 1;
  size_t max_scans = 0;
  bool resume = false, memory_phases = false;
};

constexpr const char* kUsage =
    "usage: lifelong_missions --store FILE --csv FILE --log FILE [--log FILE]... [--variant sorted|naive|none]\n"
    "                         [--missions 50] [--dropout 0.3] [--seed 1] [--epsilon-q CELLS | --epsilon-q-pct P]\n"
    "                         [--max-scans N]\n"
    "                         [--config slam.yaml] [--local-maps-config local_maps.yaml] [--resume]\n"
    "                         [--memory-phases]\n";

[[noreturn]] void Usage(const std::string& why) {
  std::cerr << "lifelong_missions: " << why << "\n" << kUsage;
  std::exit(1);
}

double Number(const std::string& option, const std::string& text) {
  try {
    return lm::tools::ParseNumber(option, text);
  } catch (const std::invalid_argument& e) {
    Usage(e.what());
  }
}

long Integer(const std::string& option, const std::string& text, long min, long max = 1000000000L) {
  try {
    return lm::tools::ParseInteger(option, text, min, max);
  } catch (const std::invalid_argument& e) {
    Usage(e.what());
  }
}

Arguments Parse(int argc, char** argv) {
  Arguments a;
  int epsilon_given = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--resume" || arg == "--memory-phases") {
      (arg == "--resume" ? a.resume : a.memory_phases) = true;
      continue;
    }
    static const std::set<std::string> kWithValue = {
        "--store", "--csv", "--variant", "--log", "--missions", "--dropout", "--seed", "--epsilon-q", "--epsilon-q-pct",
        "--max-scans", "--config", "--local-maps-config"};
    if (const std::string problem = lm::tools::OptionProblem(arg, kWithValue, i + 1 < argc); !problem.empty()) Usage(problem);
    const std::string value = argv[++i];
    if (arg == "--store") a.store = value;
    else if (arg == "--csv") a.csv = value;
    else if (arg == "--variant") a.variant = value;
    else if (arg == "--log") a.logs.push_back(value);
    else if (arg == "--missions") a.missions = static_cast<int>(Integer(arg, value, 1, 100000));
    else if (arg == "--dropout") a.dropout = Number(arg, value);
    else if (arg == "--seed") a.seed = static_cast<unsigned>(Integer(arg, value, 0));
    else if (arg == "--epsilon-q") a.epsilon_q = Number(arg, value), epsilon_given += 1;
    else if (arg == "--epsilon-q-pct") a.epsilon_q_pct = Number(arg, value), epsilon_given += 1;
    else if (arg == "--max-scans") a.max_scans = static_cast<size_t>(Integer(arg, value, 0));
    else if (arg == "--config") a.config = value;
    else if (arg == "--local-maps-config") a.local_maps_config = value;
  }
  if (a.store.empty() || a.csv.empty() || a.logs.empty()) Usage("--store, --csv and at least one --log are needed");
  if (epsilon_given > 1) Usage("give ε_q once: --epsilon-q (cells) or --epsilon-q-pct (a share of the occupied cells)");
  if (a.variant != "none" && a.variant != "naive" && a.variant != "sorted") Usage("--variant must be none, naive or sorted");
  // --missions is checked where it is read (Integer, at least 1).
  const auto check = [](bool ok, const std::string& option, const std::string& must, double value) {
    std::ostringstream given;
    given << value;
    if (!ok) Usage(option + " must be " + must + ", not " + given.str());
  };
  check(a.dropout >= 0.0 && a.dropout <= 1.0, "--dropout", "in [0, 1]", a.dropout);
  check(a.epsilon_q >= 0.0, "--epsilon-q", ">= 0", a.epsilon_q);
  check(a.epsilon_q_pct >= 0.0 && a.epsilon_q_pct <= 100.0, "--epsilon-q-pct", "in [0, 100]", a.epsilon_q_pct);
  return a;
}

// A field of /proc/self/status in MB ("VmHWM:" the peak resident memory, "VmRSS:" the current).
double StatusMb(const std::string& field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field, 0) == 0) return std::stod(line.substr(field.size())) / 1024.0;
  }
  return 0.0;
}

double PeakRssMb() { return StatusMb("VmHWM:"); }

// With --memory-phases: the resident and the peak memory (MB) after a phase of a mission, and the
// seconds since the mission started.
void PrintMemoryPhase(const Arguments& args, int mission, const char* phase,
                      std::chrono::steady_clock::time_point start) {
  if (!args.memory_phases) return;
  std::fprintf(stderr, "lifelong_missions: mission %d after %s: rss_mb=%.1f peak_mb=%.1f elapsed_s=%.2f\n", mission,
               phase, StatusMb("VmRSS:"), PeakRssMb(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

struct MissionPlan {
  int mission = 0;
  size_t log = 0;
  bool relocalize = true;
};

// The numbers of a mission's CSV row without its mission and log columns (RunMission's output).
std::vector<double> RowValues(const std::string& row) {
  std::vector<double> values;
  std::stringstream fields(row);
  for (std::string f; std::getline(fields, f, ',');) values.push_back(lm::tools::ParseNumber("a CSV field", f));
  return values;
}

// Throws unless the store holds exactly `missions` sessions: those of the CSV's rows (--resume),
// or none for a new run (a run's leftover store would be built on, its figures wrong).
// fsync of a file or a folder (the folder: so that a rename in it survives a power loss).
bool SyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

size_t StoreSessions(const std::string& store) {
  return lm::store::StoreExists(store) ? lm::store::LoadStore(store, lm::local_maps::LocalMapOptions()).sessions.size() : 0;
}

// A mission saves the store it leaves as STORE.next; the parent appends the mission's CSV row,
// then renames STORE.next over STORE. So the store and the CSV always agree, or differ by a
// STORE.next that --resume completes (its row written) or drops (not written: the mission runs
// again).
std::string NextStorePath(const std::string& store) { return store + ".next"; }

// --resume after a kill between a mission's save and its rename: finishes or drops STORE.next.
void SettleNextStore(const std::string& store, size_t rows) {
  const std::string next = NextStorePath(store);
  if (!std::filesystem::exists(next)) return;
  if (!lm::store::StoreExists(next)) {  // killed before its first save committed: nothing of it to keep
    for (const std::string& path : {next, next + "-journal"}) std::filesystem::remove(path);
    std::fprintf(stderr, "lifelong_missions: %s holds no store yet (the mission was stopped before it saved): "
                 "removed, mission %zu runs again\n", next.c_str(), rows + 1);
    return;
  }
  const size_t sessions = StoreSessions(next);
  if (sessions == rows) {
    std::filesystem::rename(next, store);
    std::fprintf(stderr, "lifelong_missions: %s held mission %zu, whose row is in the CSV: renamed over the store\n",
                 next.c_str(), rows);
  } else if (sessions == rows + 1) {
    std::filesystem::remove(next);
    std::fprintf(stderr, "lifelong_missions: %s held mission %zu, whose row is not in the CSV: removed, the mission runs again\n",
                 next.c_str(), rows + 1);
  } else {
    throw std::runtime_error(next + " holds " + std::to_string(sessions) + " sessions, the CSV " + std::to_string(rows) +
                             " missions: not this run's; remove it to resume");
  }
}

void RequireStoreSessions(const std::string& store, size_t missions) {
  const size_t sessions = StoreSessions(store);
  if (sessions == missions) return;
  if (missions == 0) {
    throw std::runtime_error("the store " + store + " already holds " + std::to_string(sessions) +
                             " session(s), and no mission of this run is done: give another --store, or delete this one to start over");
  }
  throw std::runtime_error("the store holds " + std::to_string(sessions) + " sessions, the CSV " +
                           std::to_string(missions) + " missions");
}

// The values of the missions an interrupted run left in its CSV (--resume), checked against the
// plan and the store: the rows must be missions 1, 2, ... of this plan with their logs and
// dropout draws, and the store must hold one session per row, once a STORE.next left by a kill
// between a mission's save and its rename is settled (SettleNextStore).
std::vector<std::vector<double>> ReadDoneMissions(const Arguments& args, const std::string& header,
                                                  const std::vector<MissionPlan>& plan,
                                                  const std::function<std::string(const MissionPlan&)>& log_name) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(args.csv);
  if (!in) {  // nothing done yet: nor in the store
    SettleNextStore(args.store, 0);
    RequireStoreSessions(args.store, 0);
    return rows;
  }
  std::string line;
  if (!std::getline(in, line) || line != header) throw std::runtime_error(args.csv + " is not a lifelong_missions CSV");
  // The header's columns but the mission and the log.
  const size_t columns = static_cast<size_t>(std::count(header.begin(), header.end(), ',')) + 1 - 2;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const size_t index = rows.size();
    const std::string where = args.csv + " row " + std::to_string(index + 1);
    // Every row the tool writes ends its line: one that does not was cut inside a field, and
    // appending to it would join the next row onto it.
    if (in.eof()) throw std::runtime_error(where + " does not end its line (cut short by a crash? delete it to resume before it)");
    const size_t fields_in_row = static_cast<size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (fields_in_row != columns + 2) {
      throw std::runtime_error(where + " has " + std::to_string(fields_in_row) + " fields, the header " +
                               std::to_string(columns + 2) + " (a row cut short by a crash? delete it to resume before it)");
    }
    std::stringstream fields(line);
    std::string mission, log;
    std::getline(fields, mission, ',');
    std::getline(fields, log, ',');
    if (index >= plan.size() || mission != std::to_string(plan[index].mission) || log != log_name(plan[index])) {
      throw std::runtime_error(where + " (" + mission + ", " + log + ") is not this plan's mission " +
                               std::to_string(index + 1) + ": same --log list, --seed, --dropout?");
    }
    std::string rest;
    std::getline(fields, rest);
    std::vector<double> values;
    try {
      values = RowValues(rest);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    if ((values[0] != 0.0) != plan[index].relocalize) {
      throw std::runtime_error(where + " has another dropout draw than this plan: same --seed and --dropout?");
    }
    rows.push_back(values);
  }
  SettleNextStore(args.store, rows.size());
  RequireStoreSessions(args.store, rows.size());
  return rows;
}

// One mission, in the child process: the CSV row (without the mission number and log), or throws.
std::string RunMission(const Arguments& args, const MissionPlan& plan, const lm::slam::LaserSlamOptions& slam_options,
                       const lm::local_maps::AdaptiveLocalMapsOptions& map_options,
                       const lm::pose_graph::GraphReductionOptions& reduction, const lm::pruning::PruningOptions& pruning_config,
                       double unreachable_uncertainty) {
  const auto start = std::chrono::steady_clock::now();
  lm::store::MapSnapshot snapshot;
  if (lm::store::StoreExists(args.store)) snapshot = lm::store::LoadStore(args.store, map_options.map);
  PrintMemoryPhase(args, plan.mission, "loading the store", start);
  const int32_t session = lm::store::NextSession(snapshot);
  // The dock of this log: its region's origin, where the log's first mission started.
  const lm::geometry::Pose2 dock(2000.0 * static_cast<double>(plan.log), 0.0, 0.0);
  std::vector<std::string> warnings;
  const std::vector<lm::sensor::LaserScan> scans = lm::tools::ReadScans(args.logs[plan.log], args.max_scans, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "lifelong_missions: mission %d: warning: %s\n", plan.mission, w.c_str());
  if (scans.empty()) throw std::runtime_error("no scans in " + args.logs[plan.log]);

  lm::slam::LaserSlamOptions options = slam_options;
  options.relocalization = plan.relocalize;
  lm::slam::LaserSlam slam(options, session);
  slam.LoadPrior(snapshot.graph, snapshot.scans, dock);
  const bool had_map = !snapshot.graph.nodes().empty();
  snapshot.graph.Clear();  // the SLAM holds its own copies from here on
  snapshot.scans.clear();
  lm::local_maps::AdaptiveLocalMaps maps(map_options);
  for (auto& m : snapshot.local_maps) maps.Insert(std::move(m));
  snapshot.local_maps.clear();
  const size_t maps_before = maps.maps().size();
  for (const auto& scan : scans) {
    const lm::slam::AddScanResult r = slam.AddScan(scan);
    if (!r.keyframe) continue;
    const auto& [id, keyframe] = *slam.keyframes().rbegin();
    maps.Integrate(slam.graph(), id, lm::geometry::Pose2(), keyframe.scan, keyframe.stamp, session);
  }
  PrintMemoryPhase(args, plan.mission, "mapping", start);
  slam.Finish();
  // The loop search is over: its matchers go, and the freed blocks scattered through the heap are
  // handed back (the huge-page tunables keep up to 256 MB otherwise). Pruning's rasters then
  // take fresh pages below the mapping's peak instead of raising it (an Intel mission's freed
  // blocks lie between what the run keeps, too small for them).
  slam.ReleaseMatchers();
#ifdef __GLIBC__
  malloc_trim(0);
#endif
  // This mission's maps whose scans its loop closures moved, cast again at the final poses.
  maps.RebuildMoved(slam.graph(), [&](lm::pose_graph::NodeId id) { return slam.KeyframeScan(id); });
  PrintMemoryPhase(args, plan.mission, "the final optimization and rebuild", start);
  const size_t created = maps.maps().size() - maps_before;
  if (plan.relocalize && had_map) {
    const auto& stats = slam.stats();
    std::fprintf(stderr, "lifelong_missions: mission %d: %zu relocalization(s), the first at keyframe %ld of %zu; %s\n",
                 plan.mission, stats.relocalizations, stats.first_relocalization_keyframe, stats.keyframes,
                 slam.ConnectedToPrior() ? "tied to the map" : "not tied to the map");
  }

  // The maps of the store that this mission never cast into stayed packed (a tenth of their cells'
  // memory) through the mapping, where the memory peaks; pruning and the render read every map
  // four times, so they get the cells once here, below that peak.
  maps.UnpackAll();
  PrintMemoryPhase(args, plan.mission, "unpacking the maps", start);
  // Pruning at the end of the mission (seed 000: "performed at the end of a mapping run").
  double prune_seconds = 0.0;
  size_t pruned = 0;
  if (args.variant != "none") {
    lm::pruning::PruningOptions pruning = pruning_config;  // gain, penalty, λ of --local-maps-config
    pruning.epsilon_q = args.epsilon_q;
    pruning.epsilon_q_fraction = args.epsilon_q_pct / 100.0;  // a share of the occupied cells, when given
    pruning.sort_by_cost = args.variant == "sorted";
    pruning.resolution = map_options.map.resolution;
    std::vector<const lm::local_maps::LocalMap*> pointers;
    for (const auto& [id, m] : maps.maps()) pointers.push_back(&m);
    const auto u = lm::pruning::LocalMapUncertainties(slam.graph(), pointers, unreachable_uncertainty);
    const auto result = lm::pruning::PruneLocalMaps(maps.Placed(slam.graph()), u, pruning);
    for (auto id : result.pruned) maps.Remove(id);
    prune_seconds = result.seconds;
    pruned = result.pruned.size();
  }
  PrintMemoryPhase(args, plan.mission, "pruning", start);
  // The render of the whole store, one raster per building (a group of overlapping maps): the
  // logs' regions lie 2 km apart, and one raster over all would be almost all empty space.
  const auto render_start = std::chrono::steady_clock::now();
  const std::vector<lm::local_maps::PlacedLocalMap> placed = maps.Placed(slam.graph());
  size_t occupied = 0, free = 0;
  for (const auto& group : lm::local_maps::RenderGroups(placed, map_options.map.resolution, pruning_config.combination)) {
    occupied += group.grid.CountCells(lm::grid::CellState::kOccupied);
    free += group.grid.CountCells(lm::grid::CellState::kFree);
  }
  const double render_ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();

  PrintMemoryPhase(args, plan.mission, "rendering", start);
  lm::store::MapSnapshot out;
  out.graph = slam.graph();
  for (const auto& [id, keyframe] : slam.keyframes()) out.scans.emplace(id, keyframe.scan);
  for (const auto& [id, m] : maps.maps()) out.local_maps.push_back(m);
  out.sessions = snapshot.sessions;
  out.sessions.push_back({session, scans.front().stamp, scans.back().stamp, args.logs[plan.log]});
  lm::store::ReduceSnapshot(reduction, &out);
  PrintMemoryPhase(args, plan.mission, "reducing the graph", start);
  // A new file, which the parent renames over the store once this mission's row is in the CSV.
  const std::string next = NextStorePath(args.store);
  std::filesystem::remove(next);
  lm::store::SaveStore(next, out);

  PrintMemoryPhase(args, plan.mission, "saving", start);
  std::ostringstream row;
  row << (plan.relocalize ? 1 : 0) << "," << (slam.ConnectedToPrior() ? 1 : 0) << "," << slam.stats().keyframes << ","
      << slam.graph().nodes().size() << "," << maps.maps().size() << "," << created << "," << pruned << ","
      << occupied << "," << free << ","
      << render_ms << "," << lm::store::StoreBytes(next) / 1e6 << "," << PeakRssMb() << "," << prune_seconds << ","
      << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << ","
      << out.graph.nodes().size() << "," << out.graph.edges().size();
  return row.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (lm::tools::HelpRequested(argc, argv)) {
    std::cout << "lifelong_missions: the lifelong experiment of seed 000 Sec. IV, offline. Runs N missions in a row\n"
                 "on one map store, each replaying one of the logs (shuffled) as a new session that relocalizes\n"
                 "against the store, or with probability --dropout cannot; then prunes (--variant), reduces the\n"
                 "graph and saves the store. One CSV row per mission, one summary line at the end. The prune_gain,\n"
                 "prune_penalty, prune_lambda, prune_unreachable_uncertainty and newest_evidence (the render's\n"
                 "combination, also for the variant none) of --local-maps-config apply;\n"
                 "--variant and --epsilon-q* decide the order and epsilon_q.\n"
              << kUsage;
    return 0;
  }
  lm::ros_conversions::UseHugePageMalloc(argv);  // re-executes once (lifelong_mapping_ros/huge_page_malloc.h)
  const Arguments args = Parse(argc, argv);
  // Checked before anything is read or written (the CSV is truncated for a new run): the CSV and
  // the store must be none of the logs, and the logs and the store's folder must be there, not
  // found by mission 1's child after its mapping.
  for (const std::string& log : args.logs) {
    const bool csv_is_log = lm::tools::SameFile(args.csv, log);
    if (csv_is_log || lm::tools::SameFile(args.store, log)) {
      std::cerr << "lifelong_missions: " << (csv_is_log ? "--csv " + args.csv : "--store " + args.store) << " is the log "
                << log << ": refused, it would be overwritten\n";
      return 1;
    }
    if (!std::filesystem::is_regular_file(log)) {
      std::cerr << "lifelong_missions: --log " << log << " is not a readable file\n";
      return 1;
    }
    try {
      lm::tools::KindOfLog(log);
    } catch (const std::exception& e) {
      std::cerr << "lifelong_missions: --log " << e.what() << "\n";
      return 1;
    }
  }
  if (lm::tools::SameFile(args.csv, args.store)) {
    std::cerr << "lifelong_missions: --csv and --store name one file (" << args.csv << "): refused\n";
    return 1;
  }
  try {
    lm::store::RequireWritable(args.store);
  } catch (const std::exception& e) {
    std::cerr << "lifelong_missions: " << e.what() << "\n";
    return 1;
  }
  lm::slam::LaserSlamOptions slam_options;
  lm::local_maps::AdaptiveLocalMapsOptions map_options;
  lm::pose_graph::GraphReductionOptions reduction;
  lm::pruning::PruningOptions pruning;
  double pruning_unreachable = 100.0;
  try {
    if (!args.config.empty()) {
      lm::tools::LoadConfig(args.config, [&](const std::string& n, double v) { return lm::slam::SetOption(n, v, &slam_options); });
    }
    if (const std::string invalid = lm::slam::ValidateOptions(slam_options); !invalid.empty()) {
      throw std::invalid_argument(args.config + ": " + invalid);
    }
    // The node's store and pruning parameters that a mission here uses too; --variant and
    // --epsilon-q* decide the order and ε_q (prune_sort_by_cost, prune_epsilon_q_pct are skipped).
    const lm::tools::LocalMapsConfig local_maps = lm::tools::LoadLocalMapsConfig(args.local_maps_config);
    map_options = local_maps.maps;
    reduction = local_maps.reduction;
    pruning = local_maps.pruning;
    pruning_unreachable = local_maps.unreachable_uncertainty;
  } catch (const std::exception& e) {
    std::cerr << "lifelong_missions: " << e.what() << "\n";
    return 1;
  }
  // The plan: every log once in a shuffled order, again and again; a mission relocalizes unless
  // the dropout draw says otherwise (the first mission of a log has nothing to relocalize against).
  std::mt19937 rng(args.seed);
  std::bernoulli_distribution drop(args.dropout);
  std::vector<MissionPlan> plan;
  std::vector<size_t> order;
  for (int m = 1; m <= args.missions; ++m) {
    if (order.empty()) {
      for (size_t i = 0; i < args.logs.size(); ++i) order.push_back(i);
      std::shuffle(order.begin(), order.end(), rng);
    }
    plan.push_back({m, order.back(), !drop(rng)});
    order.pop_back();
  }
  const std::string header =
      "mission,log,relocalization,connected,keyframes,graph_nodes,local_maps,created,pruned,occupied,free,render_ms,"
      "store_mb,rss_mb,prune_s,mission_s,stored_nodes,stored_edges";
  auto log_name = [&](const MissionPlan& p) {
    return args.logs[p.log].substr(args.logs[p.log].find_last_of('/') + 1);
  };
  std::vector<std::vector<double>> rows;
  if (args.resume) {
    try {
      rows = ReadDoneMissions(args, header, plan, log_name);
    } catch (const std::exception& e) {
      std::cerr << "lifelong_missions: cannot resume: " << e.what() << "\n";
      return 1;
    }
    std::fprintf(stderr, "lifelong_missions: resuming after mission %zu of %d\n", rows.size(), args.missions);
  } else {
    try {
      RequireStoreSessions(args.store, 0);
    } catch (const std::exception& e) {
      std::cerr << "lifelong_missions: " << e.what() << " (no --resume; to continue the run that made it, add --resume)\n";
      return 1;
    }
  }
  std::ofstream csv(args.csv, rows.empty() ? std::ios::trunc : std::ios::app);
  if (!csv) {
    std::cerr << "lifelong_missions: cannot write " << args.csv << "\n";
    return 1;
  }
  if (rows.empty()) csv << header << "\n";
  for (const MissionPlan& p : plan) {
    if (static_cast<size_t>(p.mission) <= rows.size()) continue;  // done before (--resume)
    int fds[2];
    if (pipe(fds) != 0) {
      std::cerr << "lifelong_missions: cannot start mission " << p.mission << ": pipe: " << std::strerror(errno) << "\n";
      return 1;
    }
    const pid_t parent = getpid();
    const pid_t child = fork();
    if (child == 0) {
      // The mission ends with this process (killed, or stopped by a SIGTERM it does not catch):
      // it must not map on and write STORE.next for a run that is over.
      if (prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || getppid() != parent) _exit(4);
      close(fds[0]);
      std::string row;
      int code = 0;
      try {
        row = RunMission(args, p, slam_options, map_options, reduction, pruning, pruning_unreachable);
      } catch (const std::exception& e) {
        row = std::string("error: ") + e.what();
        code = 2;
      }
      if (write(fds[1], row.data(), row.size()) < 0) code = 3;
      close(fds[1]);
      _exit(code);
    }
    close(fds[1]);
    std::string row;
    char buffer[4096];
    for (ssize_t n; (n = read(fds[0], buffer, sizeof(buffer))) > 0;) row.append(buffer, static_cast<size_t>(n));
    close(fds[0]);
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      // A mission killed (the OOM killer, a crash) says nothing itself: say how it ended.
      const std::string how = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                                                        strsignal(WTERMSIG(status)) + ")"
                                                  : "exit code " + std::to_string(WEXITSTATUS(status));
      std::cerr << "lifelong_missions: mission " << p.mission << " failed (" << how << ")"
                << (row.empty() ? std::string() : ": " + row) << "\n";
      return 2;
    }
    csv << p.mission << "," << log_name(p) << "," << row << "\n" << std::flush;
    if (!csv || !SyncFile(args.csv)) {
      std::cerr << "lifelong_missions: cannot write mission " << p.mission << "'s row to " << args.csv
                << "; the store stays at mission " << p.mission - 1 << "\n";
      return 2;
    }
    try {  // the row is on disk: the store may now hold the mission (rename is atomic)
      std::filesystem::rename(NextStorePath(args.store), args.store);
      SyncFile(std::filesystem::absolute(args.store).parent_path().string());
    } catch (const std::exception& e) {
      std::cerr << "lifelong_missions: mission " << p.mission << ": " << e.what() << " (--resume completes it)\n";
      return 2;
    }
    const std::vector<double> values = RowValues(row);
    rows.push_back(values);
    std::fprintf(stderr,
                 "lifelong_missions: %s mission %d/%d (%s%s): %.0f local maps, %.0f created, %.0f pruned, "
                 "%.0f of %.0f graph nodes kept, %.1f s\n",
                 args.variant.c_str(), p.mission, args.missions, log_name(p).c_str(),
                 p.relocalize ? "" : ", no relocalization", values[4], values[5], values[6], values[14], values[3],
                 values[13]);
  }
  // Columns of a row: 0 relocalization, 1 connected, 2 keyframes, 3 graph nodes, 4 local maps,
  // 5 created, 6 pruned, 7 occupied, 8 free, 9 render ms, 10 store MB, 11 RSS MB, 12 prune s, 13 mission s,
  // 14 nodes and 15 edges saved (after the reduction).
  const auto& m10 = rows[std::min<size_t>(9, rows.size() - 1)];
  const auto& last = rows.back();
  double prune_max = 0.0;
  for (const auto& r : rows) prune_max = std::max(prune_max, r[12]);
  std::printf("lifelong variant=%s missions=%d maps_m10=%.0f maps_last=%.0f render_ms_m10=%.1f render_ms_last=%.1f "
              "store_mb_m10=%.2f store_mb_last=%.2f rss_mb_m10=%.0f rss_mb_last=%.0f prune_s_max=%.3f\n",
              args.variant.c_str(), args.missions, m10[4], last[4], m10[9], last[9], m10[10], last[10], m10[11],
              last[11], prune_max);
  return 0;
}
