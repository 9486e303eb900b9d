// config/local_maps.yaml as the offline tools read it: the options of the adaptive local maps, of
// the store's graph reduction and of pruning (gain, penalty, λ, u of unreachable maps, the
// combination of Eq. 5), validated; the node's own parameters (frames, topics, periods) skipped.
// lifelong_missions runs its missions with it and lifelong_report its ε_q sweep, so both take a
// file the same way and refuse a misspelt name alike.
#ifndef LIFELONG_MAPPING_TOOLS_LOCAL_MAPS_CONFIG_H_
#define LIFELONG_MAPPING_TOOLS_LOCAL_MAPS_CONFIG_H_

#include <stdexcept>
#include <string>

#include "lifelong_mapping/local_maps/local_maps_options.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping/pose_graph/graph_reduction.h"
#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "tool_arguments.h"

namespace lifelong_mapping {
namespace tools {

struct LocalMapsConfig {
  local_maps::AdaptiveLocalMapsOptions maps;
  pose_graph::GraphReductionOptions reduction;   // store_place_*
  pruning::PruningOptions pruning;               // prune_gain, prune_penalty, prune_lambda, newest_evidence
  double unreachable_uncertainty = 100.0;        // prune_unreachable_uncertainty
};

// The defaults for "" ; throws std::runtime_error or std::invalid_argument naming `path` for a
// file that cannot be read, a name no option has, or a value out of its range.
// (prune_sort_by_cost and prune_epsilon_q_pct are the node's; the tools take them as arguments.)
inline LocalMapsConfig LoadLocalMapsConfig(const std::string& path) {
  LocalMapsConfig config;
  if (path.empty()) return config;
  LoadConfig(path, [&](const std::string& n, double v) {
    if (n == "store_place_radius") return config.reduction.place_radius = v, true;
    if (n == "store_place_heading") return config.reduction.place_heading = v, true;
    if (n == "prune_gain") return config.pruning.gain = v, true;
    if (n == "prune_penalty") return config.pruning.penalty = v, true;
    if (n == "prune_lambda") return config.pruning.lambda = v, true;
    if (n == "prune_unreachable_uncertainty") return config.unreachable_uncertainty = v, true;
    if (n == "newest_evidence") return config.pruning.combination = local_maps::CombinationOf(v != 0.0), true;
    return local_maps::SetOption(n, v, &config.maps);
  }, LocalMapsNodeParameters());
  config.maps.map.cell_sessions = config.pruning.combination == local_maps::Combination::kNewest;  // read by that render
  if (const std::string invalid = local_maps::ValidateOptions(config.maps); !invalid.empty()) {
    throw std::invalid_argument(path + ": " + invalid);
  }
  if (const std::string invalid = pose_graph::ValidateGraphReductionOptions(config.reduction); !invalid.empty()) {
    throw std::invalid_argument(path + ": store_place_*: " + invalid);
  }
  std::string bad = pruning::ValidatePruningOptions(config.pruning);
  if (bad.empty()) bad = pruning::ValidateUnreachableUncertainty(config.unreachable_uncertainty);
  if (!bad.empty()) throw std::invalid_argument(path + ": prune_*: " + bad);
  return config;
}

}  // namespace tools
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_TOOLS_LOCAL_MAPS_CONFIG_H_
