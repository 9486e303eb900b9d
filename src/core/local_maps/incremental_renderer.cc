#include "lifelong_mapping/local_maps/incremental_renderer.h"

#include <cmath>
#include <limits>
#include <set>

namespace lifelong_mapping {
namespace local_maps {

namespace {
bool SamePose(const geometry::Pose2& a, const geometry::Pose2& b) {
  return a.x == b.x && a.y == b.y && a.theta == b.theta;
}
}  // namespace

// Seed 000 Eq. 6 kept current: only the maps whose (id, version, anchor pose) changed are re-counted.
IncrementalRenderer::UpdateStats IncrementalRenderer::Update(const std::vector<PlacedLocalMap>& maps) {
  CheckMapCount(maps.size());
  UpdateStats stats;
  Eigen::Vector2d lo, hi;
  MapsBounds(maps, &lo, &hi);
  const Eigen::Vector2d extent_hi = grid_.origin + Eigen::Vector2d(grid_.width(), grid_.height()) * resolution_;
  const bool fits = !maps.empty() && grid_.width() > 0 && lo.x() >= grid_.origin.x() && lo.y() >= grid_.origin.y() &&
                    hi.x() <= extent_hi.x() && hi.y() <= extent_hi.y();
  if (!fits) {
    // Everything again, on a raster that leaves room to grow.
    stats.full = true;
    cache_.clear();
    if (maps.empty()) {
      grid_ = RenderInto({}, Eigen::Vector2d::Zero(), resolution_, cv::Size(0, 0), combination_);
      return stats;
    }
    const Eigen::Vector2d origin = LatticeFloor(lo - Eigen::Vector2d(margin_, margin_), resolution_);
    const cv::Size size(static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin_) / resolution_)),
                        static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin_) / resolution_)));
    grid_ = RenderInto({}, origin, resolution_, size, combination_);
  }
  const bool newest = combination_ == Combination::kNewest;
  const cv::Rect bounds(0, 0, grid_.width(), grid_.height());
  std::set<LocalMapId> present;
  std::vector<const PlacedLocalMap*> updates;  // the maps new or changed (rasterized one at a time below)
  size_t replaced = 0;                         // of those, the maps in the render already
  for (const PlacedLocalMap& placed : maps) {
    const LocalMapId id = placed.map->id();
    present.insert(id);
    auto it = cache_.find(id);
    if (it != cache_.end() && it->second.version == placed.map->version() && SamePose(it->second.pose, placed.anchor_pose)) {
      continue;
    }
    replaced += it != cache_.end();
    updates.push_back(&placed);
  }
  const auto rasterize = [&](const PlacedLocalMap& placed) {
    return Entry{placed.map->version(), placed.anchor_pose, Rasterize(placed, grid_.origin, resolution_, bounds, newest)};
  };
  std::vector<LocalMapId> gone;
  for (const auto& [id, entry] : cache_) {
    if (!present.count(id)) gone.push_back(id);
  }
  stats.rasterized = updates.size();
  stats.removed = gone.size();
  // The rasters in the render but `excluded` (kNewest: what a removal combines again from).
  const auto others = [&](const Rasterized* excluded) {
    std::vector<const Rasterized*> rasters;
    for (const auto& [id, entry] : cache_) {
      if (&entry.raster != excluded) rasters.push_back(&entry.raster);
    }
    return rasters;
  };
  if (newest && 2 * (replaced + gone.size()) > cache_.size()) {
    // Most maps changed (an optimization moved the anchors): all of the raster combined once.
    for (const PlacedLocalMap* placed : updates) cache_[placed->map->id()] = rasterize(*placed);
    for (LocalMapId id : gone) cache_.erase(id);
    Recombine(others(nullptr), bounds, &grid_);
    return stats;
  }
  // The maps gone first: the counts never hold more maps than the old render or the new one.
  for (LocalMapId id : gone) {
    const Rasterized& raster = cache_.at(id).raster;
    Remove(raster, newest ? others(&raster) : std::vector<const Rasterized*>(), &grid_);
    cache_.erase(id);
  }
  for (const PlacedLocalMap* placed : updates) {
    const LocalMapId id = placed->map->id();
    Entry entry = rasterize(*placed);
    auto it = cache_.find(id);
    if (it != cache_.end()) {
      Remove(it->second.raster, newest ? others(&it->second.raster) : std::vector<const Rasterized*>(), &grid_);
    }
    Accumulate(entry.raster, +1, &grid_);
    cache_[id] = std::move(entry);
  }
  return stats;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
