#include "lifelong_mapping/local_maps/local_maps_options.h"

#include <cmath>
#include <string>

#include "lifelong_mapping/common/option_table.h"

namespace lifelong_mapping {
namespace local_maps {
namespace {

using Table = common::OptionTable<AdaptiveLocalMapsOptions>;

const Table& Options() {
  using O = AdaptiveLocalMapsOptions;
  static const Table table({
      {"sigma_min", Table::Field(&O::sigma_min)},
      {"min_coverage", Table::Field(&O::min_coverage)},
      {"rebuild_min_shift", Table::Field(&O::rebuild_min_shift)},
      {"local_map_size", Table::Of([](O& o) -> auto& { return o.map.size; })},
      {"local_map_resolution", Table::Of([](O& o) -> auto& { return o.map.resolution; })},
      {"max_range", Table::Of([](O& o) -> auto& { return o.map.ray.max_range; })},
      {"no_return_free_range", Table::Of([](O& o) -> auto& { return o.map.ray.no_return_free_range; })},
      {"hit_log_odds", Table::Of([](O& o) -> auto& { return o.map.ray.hit_log_odds; })},
      {"miss_log_odds", Table::Of([](O& o) -> auto& { return o.map.ray.miss_log_odds; })},
      {"min_log_odds", Table::Of([](O& o) -> auto& { return o.map.ray.min_log_odds; })},
      {"max_log_odds", Table::Of([](O& o) -> auto& { return o.map.ray.max_log_odds; })},
      {"occupied_threshold", Table::Of([](O& o) -> auto& { return o.map.ray.occupied_threshold; })},
      {"free_threshold", Table::Of([](O& o) -> auto& { return o.map.ray.free_threshold; })},
  });
  return table;
}

}  // namespace

bool SetOption(const std::string& name, double value, AdaptiveLocalMapsOptions* options) {
  return Options().Set(name, value, options);
}

double GetOption(const std::string& name, const AdaptiveLocalMapsOptions& options) { return Options().Get(name, options); }

std::vector<std::string> OptionNames() { return Options().Names(); }

std::string ValidateOptions(const AdaptiveLocalMapsOptions& o) {
  if (!(o.sigma_min > 0.0)) return "sigma_min must be positive";
  if (!(o.min_coverage >= 0.0 && o.min_coverage <= 1.0)) return "min_coverage must lie in [0, 1]";
  if (!(o.rebuild_min_shift >= 0.0)) return "rebuild_min_shift must not be negative";
  if (!(o.map.size > 0.0) || !(o.map.resolution > 0.0)) return "local_map_size and local_map_resolution must be positive";
  if (o.map.resolution > o.map.size) return "local_map_resolution must be smaller than local_map_size";
  // A map is (size / resolution)² cells: 40 m at 1 cm is 16 million, the most taken.
  if (o.map.size / o.map.resolution > 4000.0) return "local_map_size / local_map_resolution must be at most 4000 cells a side";
  // A grid centred on its frame, whose origin lies on the render lattice, has its cell edges on
  // the lattice only with an even count: with an odd one every render cell would sample a local
  // cell's edge, half a cell off.
  if (const long cells = std::lround(o.map.size / o.map.resolution); cells % 2 != 0) {
    return "local_map_size / local_map_resolution must be an even number of cells (it is " + std::to_string(cells) +
           "; the grid is centred on its anchor and its cell edges must lie on the render lattice)";
  }
  if (!(o.map.ray.max_range > 0.0) || !std::isfinite(o.map.ray.max_range)) return "max_range must be positive and finite";
  // A beam without a return clears up to here: cells past max_range would lie outside what
  // CastBounds and the renderer reckon with.
  if (!(o.map.ray.no_return_free_range >= 0.0 && o.map.ray.no_return_free_range <= o.map.ray.max_range)) {
    return "no_return_free_range must lie in [0, max_range]";
  }
  const int8_t max_units = 127;
  if (std::abs(o.map.ray.min_log_odds) > max_units * LocalMap::kLogOddsPerUnit ||
      std::abs(o.map.ray.max_log_odds) > max_units * LocalMap::kLogOddsPerUnit) {
    return "the log-odds clamps must lie within ±6.35 (one byte per cell)";
  }
  if (!(o.map.ray.miss_log_odds < 0.0 && o.map.ray.hit_log_odds > 0.0)) {
    return "miss_log_odds must be negative and hit_log_odds positive (Eq. 4: a miss lowers a cell, a hit raises it)";
  }
  // Cells hold whole units of kLogOddsPerUnit: a hit or miss that rounds to none changes nothing.
  if (std::abs(o.map.ray.miss_log_odds) < 0.5 * LocalMap::kLogOddsPerUnit ||
      std::abs(o.map.ray.hit_log_odds) < 0.5 * LocalMap::kLogOddsPerUnit) {
    return "hit_log_odds and miss_log_odds must be at least 0.025 in magnitude (cells hold steps of 0.05)";
  }
  if (!(o.map.ray.min_log_odds < 0.0 && o.map.ray.max_log_odds > 0.0)) {
    return "min_log_odds must be negative and max_log_odds positive";
  }
  if (!(o.map.ray.free_threshold < o.map.ray.occupied_threshold)) return "free_threshold must be below occupied_threshold";
  // A never-seen cell (0 log-odds) must read unknown: the renderer skips them (known_bounds).
  if (!(o.map.ray.free_threshold < 0.0 && o.map.ray.occupied_threshold > 0.0)) {
    return "free_threshold must be negative and occupied_threshold positive (0 log-odds is unknown)";
  }
  return "";
}

}  // namespace local_maps
}  // namespace lifelong_mapping
