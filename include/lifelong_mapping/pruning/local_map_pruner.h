// Pruning of redundant local maps (seed 000 Sec. III-D): the largest set S whose removal changes
// the render's quality q by at most ε_q (Eq. 8), built greedily by Algorithm 1 in the order of the
// cost of Eq. 10 (most redundant first), or in the naive order (creation order) for Fig. 4's
// comparison. Among equal costs the newest map comes first: of exact duplicates (a mission that
// repeats one whose maps it could not find) the oldest copy stays, the one later sessions tie to.
//
//   p(s) = gain if s > 1, penalty if s = 1                                   (Eq. 9)
//   Cost(ℓ) = Σ_{(x,y) ∈ ℓ} p(s(x,y)) · s(x,y) + λ u(ℓ)                      (Eq. 10)
//
// with s(x, y) the number of local maps contributing to the cell in the render of all of them,
// the sum over the cells where ℓ contributes, and u(ℓ) from pruning/map_uncertainty.h (Eq. 7).
// q(X) is the number of occupied cells of the render of X (the paper's choice) or, as an option,
// occupied plus free cells. Eq. 8 bounds the change of a count, not of the cells: under the
// default combination a removal can only turn occupied cells free or unknown, so with q =
// occupied cells ε_q = 0 leaves the render's occupied cells as they were. With q = occupied + free
// a wall cell that turns free counts 0 (it is still known), and under the newest-evidence
// combination a cell turning occupied offsets one turning free: there ε_q = 0 keeps the count,
// not every cell.
//
// The constraint is evaluated incrementally (Alg. 1 line 8): the render of L \ S is kept, and a
// candidate's effect is read from the cells it covers only (the render is per-cell counts of
// occupied and free maps, so removing a map is a subtraction). A call costs O(Σ covered cells)
// for two rasterizations per map, not a re-render of all maps per candidate. Under the
// newest-evidence combination (renderer.h) a removal is a subtraction except at the cells where
// the candidate alone held the newest evidence, which are combined again from the maps left over
// them (local_maps::Remove): O(its cells + those cells × the maps in their rows) per candidate,
// every map's raster kept from the first render.
#ifndef LIFELONG_MAPPING_PRUNING_LOCAL_MAP_PRUNER_H_
#define LIFELONG_MAPPING_PRUNING_LOCAL_MAP_PRUNER_H_

#include <map>
#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/renderer.h"

namespace lifelong_mapping {
namespace pruning {

enum class Quality { kOccupied, kOccupiedAndFree };

struct PruningOptions {
  double epsilon_q = 0.0;  // ε_q (cells): the largest allowed |q(L) − q(L \ S)| (Eq. 8)
  double epsilon_q_fraction = 0.0;  // when > 0, ε_q = floor(this · q(L)) instead (a share of the render)
  double gain = 1.0;       // p(s) for s > 1 (Eq. 9)
  double penalty = -10.0;  // p(1), negative: cells only this map holds lower its cost (keep it)
  double lambda = 0.0;     // λ, weight of u(ℓ) in Eq. 10 (per m² + rad²)
  bool sort_by_cost = true;  // false: the naive order (ascending id, i.e. creation order)
  Quality quality = Quality::kOccupied;
  double resolution = 0.05;  // m, the render the constraint is evaluated on
  local_maps::Combination combination = local_maps::Combination::kAnyOccupied;  // c of Eq. 5, as rendered
};

struct PruningCandidate {
  local_maps::LocalMapId id = -1;
  double cost = 0.0;         // Eq. 10
  double uncertainty = 0.0;  // u(ℓ), Eq. 7
  long q_change = 0;         // q(L \ S_i) − q(L \ S) had it been removed when checked
  bool pruned = false;
};

struct PruningResult {
  std::vector<local_maps::LocalMapId> pruned;  // S, in the order added
  std::vector<PruningCandidate> order;         // the maps in the order Algorithm 1 checked them
  size_t maps_before = 0, maps_after = 0;
  long q_before = 0, q_after = 0;              // q(L), q(L \ S)
  double seconds = 0.0;
};

// "" or what is wrong with the options.
std::string ValidatePruningOptions(const PruningOptions& options);

// Algorithm 1 over `maps` (all of L, at their anchors' current poses). `uncertainty` gives u(ℓ)
// by id; maps missing from it count as u = 0. Throws std::invalid_argument for invalid options
// or repeated ids.
PruningResult PruneLocalMaps(const std::vector<local_maps::PlacedLocalMap>& maps,
                             const std::map<local_maps::LocalMapId, double>& uncertainty,
                             const PruningOptions& options);

}  // namespace pruning
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_PRUNING_LOCAL_MAP_PRUNER_H_
