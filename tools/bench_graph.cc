// bench_graph FILE...: reads each 2D pose graph (g2o or TORO), optimizes it with the SE-Sync cost
// model and prints "graph=NAME cost=X iterations=N wall_s=X", so that the optimizer can be checked
// against the published optima (SE-Sync, Rosen et al. 2019, Table 1).
//   --init file|chordal   initial guess: the file's vertices, missing ones chained along the
//                         odometry (default; reaches the published optimum on all five SE-Sync
//                         graphs), or the chordal initialization SE-Sync uses (fewer iterations)
//   --max-iterations N    Levenberg-Marquardt iteration budget (default 200)
//   --dogleg              Powell's dog leg instead of Levenberg-Marquardt
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "lifelong_mapping/io/graph_file.h"
#include "lifelong_mapping/pose_graph/initialization.h"
#include "lifelong_mapping/pose_graph/optimizer.h"
#include "tool_arguments.h"

namespace {

using namespace lifelong_mapping;

std::string Stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = name.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

int Usage() {
  std::fprintf(stderr, "usage: bench_graph [--init file|chordal] [--max-iterations N] [--dogleg] FILE...\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (lifelong_mapping::tools::HelpRequested(argc, argv)) {
    std::printf("bench_graph: optimizes 2D pose graphs (g2o or TORO) with the SE-Sync cost model and prints\n"
                "graph=NAME cost=X iterations=N wall_s=X per file, to compare with the published optima.\n"
                "usage: bench_graph [--init file|chordal] [--max-iterations N] [--dogleg] FILE...\n");
    return 0;
  }
  std::string init = "file";
  int max_iterations = 200;
  bool dogleg = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--init" && i + 1 < argc) {
      init = argv[++i];
      if (init != "file" && init != "chordal") {
        std::fprintf(stderr, "bench_graph: --init must be file or chordal, not '%s'\n", init.c_str());
        return Usage();
      }
    } else if (arg == "--max-iterations" && i + 1 < argc) {
      try {
        max_iterations = static_cast<int>(lifelong_mapping::tools::ParseInteger(arg, argv[++i], 1));
      } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "bench_graph: %s\n", e.what());
        return Usage();
      }
    } else if (arg == "--dogleg") {
      dogleg = true;
    } else if (!arg.empty() && arg[0] == '-') {
      std::fprintf(stderr, "bench_graph: unknown option '%s'%s\n", arg.c_str(),
                   arg == "--init" || arg == "--max-iterations" ? " without its value" : "");
      return Usage();
    } else {
      files.push_back(arg);
    }
  }
  if (files.empty()) return Usage();
  int status = 0;
  for (const std::string& file : files) {
    try {
      const auto start = std::chrono::steady_clock::now();
      io::GraphFileInfo info;
      pose_graph::PoseGraph graph = io::ReadPoseGraph(file, &info);
      for (const std::string& warning : info.warnings) std::fprintf(stderr, "bench_graph: %s: %s\n", file.c_str(), warning.c_str());
      // An empty or foreign file reads as a graph without edges, whose cost 0 would look optimal.
      if (graph.edges().empty()) {
        throw std::runtime_error(file + ": no edge read (" + std::to_string(info.vertices_read) +
                                 " vertices): not a g2o or TORO 2D pose graph, or cut short");
      }
      if (init == "chordal" && !pose_graph::InitializeChordal(&graph)) {
        std::fprintf(stderr, "bench_graph: %s: chordal initialization failed, using the file's poses\n",
                     file.c_str());
      }
      pose_graph::OptimizerOptions options;
      options.cost_model = pose_graph::CostModel::kSeSync;
      options.loop_closure_huber_scale = 0.0;  // the published objective has no robust loss
      options.max_iterations = max_iterations;
      options.function_tolerance = 1e-12;
      options.gradient_tolerance = 1e-12;
      options.parameter_tolerance = 1e-12;
      options.use_dogleg = dogleg;
      const pose_graph::OptimizerSummary summary = pose_graph::Optimize(options, &graph);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      // Ceres' failure (a non-finite or overflowing term, nothing left to optimize) comes back as
      // iterations -1 or a negative or non-finite cost: no figure to print.
      if (!summary.usable || summary.iterations < 0 || !std::isfinite(summary.final_cost) || summary.final_cost < 0.0) {
        throw std::runtime_error(file + ": the optimization failed (" + summary.report + ")");
      }
      std::printf("graph=%s cost=%.4f iterations=%d wall_s=%.3f\n", Stem(file).c_str(), summary.final_cost,
                  summary.iterations, wall);
      std::fflush(stdout);
      std::fprintf(stderr, "bench_graph: %s: %s, %zu nodes, %zu edges, init=%s, initial cost %.6g, %s\n",
                   file.c_str(), io::GraphFormatName(info.format), graph.nodes().size(), graph.edges().size(),
                   init.c_str(), summary.initial_cost, summary.report.c_str());
    } catch (const std::exception& error) {
      std::fprintf(stderr, "bench_graph: %s\n", error.what());
      status = 2;
    }
  }
  return status;
}
