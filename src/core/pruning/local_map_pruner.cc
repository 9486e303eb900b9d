#include "lifelong_mapping/pruning/local_map_pruner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

namespace lifelong_mapping {
namespace pruning {
namespace {

using local_maps::PlacedLocalMap;
using local_maps::Rasterized;
using local_maps::RenderedGrid;

// A cell's share of q (Eq. 8's quality) in a given state.
int QualityOf(grid::CellState state, Quality quality) {
  if (state == grid::CellState::kOccupied) return 1;
  return quality == Quality::kOccupiedAndFree && state == grid::CellState::kFree ? 1 : 0;
}

long QualityOfGrid(const RenderedGrid& grid, Quality quality) {
  long q = static_cast<long>(grid.CountCells(grid::CellState::kOccupied));
  if (quality == Quality::kOccupiedAndFree) q += static_cast<long>(grid.CountCells(grid::CellState::kFree));
  return q;
}

// Calls visit(state, occupied, free, older) for each cell where the rasterized map contributes
// (state 1 free, 2 occupied) with the grid's counts there (older: 0 unless kNewest). O(covered cells).
template <typename Visit>
void ForEachContribution(const Rasterized& raster, const RenderedGrid& grid, Visit visit) {
  for (int r = 0; r < raster.roi.height; ++r) {
    const uint8_t* states = raster.states.ptr<uint8_t>(r);
    const uint16_t* occupied = grid.occupied.ptr<uint16_t>(r + raster.roi.y) + raster.roi.x;
    const uint16_t* free = grid.free.ptr<uint16_t>(r + raster.roi.y) + raster.roi.x;
    const uint16_t* older = grid.older.empty() ? nullptr : grid.older.ptr<uint16_t>(r + raster.roi.y) + raster.roi.x;
    for (int c = 0; c < raster.roi.width; ++c) {
      if (states[c] != 0) visit(states[c], occupied[c], free[c], older ? older[c] : 0);
    }
  }
}

// Eq. 10's cell sum: Σ p(s) · s over the cells where the map contributes, s from `all`.
double CellCost(const Rasterized& raster, const RenderedGrid& all, const PruningOptions& options) {
  double cost = 0.0;
  ForEachContribution(raster, all, [&](uint8_t, int occupied, int free, int older) {
    const int s = occupied + free + older;
    cost += (s > 1 ? options.gain : options.penalty) * s;  // p(s) · s, Eq. 9
  });
  return cost;
}

// q(L \ (S ∪ {ℓ})) − q(L \ S): the change of q if the map were subtracted from `current`, read
// on its cells only (Eq. 8 / Alg. 1 line 8, evaluated incrementally).
long QualityChange(const Rasterized& raster, const RenderedGrid& current, Quality quality) {
  // (Combination::kAnyOccupied: a subtraction of counts.)
  long change = 0;
  ForEachContribution(raster, current, [&](uint8_t state, int occupied, int free, int) {
    const grid::CellState after = RenderedGrid::StateOf(occupied - (state == 2), free - (state == 1));
    change += QualityOf(after, quality) - QualityOf(RenderedGrid::StateOf(occupied, free), quality);
  });
  return change;
}

}  // namespace

std::string ValidatePruningOptions(const PruningOptions& options) {
  if (!(options.epsilon_q >= 0.0 && std::isfinite(options.epsilon_q))) {
    return "epsilon_q must be a finite number of cells ≥ 0 (an infinite one would prune every map)";
  }
  if (!(options.epsilon_q_fraction >= 0.0 && options.epsilon_q_fraction <= 1.0)) return "epsilon_q_fraction must lie in [0, 1]";
  if (!(options.resolution > 0.0)) return "resolution must be positive";
  if (!std::isfinite(options.gain) || !std::isfinite(options.penalty) || !std::isfinite(options.lambda)) {
    return "gain, penalty and lambda must be finite";
  }
  // Eq. 9-10: a positive gain for cells several maps hold, a negative penalty for a map's own cells,
  // so that a map holding much of its own has a low cost and is tried late; other signs invert that order.
  if (options.gain < 0.0) return "gain must be ≥ 0 (Eq. 9: cells several maps hold make a map more prunable)";
  if (options.penalty > 0.0) return "penalty must be ≤ 0 (Eq. 9: cells only one map holds make it less prunable)";
  if (options.lambda < 0.0) return "lambda must be ≥ 0 (Eq. 10: the weight of the map's uncertainty u)";
  return "";
}

PruningResult PruneLocalMaps(const std::vector<PlacedLocalMap>& maps,
                             const std::map<local_maps::LocalMapId, double>& uncertainty,
                             const PruningOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::string invalid = ValidatePruningOptions(options);
  if (!invalid.empty()) throw std::invalid_argument("pruning: " + invalid);
  std::set<local_maps::LocalMapId> ids;
  for (const PlacedLocalMap& placed : maps) {
    if (!ids.insert(placed.map->id()).second) {
      throw std::invalid_argument("pruning: local map " + std::to_string(placed.map->id()) + " is given twice");
    }
  }
  PruningResult result;
  result.maps_before = maps.size();
  // The render of L: s(x, y) for the costs, and the starting point of the render of L \ S. Maps
  // that share no cell are rendered on rasters of their own (a store of buildings far apart), one
  // per overlapping group; q and the budget stay global, so this is the single-raster algorithm.
  // Under kNewest a removal recombines the candidate's cells from the maps left there, so every
  // map's raster is kept from the render (O(Σ covered cells) of memory); under kAnyOccupied each
  // is resampled where it is read, for its cost and its change of q.
  const bool newest = options.combination == local_maps::Combination::kNewest;
  std::vector<Rasterized> rasters;
  std::vector<RenderedGrid> current;
  std::vector<std::vector<size_t>> members;
  std::vector<size_t> group_of(maps.size());
  for (auto& group : local_maps::RenderGroups(maps, options.resolution, options.combination, newest ? &rasters : nullptr)) {
    for (size_t i : group.members) group_of[i] = current.size();
    result.q_before += QualityOfGrid(group.grid, options.quality);
    current.push_back(std::move(group.grid));
    members.push_back(std::move(group.members));
  }
  auto rasterize = [&](size_t i) {
    const RenderedGrid& grid = current[group_of[i]];
    return local_maps::Rasterize(maps[i], grid.origin, options.resolution, cv::Rect(0, 0, grid.width(), grid.height()),
                                 newest);
  };
  std::vector<bool> removed(maps.size(), false);
  const double epsilon_q = options.epsilon_q_fraction > 0.0
                               ? std::floor(options.epsilon_q_fraction * static_cast<double>(result.q_before))
                               : options.epsilon_q;

  // Alg. 1, lines 2-3: the cost of every local map (Eq. 10).
  std::vector<std::pair<PruningCandidate, size_t>> order;
  order.reserve(maps.size());
  for (size_t i = 0; i < maps.size(); ++i) {
    PruningCandidate candidate;
    candidate.id = maps[i].map->id();
    auto u = uncertainty.find(candidate.id);
    candidate.uncertainty = u == uncertainty.end() ? 0.0 : u->second;
    if (options.sort_by_cost) {
      candidate.cost = CellCost(newest ? rasters[i] : rasterize(i), current[group_of[i]], options) +
                       options.lambda * candidate.uncertainty;
    }
    order.emplace_back(candidate, i);
  }
  // Line 4: descending cost; among equal costs (exact duplicates cost the same) the newest first,
  // so the oldest copy — the one later sessions relocalize against — stays. The naive variant
  // keeps the creation order (ascending id).
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    if (!options.sort_by_cost) return a.first.id < b.first.id;
    if (a.first.cost != b.first.cost) return a.first.cost > b.first.cost;
    return a.first.id > b.first.id;
  });
  // From here on `current` is the render of L \ S. Lines 5-9: add ℓ to S while |q(L) − q(L \ S_i)| ≤ ε_q.
  long q = result.q_before;
  for (auto& [candidate, i] : order) {
    RenderedGrid& grid = current[group_of[i]];
    // The change of q if ℓ left L \ S: under kAnyOccupied read on its cells (a subtraction);
    // under kNewest by removing it from the render there (renderer.h, Remove), put back below if
    // it stays.
    Rasterized raster;
    cv::Mat kept[4];  // kNewest: the render of its roi before
    if (newest) {
      const cv::Rect roi = rasters[i].roi;
      const RenderedGrid before = grid.Region(roi);
      kept[0] = before.occupied.clone(), kept[1] = before.free.clone();
      kept[2] = before.newest.clone(), kept[3] = before.older.clone();
      std::vector<const Rasterized*> others;
      for (size_t j : members[group_of[i]]) {
        if (j != i && !removed[j] && (rasters[j].roi & roi).area() > 0) others.push_back(&rasters[j]);
      }
      const long q_roi = QualityOfGrid(before, options.quality);
      local_maps::Remove(rasters[i], others, &grid);
      candidate.q_change = QualityOfGrid(grid.Region(roi), options.quality) - q_roi;
    } else {
      raster = rasterize(i);
      candidate.q_change = QualityChange(raster, grid, options.quality);
    }
    if (std::abs(static_cast<double>(result.q_before - (q + candidate.q_change))) <= epsilon_q) {
      if (newest) removed[i] = true;
      else local_maps::Accumulate(raster, -1, &grid);
      q += candidate.q_change;
      candidate.pruned = true;
      result.pruned.push_back(candidate.id);
    } else if (newest) {
      RenderedGrid view = grid.Region(rasters[i].roi);
      kept[0].copyTo(view.occupied), kept[1].copyTo(view.free), kept[2].copyTo(view.newest), kept[3].copyTo(view.older);
    }
    result.order.push_back(candidate);
  }
  result.q_after = q;
  result.maps_after = maps.size() - result.pruned.size();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace pruning
}  // namespace lifelong_mapping
