// bench_maps: render time of the global grid against the number of local maps L (seed 000 Fig. 3),
// full render and incremental re-render after one anchor moves, on synthetic local maps of 200 x 200
// cells (10 m at 0.05 m) spread over an office floor. Prints one line per L:
//   render L=N cells_per_map=N full_ms=X incremental_ms=X bytes_per_cell=X compressed_bytes_per_cell=X
// then one pruning call over the same maps (`prune L=N pruned=N q_before=N q_after=N seconds=X`),
// and, with --plot FILE.png, draws the curve with the targets (100 ms full at L = 1000, 5 ms incremental).
//   bench_maps [--plot render_curve.png] [L ...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/incremental_renderer.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping/plot/line_plot.h"
#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "../test/core/synthetic_world.h"
#include "tool_arguments.h"

namespace lm = lifelong_mapping;

namespace {
double Ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

int main(int argc, char** argv) {
  if (lifelong_mapping::tools::HelpRequested(argc, argv)) {
    std::printf("bench_maps: render time of the global grid against the number of local maps L (seed 000 Fig. 3),\n"
                "full and incremental, on synthetic local maps, then one pruning call over the same maps.\n"
                "usage: bench_maps [--plot FILE.png] [L ...]\n");
    return 0;
  }
  std::vector<int> sizes;
  std::string plot_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--plot" && i + 1 < argc) {
      plot_path = argv[++i];
    } else if (!arg.empty() && arg[0] != '-') {
      try {
        // 200 x 200 cells each: 20,000 maps are some 3 GB.
        sizes.push_back(static_cast<int>(lm::tools::ParseInteger("a number of local maps", arg, 1, 20000)));
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "bench_maps: %s\nusage: bench_maps [--plot FILE.png] [L ...]\n", e.what());
        return 1;
      }
    } else {
      std::fprintf(stderr, "usage: bench_maps [--plot FILE.png] [L ...]\n");
      return 1;
    }
  }
  if (sizes.empty()) sizes = {10, 100, 1000, 5000};
  // The plot's name and folder are checked now, not after the benchmarks have run.
  if (!plot_path.empty()) {
    if (plot_path.size() < 5 || plot_path.compare(plot_path.size() - 4, 4, ".png") != 0 ||
        std::filesystem::is_directory(plot_path)) {
      std::fprintf(stderr, "bench_maps: --plot %s: not a FILE.png\n", plot_path.c_str());
      return 1;
    }
    const std::filesystem::path folder = std::filesystem::absolute(plot_path).parent_path();
    if (!std::filesystem::is_directory(folder)) {
      std::fprintf(stderr, "bench_maps: --plot %s: no folder %s\n", plot_path.c_str(), folder.c_str());
      return 1;
    }
  }
  lm::plot::Series full_series{"full render", {}, {}, cv::Scalar(180, 90, 0)};
  lm::plot::Series incremental_series{"re-render after one anchor moved", {}, {}, cv::Scalar(0, 140, 0)};
  const lm::testing_data::SyntheticWorld world = lm::testing_data::OfficeFloor();
  lm::local_maps::LocalMapOptions options;
  options.size = 10.0;
  options.resolution = 0.05;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(-10.0, 10.0), uy(-5.0, 5.0), ua(-M_PI, M_PI);
  for (int L : sizes) {
    std::vector<lm::local_maps::LocalMap> maps;
    std::vector<lm::geometry::Pose2> anchors;
    maps.reserve(L);
    for (int i = 0; i < L; ++i) {
      anchors.emplace_back(ux(rng), uy(rng), ua(rng));
      maps.emplace_back(i, i, 0, 0.0, options);
      maps.back().Integrate(world.Scan(anchors.back(), 361, 2 * M_PI - 0.02, 6.0), lm::geometry::Pose2());
    }
    std::vector<lm::local_maps::PlacedLocalMap> placed;
    for (int i = 0; i < L; ++i) placed.push_back({&maps[i], anchors[i]});
    // Full render: median of 5.
    std::vector<double> full;
    for (int k = 0; k < 5; ++k) {
      const auto start = std::chrono::steady_clock::now();
      const lm::local_maps::RenderedGrid grid = lm::local_maps::Render(placed, 0.05);
      full.push_back(Ms(start));
      if (grid.width() == 0) return 1;
    }
    std::sort(full.begin(), full.end());
    // Incremental: one anchor moves; median of 5.
    lm::local_maps::IncrementalRenderer renderer(0.05, 5.0);
    renderer.Update(placed);
    std::vector<double> incremental;
    for (int k = 0; k < 5; ++k) {
      placed[k % L].anchor_pose = lm::geometry::Pose2(placed[k % L].anchor_pose.x + 0.05, placed[k % L].anchor_pose.y,
                                                      placed[k % L].anchor_pose.theta + 0.01);
      const auto start = std::chrono::steady_clock::now();
      renderer.Update(placed);
      incremental.push_back(Ms(start));
    }
    std::sort(incremental.begin(), incremental.end());
    size_t compressed = 0;
    for (int i = 0; i < std::min(L, 50); ++i) compressed += maps[i].Serialize().size();
    const double cells = static_cast<double>(maps[0].width()) * maps[0].height();
    std::printf("render L=%d cells_per_map=%.0f full_ms=%.1f incremental_ms=%.2f bytes_per_cell=%.2f "
                "compressed_bytes_per_cell=%.3f\n",
                L, cells, full[2], incremental[2], maps[0].MemoryBytes() / cells,
                compressed / (cells * std::min(L, 50)));
    // One pruning call (seed 000 Algorithm 1, issue 4's target: ≤ 1 s at L = 1000), ε_q = 0.
    const lm::pruning::PruningResult pruned = lm::pruning::PruneLocalMaps(placed, {}, lm::pruning::PruningOptions());
    std::printf("prune L=%d pruned=%zu q_before=%ld q_after=%ld seconds=%.3f\n", L, pruned.pruned.size(), pruned.q_before,
                pruned.q_after, pruned.seconds);
    // The same under the newest-evidence combination (newest_evidence: renderer.h), the maps
    // made in 50 sessions in turn and recording their cells' sessions.
    {
      lm::local_maps::LocalMapOptions with_sessions = options;
      with_sessions.cell_sessions = true;
      std::vector<lm::local_maps::LocalMap> newest_maps;
      newest_maps.reserve(L);
      for (int i = 0; i < L; ++i) {
        newest_maps.emplace_back(i, i, i % 50, 0.0, with_sessions);
        newest_maps.back().Integrate(world.Scan(placed[i].anchor_pose, 361, 2 * M_PI - 0.02, 6.0), lm::geometry::Pose2());
      }
      std::vector<lm::local_maps::PlacedLocalMap> newest_placed;
      for (int i = 0; i < L; ++i) newest_placed.push_back({&newest_maps[i], placed[i].anchor_pose});
      const auto kNewest = lm::local_maps::Combination::kNewest;
      std::vector<double> newest_full, newest_incremental;
      for (int k = 0; k < 5; ++k) {
        const auto start = std::chrono::steady_clock::now();
        if (lm::local_maps::Render(newest_placed, 0.05, kNewest).width() == 0) return 1;
        newest_full.push_back(Ms(start));
      }
      lm::local_maps::IncrementalRenderer newest_renderer(0.05, 5.0, kNewest);
      newest_renderer.Update(newest_placed);
      for (int k = 0; k < 5; ++k) {
        auto& pose = newest_placed[k % L].anchor_pose;
        pose = lm::geometry::Pose2(pose.x + 0.05, pose.y, pose.theta + 0.01);
        const auto start = std::chrono::steady_clock::now();
        newest_renderer.Update(newest_placed);
        newest_incremental.push_back(Ms(start));
      }
      std::sort(newest_full.begin(), newest_full.end());
      std::sort(newest_incremental.begin(), newest_incremental.end());
      lm::pruning::PruningOptions newest_pruning;
      newest_pruning.combination = kNewest;
      const lm::pruning::PruningResult result = lm::pruning::PruneLocalMaps(newest_placed, {}, newest_pruning);
      std::printf("newest L=%d full_ms=%.1f incremental_ms=%.2f bytes_per_cell=%.2f prune_pruned=%zu prune_seconds=%.3f\n", L,
                  newest_full[2], newest_incremental[2], newest_maps[0].MemoryBytes() / cells, result.pruned.size(),
                  result.seconds);
    }
    std::fflush(stdout);
    full_series.x.push_back(L);
    full_series.y.push_back(full[2]);
    incremental_series.x.push_back(L);
    incremental_series.y.push_back(incremental[2]);
  }
  if (!plot_path.empty()) {
    lm::plot::LinePlot plot;
    plot.title = "Render time against the number of local maps (200 x 200 cells each, one core)";
    plot.x_label = "local maps L";
    plot.y_label = "ms";
    plot.log_x = plot.log_y = true;
    plot.series = {full_series, incremental_series};
    plot.references = {{"target: full render of 1000 maps 100 ms", 100.0, cv::Scalar(0, 0, 200)},
                       {"target: re-render 5 ms", 5.0, cv::Scalar(0, 120, 220)}};
    try {
      plot.WritePng(plot_path);
    } catch (const std::exception& e) {  // OpenCV's or the plot's own: the figures above stand
      std::fprintf(stderr, "bench_maps: cannot write the plot %s: %s\n", plot_path.c_str(), e.what());
      return 2;
    }
    std::printf("plot %s\n", plot_path.c_str());
  }
  return 0;
}
