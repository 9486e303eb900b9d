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
  std::vector<cv::Rect> changed;  // kNewest: the cells to combine again
  const cv::Rect bounds(0, 0, grid_.width(), grid_.height());
  std::set<LocalMapId> present;
  for (const PlacedLocalMap& placed : maps) {
    const LocalMapId id = placed.map->id();
    present.insert(id);
    auto it = cache_.find(id);
    if (it != cache_.end() && it->second.version == placed.map->version() && SamePose(it->second.pose, placed.anchor_pose)) {
      continue;
    }
    Entry entry{placed.map->version(), placed.anchor_pose, Rasterize(placed, grid_.origin, resolution_, bounds, newest)};
    if (newest && it != cache_.end()) {  // (a new map is added as under kAnyOccupied)
      changed.push_back(it->second.raster.roi | entry.raster.roi);
    } else {
      if (it != cache_.end()) Accumulate(it->second.raster, -1, &grid_);
      Accumulate(entry.raster, +1, &grid_);
    }
    cache_[id] = std::move(entry);
    ++stats.rasterized;
  }
  for (auto it = cache_.begin(); it != cache_.end();) {
    if (present.count(it->first)) {
      ++it;
      continue;
    }
    if (newest) changed.push_back(it->second.raster.roi);
    else Accumulate(it->second.raster, -1, &grid_);
    it = cache_.erase(it);
    ++stats.removed;
  }
  if (!changed.empty()) {
    std::vector<const Rasterized*> rasters;
    for (const auto& [id, entry] : cache_) rasters.push_back(&entry.raster);
    double area = 0.0;
    for (const cv::Rect& region : changed) area += region.area();
    if (area > 0.5 * grid_.width() * grid_.height()) {
      // Most of the raster changed (an optimization moved every anchor): combine all of it once
      // from the cache instead of each region from every raster over it.
      Recombine(rasters, cv::Rect(0, 0, grid_.width(), grid_.height()), &grid_);
    } else {
      for (const cv::Rect& region : changed) Recombine(rasters, region, &grid_);
    }
  }
  return stats;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
