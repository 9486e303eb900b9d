// Keeps the render of a changing set of local maps current (seed 000 Eq. 6) without redoing it:
// each local map's rasterization is cached by (id, version, anchor pose); an update re-rasterizes
// only the maps that changed, subtracting their old contribution from the counts and adding the
// new, so its cost is that of the changed maps' bounding boxes. Only when a map leaves the raster
// is everything redone on a larger one (Cartographer's occupancy_grid_node and RTAB-Map's
// GlobalMap keep such caches too). Under the newest-evidence combination (renderer.h) a changed
// map's old contribution is removed with Remove (the cells where it alone held the newest
// evidence combined again from the other cached rasters), and when most maps changed the whole
// raster is combined once from the cache.
#ifndef LIFELONG_MAPPING_LOCAL_MAPS_INCREMENTAL_RENDERER_H_
#define LIFELONG_MAPPING_LOCAL_MAPS_INCREMENTAL_RENDERER_H_

#include <map>
#include <vector>

#include "lifelong_mapping/local_maps/renderer.h"

namespace lifelong_mapping {
namespace local_maps {

class IncrementalRenderer {
 public:
  // `margin` (m) is added around the maps when the raster has to grow.
  explicit IncrementalRenderer(double resolution, double margin = 5.0,
                               Combination combination = Combination::kAnyOccupied)
      : resolution_(resolution), margin_(margin), combination_(combination) {}

  struct UpdateStats {
    size_t rasterized = 0;  // maps (re)rasterized
    size_t removed = 0;     // cached maps no longer in the set
    bool full = false;      // the raster was rebuilt
  };
  // Brings the render in line with `maps`, the complete current set.
  UpdateStats Update(const std::vector<PlacedLocalMap>& maps);
  const RenderedGrid& grid() const { return grid_; }

 private:
  struct Entry {
    uint64_t version;
    geometry::Pose2 pose;
    Rasterized raster;
  };
  double resolution_, margin_;
  Combination combination_;
  RenderedGrid grid_;
  std::map<LocalMapId, Entry> cache_;
};

}  // namespace local_maps
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_LOCAL_MAPS_INCREMENTAL_RENDERER_H_
