// store_info: what a map store holds, and what its map looks like. Prints the session log, the
// graph (nodes per session, edges per type), the keyframe scans and the local maps; with --out,
// writes the render of the local maps at their anchors' stored poses as PREFIX_N.pgm/.yaml/.png,
// one per building (group of overlapping maps, local_maps::OverlappingGroups), by the newest
// evidence with --newest-evidence (local_maps/renderer.h; the maps' cell sessions are read).
//
//   store_info STORE [--out PREFIX] [--resolution 0.05] [--newest-evidence]
//
// The store is only read (a damaged or foreign file is refused, as a mission would refuse it), except
// that SQLite rolls back the journal of a save that was interrupted, as any open of the store does.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping/store/map_store.h"
#include "tool_arguments.h"

namespace lm = lifelong_mapping;

// The thresholds a stored map's log-odds are read with (the bytes carry the log-odds only): those
// of config/local_maps.yaml, whose defaults AdaptiveLocalMapsOptions holds.
lm::local_maps::LocalMapOptions MapOptions(bool cell_sessions) {
  lm::local_maps::LocalMapOptions options = lm::local_maps::AdaptiveLocalMapsOptions().map;
  options.cell_sessions = cell_sessions;
  return options;
}

int main(int argc, char** argv) {
  const char* usage = "usage: store_info STORE [--out PREFIX] [--resolution 0.05] [--newest-evidence]\n";
  std::string path, out;
  double resolution = 0.05;
  bool newest_evidence = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << "store_info: what a map store holds (sessions, graph nodes and edges, keyframe scans, local maps)\n"
                   "and, with --out, the render of its local maps as PREFIX_N.pgm/.yaml/.png, one per building\n"
                   "(with --newest-evidence, the newest evidence deciding each cell, as newest_evidence: true renders).\n"
                   "The store is only read (except that SQLite rolls back an interrupted save's journal).\n"
                << usage;
      return 0;
    }
    if (arg.empty() || arg[0] != '-') {  // the store, before or after the options
      if (!path.empty()) {
        std::cerr << "store_info: one store at a time (" << path << ", " << arg << ")\n" << usage;
        return 1;
      }
      path = arg;
      continue;
    }
    if (arg == "--newest-evidence") {
      newest_evidence = true;
      continue;
    }
    if (const std::string problem = lm::tools::OptionProblem(arg, {"--out", "--resolution"}, i + 1 < argc); !problem.empty()) {
      std::cerr << "store_info: " << problem << "\n" << usage;
      return 1;
    }
    if (arg == "--out") {
      out = argv[++i];
      // Its folder is checked now, not after the report was printed.
      const std::filesystem::path folder = std::filesystem::path(out).parent_path();
      if (!folder.empty() && !std::filesystem::is_directory(folder)) {
        std::cerr << "store_info: --out " << out << ": there is no folder " << folder.string() << "\n";
        return 1;
      }
    }
    else if (arg == "--resolution") {
      try {
        resolution = lm::tools::ParseNumber(arg, argv[++i]);
      } catch (const std::invalid_argument& e) {
        std::cerr << "store_info: " << e.what() << "\n";
        return 1;
      }
      if (!(resolution >= lm::grid::kMinResolution && resolution <= 1.0)) {
        std::cerr << "store_info: --resolution must lie in [0.005, 1] m\n";
        return 1;
      }
    }
    else {
      std::cerr << "store_info: unknown argument " << arg << "\n" << usage;
      return 1;
    }
  }
  if (path.empty()) {
    std::cerr << usage;
    return 1;
  }
  try {
    if (!std::filesystem::exists(path)) throw lm::store::StoreError("no store at " + path + ": no such file");
    if (!lm::store::StoreExists(path)) {
      throw lm::store::StoreError(path + " holds no map yet: a new store (an empty file, or no table in it), nothing saved in it");
    }
    const lm::store::MapSnapshot snapshot = lm::store::LoadStore(path, MapOptions(newest_evidence));
    std::printf("store %s: %.2f MB\n", path.c_str(), lm::store::StoreBytes(path) / 1e6);
    std::printf("sessions %zu\n", snapshot.sessions.size());
    for (const auto& s : snapshot.sessions) {
      std::printf("  session %d: %.1f .. %.1f s, %s\n", s.id, s.started, s.ended, s.note.c_str());
    }
    std::map<int32_t, size_t> per_session;
    for (const auto& [id, node] : snapshot.graph.nodes()) ++per_session[node.session];
    std::printf("graph nodes %zu (", snapshot.graph.nodes().size());
    for (const auto& [session, n] : per_session) std::printf(" s%d:%zu", session, n);
    std::map<std::string, size_t> per_type;
    for (const auto& e : snapshot.graph.edges()) ++per_type[lm::pose_graph::EdgeTypeName(e.type)];
    std::printf(" ), edges %zu (", snapshot.graph.edges().size());
    for (const auto& [type, n] : per_type) std::printf(" %s:%zu", type.c_str(), n);
    std::printf(" ), keyframe scans %zu, local maps %zu\n", snapshot.scans.size(), snapshot.local_maps.size());

    std::vector<lm::local_maps::PlacedLocalMap> placed;
    for (const auto& m : snapshot.local_maps) placed.push_back({&m, snapshot.graph.node(m.anchor()).pose});
    const auto groups = lm::local_maps::RenderGroups(placed, resolution, lm::local_maps::CombinationOf(newest_evidence));
    for (size_t g = 0; g < groups.size(); ++g) {
      const lm::local_maps::RenderedGrid& render = groups[g].grid;
      std::printf("building %zu: %zu local maps, %d x %d cells from (%.1f, %.1f), %zu occupied, %zu free\n", g,
                  groups[g].members.size(), render.width(), render.height(), render.origin.x(), render.origin.y(),
                  render.CountCells(lm::grid::CellState::kOccupied), render.CountCells(lm::grid::CellState::kFree));
      if (out.empty()) continue;
      for (const auto& file : lm::grid::WriteMapFiles(out + "_" + std::to_string(g), render.ToImage(), render.origin,
                                                      resolution)) {
        std::printf("  wrote %s\n", file.c_str());
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "store_info: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
