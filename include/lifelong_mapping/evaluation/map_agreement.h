// Map quality of the adaptive local maps (issue 3's benchmark): the grid rendered from the local
// maps (seed 000 Eq. 6) against one grid built by ray casting every keyframe scan at its final
// optimized pose, cell by cell in the reference's raster, as free / occupied / unknown (Eq. 1).
#ifndef LIFELONG_MAPPING_EVALUATION_MAP_AGREEMENT_H_
#define LIFELONG_MAPPING_EVALUATION_MAP_AGREEMENT_H_

#include <array>
#include <cstddef>
#include <vector>

#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/local_maps/renderer.h"

namespace lifelong_mapping {
namespace evaluation {

struct MapAgreement {
  size_t cells = 0;        // cells of the reference raster
  size_t known = 0;        // cells free or occupied in either grid
  size_t agree_known = 0;  // of those, the same state in both
  // counts[reference][rendered], states in the order unknown, free, occupied.
  std::array<std::array<size_t, 3>, 3> counts{};
  // Agreement over the cells known in either grid (the unknown cells both leave out do not count).
  double PercentKnown() const { return known ? 100.0 * agree_known / known : 100.0; }
  // Agreement over the whole raster.
  double PercentAll() const { return cells ? 100.0 * (cells - known + agree_known) / cells : 100.0; }
};

// Renders `maps` into the reference's raster and compares. O(raster cells + Σ map bounding boxes).
MapAgreement CompareWithReference(const std::vector<local_maps::PlacedLocalMap>& maps,
                                  const grid::OccupancyGrid& reference, const grid::RayCastOptions& options);

}  // namespace evaluation
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_EVALUATION_MAP_AGREEMENT_H_
