// lifelong_report: the figures of the lifelong experiment (seed 000 Sec. IV) from the CSVs that
// lifelong_missions wrote for the variants none, naive and sorted (the same missions): one line per
// variant, with the occupied / free deviations against the unpruned run,
//   lifelong variant=V missions=N maps_m10=N maps_last=N occ_dev_max_pct=X free_dev_max_pct=X
//            render_ms_m10=X render_ms_last=X store_mb_m10=X store_mb_last=X rss_mb_m10=X
//            rss_mb_last=X prune_s_max=X
// and PNG plots like the paper's: local maps per mission for each variant (Fig. 2 and 4), occupied
// and free cells per mission with and without pruning (Fig. 5), render time, store size and
// resident memory per mission.
// With --store FILE (the unpruned run's store), also the local maps that cost-sorted pruning
// leaves of its final set for several ε_q (like seed 000 Fig. 8), one line each and a plot, under
// the combination of Eq. 5 the missions rendered with (newest_evidence of --local-maps-config, the
// file lifelong_missions was given).
//   lifelong_report --none none.csv --naive naive.csv --sorted sorted.csv --out DIR [--store none.db]
//                   [--local-maps-config local_maps.yaml]
#include <algorithm>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping/plot/line_plot.h"
#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "lifelong_mapping/store/map_store.h"
#include "local_maps_config.h"
#include "tool_arguments.h"

namespace lm = lifelong_mapping;

namespace {

// A CSV of lifelong_missions: column name → values, one per mission.
using Table = std::map<std::string, std::vector<double>>;

// The names, comma-separated (a CSV header, for messages).
std::string JoinNames(const std::vector<std::string>& names) {
  std::string joined;
  for (const std::string& name : names) joined += (joined.empty() ? "" : ",") + name;
  return joined;
}

// `logs` (optional) gets the log column, one name per mission. Throws naming the file, the row or
// the column for a CSV cut short, a field that is not a number, or a column the report needs.
Table ReadCsv(const std::string& path, std::vector<std::string>* logs = nullptr) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string f; std::getline(header, f, ',');) names.push_back(f);
  Table table;
  size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(row);
    if (in.eof()) throw std::runtime_error(where + ": the last row does not end its line (cut short)");
    std::stringstream fields(line);
    size_t i = 0;
    for (std::string f; std::getline(fields, f, ','); ++i) {
      if (i >= names.size()) throw std::runtime_error(where + ": too many fields");
      if (names[i] == "log") {
        if (logs) logs->push_back(f);
        continue;
      }
      try {
        table[names[i]].push_back(lm::tools::ParseNumber("column " + names[i], f));
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where + ": " + e.what());
      }
    }
    // Every column as long as the others: a row cut short (a run killed while writing) is refused.
    if (i != names.size()) {
      throw std::runtime_error(where + ": " + std::to_string(i) + " fields, the header has " +
                               std::to_string(names.size()));
    }
  }
  // The columns the report reads (stored_nodes and relocalization are optional: older CSVs).
  for (const char* column : {"mission", "local_maps", "occupied", "free", "render_ms", "store_mb", "rss_mb", "prune_s",
                             "mission_s"}) {
    if (std::find(names.begin(), names.end(), column) == names.end()) {
      throw std::runtime_error(path + ": no column '" + column + "' in the header (" + JoinNames(names) + ")");
    }
  }
  if (table["mission"].empty()) throw std::runtime_error(path + ": no missions");
  return table;
}

double At10(const std::vector<double>& v) { return v[std::min<size_t>(9, v.size() - 1)]; }

// The largest |pruned − unpruned| / unpruned over the missions, in percent.
double MaxDeviation(const std::vector<double>& pruned, const std::vector<double>& unpruned) {
  double worst = 0.0;
  for (size_t i = 0; i < std::min(pruned.size(), unpruned.size()); ++i) {
    if (unpruned[i] > 0) worst = std::max(worst, 100.0 * std::abs(pruned[i] - unpruned[i]) / unpruned[i]);
  }
  return worst;
}

// Fig. 8-like: cost-sorted pruning of the final unpruned set for several ε_q (a share of q).
void EpsilonSweep(const std::string& store_path, const std::string& out, lm::local_maps::Combination combination) {
  lm::local_maps::LocalMapOptions map_options = lm::local_maps::AdaptiveLocalMapsOptions().map;
  map_options.cell_sessions = combination == lm::local_maps::Combination::kNewest;  // read by that render
  lm::store::MapSnapshot snapshot = lm::store::LoadStore(store_path, map_options);
  for (auto& m : snapshot.local_maps) m.Unpack();  // pruned 8 times: decode each map once, not 24 times
  std::vector<lm::local_maps::PlacedLocalMap> placed;
  std::vector<const lm::local_maps::LocalMap*> pointers;
  for (const auto& m : snapshot.local_maps) {
    if (!snapshot.graph.HasNode(m.anchor())) continue;
    placed.push_back({&m, snapshot.graph.node(m.anchor()).pose});
    pointers.push_back(&m);
  }
  const auto u = lm::pruning::LocalMapUncertainties(snapshot.graph, pointers, 100.0);
  lm::plot::Series left{"local maps left (cost-sorted pruning)", {}, {}, cv::Scalar(200, 90, 0)};
  for (double pct : {0.0, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0}) {
    lm::pruning::PruningOptions options;
    options.epsilon_q_fraction = pct / 100.0;  // of q(L), which the pruner renders (per building)
    options.combination = combination;
    const auto result = lm::pruning::PruneLocalMaps(placed, u, options);
    const long q = result.q_before;
    options.epsilon_q = std::floor(options.epsilon_q_fraction * static_cast<double>(q));
    std::printf("epsilon_q_pct=%.2f epsilon_q=%.0f local_maps=%zu left=%zu q_loss_pct=%.2f\n", pct, options.epsilon_q,
                result.maps_before, result.maps_after, q ? 100.0 * (result.q_before - result.q_after) / q : 0.0);
    left.x.push_back(pct);
    left.y.push_back(static_cast<double>(result.maps_after));
  }
  lm::plot::LinePlot plot;
  plot.title = "Local maps left of " + std::to_string(placed.size()) + " for each epsilon_q (seed 000 Fig. 8)";
  plot.x_label = "epsilon_q (% of the occupied cells)";
  plot.y_label = "local maps";
  plot.series = {left};
  plot.WritePng(out + "/epsilon_q.png");
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> paths;
  std::string out, store_path;
  std::string local_maps_config;
  const char* usage =
      "usage: lifelong_report --none none.csv [--naive naive.csv] [--sorted sorted.csv] --out DIR [--store none.db]\n"
      "                       [--local-maps-config local_maps.yaml]\n";
  if (lm::tools::HelpRequested(argc, argv)) {
    std::cout << "lifelong_report: the figures of the lifelong experiment (seed 000 Sec. IV) from lifelong_missions'\n"
                 "CSVs: one line per variant (deviations against the unpruned run) and PNG plots (local maps,\n"
                 "occupied / free cells, render time, store size, memory per mission); with --store, the maps\n"
                 "cost-sorted pruning leaves for several epsilon_q (Fig. 8).\n"
              << usage;
    return 0;
  }
  for (int i = 1; i < argc; i += 2) {
    const std::string arg = argv[i];
    const std::string problem = lm::tools::OptionProblem(
        arg, {"--out", "--store", "--local-maps-config", "--none", "--naive", "--sorted"}, i + 1 < argc);
    if (!problem.empty()) {
      std::cerr << "lifelong_report: " << problem << "\n" << usage;
      return 1;
    }
    if (arg == "--out") out = argv[i + 1];
    else if (arg == "--store") store_path = argv[i + 1];
    else if (arg == "--local-maps-config") local_maps_config = argv[i + 1];
    else if (arg == "--none" || arg == "--naive" || arg == "--sorted") paths[arg.substr(2)] = argv[i + 1];
    else {
      std::cerr << "lifelong_report: unknown argument " << arg << "\n" << usage;
      return 1;
    }
  }
  if (out.empty() || paths.count("none") == 0) {
    std::cerr << usage;
    return 1;
  }
  lm::local_maps::Combination combination = lm::local_maps::Combination::kAnyOccupied;
  try {
    // Read as lifelong_missions reads it (a misspelt name refused alike); only newest_evidence matters here.
    combination = lm::tools::LoadLocalMapsConfig(local_maps_config).pruning.combination;
    std::map<std::string, Table> tables;
    std::map<std::string, std::vector<std::string>> logs;
    for (const auto& [variant, path] : paths) tables[variant] = ReadCsv(path, &logs[variant]);
    std::filesystem::create_directories(out);  // once the CSVs are read: a failure leaves no empty folder
    // The deviations compare mission by mission: every variant must have run the missions of the
    // unpruned run, log for log (the same --log list, --seed, --dropout, --missions).
    for (const auto& [variant, variant_logs] : logs) {
      // The logs, and which missions relocalized (the dropout draws: another --seed or --dropout
      // can replay the logs in the same order).
      const Table& t = tables.at(variant);
      const bool same_draws = !t.count("relocalization") || !tables.at("none").count("relocalization") ||
                              t.at("relocalization") == tables.at("none").at("relocalization");
      if (variant_logs != logs.at("none") || !same_draws) {
        throw std::runtime_error(paths.at(variant) + " holds other missions than " + paths.at("none") + " (" +
                                 std::to_string(variant_logs.size()) + " against " + std::to_string(logs.at("none").size()) +
                                 " missions, or other logs or dropout draws): same --log list, --seed, --dropout and --missions?");
      }
    }
    const Table& none = tables.at("none");
    const std::map<std::string, cv::Scalar> colors = {
        {"none", cv::Scalar(40, 40, 220)}, {"naive", cv::Scalar(40, 160, 40)}, {"sorted", cv::Scalar(200, 90, 0)}};
    for (const auto& [variant, t] : tables) {
      std::printf("lifelong variant=%s missions=%zu maps_m10=%.0f maps_last=%.0f occ_dev_max_pct=%.2f free_dev_max_pct=%.2f "
                  "render_ms_m10=%.1f render_ms_last=%.1f store_mb_m10=%.2f store_mb_last=%.2f rss_mb_m10=%.0f "
                  "rss_mb_last=%.0f prune_s_max=%.3f\n",
                  variant.c_str(), t.at("mission").size(), At10(t.at("local_maps")), t.at("local_maps").back(),
                  MaxDeviation(t.at("occupied"), none.at("occupied")), MaxDeviation(t.at("free"), none.at("free")),
                  At10(t.at("render_ms")), t.at("render_ms").back(), At10(t.at("store_mb")), t.at("store_mb").back(),
                  At10(t.at("rss_mb")), t.at("rss_mb").back(),
                  *std::max_element(t.at("prune_s").begin(), t.at("prune_s").end()));
    }
    // What graph reduction bounds (not part of the line): nodes stored and mission time.
    for (const auto& [variant, t] : tables) {
      if (!t.count("stored_nodes")) continue;  // a CSV of before the reduction
      std::printf("lifelong_graph variant=%s stored_nodes_m10=%.0f stored_nodes_last=%.0f mission_s_m10=%.1f mission_s_last=%.1f\n",
                  variant.c_str(), At10(t.at("stored_nodes")), t.at("stored_nodes").back(), At10(t.at("mission_s")),
                  t.at("mission_s").back());
    }
    // Per-mission figures that depend on the log replayed (memory, mission time), compared per
    // log: its first mission from mission 10 on against its last, and like with like over its
    // relocalized missions from mission 10 on (a dropout mission loads no prior submaps, and
    // needs less memory): the first, the largest and the last.
    for (const auto& [variant, t] : tables) {
      std::map<std::string, std::vector<size_t>> missions_of;
      for (size_t i = 0; i < logs[variant].size(); ++i) missions_of[logs[variant][i]].push_back(i);
      for (const auto& [log, rows] : missions_of) {
        std::string name = log;
        std::replace(name.begin(), name.end(), ' ', '_');  // one key=value token
        auto first10 = std::find_if(rows.begin(), rows.end(), [](size_t i) { return i >= 9; });
        if (first10 == rows.end()) continue;
        std::printf("lifelong_log variant=%s log=%s missions=%zu from_mission=%zu rss_mb_first=%.0f rss_mb_last=%.0f "
                    "mission_s_first=%.1f mission_s_last=%.1f\n",
                    variant.c_str(), name.c_str(), rows.size(), *first10 + 1, t.at("rss_mb")[*first10],
                    t.at("rss_mb")[rows.back()], t.at("mission_s")[*first10], t.at("mission_s")[rows.back()]);
        if (!t.count("relocalization")) continue;
        std::vector<double> rss;  // of the relocalized missions from mission 10 on
        for (auto it = first10; it != rows.end(); ++it) {
          if (t.at("relocalization")[*it] > 0.5) rss.push_back(t.at("rss_mb")[*it]);
        }
        if (rss.empty() || !(rss.front() > 0.0)) continue;
        std::printf("lifelong_log_relocalized variant=%s log=%s missions=%zu rss_mb_first=%.0f rss_mb_max=%.0f "
                    "rss_mb_last=%.0f rss_growth_pct=%.1f\n",
                    variant.c_str(), name.c_str(), rss.size(), rss.front(), *std::max_element(rss.begin(), rss.end()),
                    rss.back(), 100.0 * (*std::max_element(rss.begin(), rss.end()) / rss.front() - 1.0));
      }
    }
    // One plot per quantity, a series per variant.
    const std::vector<std::tuple<std::string, std::string, std::string, bool>> plots = {
        {"local_maps", "Local maps per mission (seed 000 Fig. 2, 4)", "local maps", true},
        {"render_ms", "Render time of the global grid per mission", "ms", false},
        {"store_mb", "Map store size on disk per mission", "MB", false},
        {"rss_mb", "Peak resident memory of a mission", "MB", false},
        {"stored_nodes", "Graph nodes in the store after each mission", "nodes", false},
        {"mission_s", "Wall time of a mission", "s", false}};
    for (const auto& [column, title, unit, log_y] : plots) {
      if (!none.count(column)) continue;
      lm::plot::LinePlot plot;
      plot.title = title;
      plot.x_label = "mission";
      plot.y_label = unit;
      plot.log_y = log_y;
      for (const auto& [variant, t] : tables) {
        if (!t.count(column)) continue;  // an older CSV without it
        plot.series.push_back({variant == "none" ? "no pruning" : variant + " pruning", t.at("mission"), t.at(column),
                               colors.at(variant)});
      }
      plot.WritePng(out + "/" + column + ".png");
    }
    // Fig. 5: occupied and free cells with and without (cost-sorted) pruning.
    const std::string pruned = tables.count("sorted") ? "sorted" : tables.rbegin()->first;
    for (const std::string column : {"occupied", "free"}) {
      lm::plot::LinePlot plot;
      plot.title = column + " cells of the render per mission (seed 000 Fig. 5)";
      plot.x_label = "mission";
      plot.y_label = "cells";
      plot.series.push_back({"no pruning", none.at("mission"), none.at(column), colors.at("none")});
      plot.series.push_back({pruned + " pruning", tables.at(pruned).at("mission"), tables.at(pruned).at(column),
                             colors.at(pruned)});
      plot.WritePng(out + "/" + column + ".png");
    }
    if (!store_path.empty()) EpsilonSweep(store_path, out, combination);
    std::printf("plots in %s: local_maps.png occupied.png free.png render_ms.png store_mb.png rss_mb.png stored_nodes.png "
                "mission_s.png%s\n", out.c_str(),
                store_path.empty() ? "" : " epsilon_q.png");
  } catch (const std::exception& e) {
    std::cerr << "lifelong_report: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
