// The global grid G (seed 000 Eq. 5-6) rendered from any subset of local maps at their anchors'
// current poses, with the per-cell count s(x, y) of contributing local maps that pruning needs
// (Eq. 9). Each local map is sampled into the global raster (nearest neighbour through the
// inverse of its grid pose, fixed point, over the cells it covers only): O(Σ covered cells).
//
// Combination function c (Eq. 5), our choice (the default, Combination::kAnyOccupied): a cell is
// occupied if any contributing local map holds it occupied, else free if any holds it free, else
// unknown; s(x, y) counts the maps that hold it free or occupied. The render is kept as two per-cell counts (maps occupied there, maps
// free there), so it is linear — one map's contribution can be subtracted exactly (incremental
// renderer, pruning) — and idempotent: an exact duplicate of a map never changes the render, so
// the redundant maps of repeated visits can be pruned with ε_q = 0 (the property pruning needs).
// The price: an obstacle seen from one place survives free space seen from another (a moved
// chair stays until its map is pruned or refreshed), and evidence too weak in each of two maps
// does not add up. (The sum of log-odds was tried: it agrees with one grid of the same scans
// within 0.3 points more on SENA, but makes every duplicate non-redundant.)
//
// Combination::kNewest (ours, an option): the maps whose evidence at the cell is newest decide it
// (LocalMap's cell sessions: the session of the last scan cast through the cell), any occupied
// among them winning; older maps there only count in s(x, y). Eq. 5's c_t takes "a sequence of
// occupancy estimates of one cell for various t": this one keeps the latest. A wall that a later
// mission sees as free space (a door opened) is free in the render, and a stale map of an earlier
// visit (a mission that could not relocalize) stops holding cells that newer maps hold: it can be
// pruned. Still idempotent (an exact duplicate changes nothing), but not linear: one map's
// contribution cannot always be subtracted: where it alone held the newest evidence the cells are
// combined again from the other maps' rasters (Remove), O(those cells × the maps in their rows).
#ifndef LIFELONG_MAPPING_LOCAL_MAPS_RENDERER_H_
#define LIFELONG_MAPPING_LOCAL_MAPS_RENDERER_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/local_maps/local_map.h"

namespace lifelong_mapping {
namespace local_maps {

// The combination function c of Eq. 5 (see above).
enum class Combination { kAnyOccupied, kNewest };
// The combination the parameter newest_evidence names.
inline Combination CombinationOf(bool newest_evidence) {
  return newest_evidence ? Combination::kNewest : Combination::kAnyOccupied;
}

// A local map with the current pose of its anchor node in the global (map) frame.
struct PlacedLocalMap {
  const LocalMap* map = nullptr;
  geometry::Pose2 anchor_pose;
};

// The most local maps one render combines: a cell's counts are 16 bits (CV_16U), and no count
// can exceed the number of maps. Every render refuses more (std::length_error).
constexpr size_t kMaxMapsPerRender = 65535;
void CheckMapCount(size_t maps);

struct RenderedGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // corner of cell (0, 0), map frame
  double resolution = 0.05;
  Combination combination = Combination::kAnyOccupied;
  // kAnyOccupied: the local maps holding the cell occupied, and free. kNewest: those among the
  // maps whose evidence there is newest.
  cv::Mat occupied;  // CV_16U
  cv::Mat free;      // CV_16U
  // kNewest only (empty otherwise): the session of the newest evidence, and the number of
  // contributing maps whose evidence is older (CV_16U).
  cv::Mat newest, older;
  // Eq. 1 / Eq. 6 state of cell (col, row) under the combination function above.
  grid::CellState State(int col, int row) const {
    return StateOf(occupied.at<uint16_t>(row, col), free.at<uint16_t>(row, col));
  }
  // The state of a cell that `occupied_maps` maps hold occupied and `free_maps` free.
  static grid::CellState StateOf(int occupied_maps, int free_maps);
  // s(x, y): local maps that contribute to the cell (free or occupied there).
  int Count(int col, int row) const {
    return occupied.at<uint16_t>(row, col) + free.at<uint16_t>(row, col) + (older.empty() ? 0 : older.at<uint16_t>(row, col));
  }
  // A view of the cells of `rect` (shares the counts).
  RenderedGrid Region(const cv::Rect& rect) const;
  size_t CountCells(grid::CellState state) const;
  // Masks (CV_8U, 255 where true) of the occupied and the free cells.
  cv::Mat OccupiedMask() const;
  cv::Mat FreeMask() const;
  // nav_msgs/OccupancyGrid data: row-major from the origin, -1 unknown, 0 free, 100 occupied.
  std::vector<int8_t> ToOccupancyData() const;
  // map_server image: 0 occupied, 254 free, 205 unknown, row 0 at the top (grid::WriteMapFiles).
  cv::Mat ToImage() const;
  int width() const { return occupied.cols; }
  int height() const { return occupied.rows; }
};

// The pose of a placed map's grid frame in the map frame: anchor pose ⊕ frame_in_anchor.
geometry::Pose2 GridPose(const PlacedLocalMap& placed);

// The map-frame axis-aligned bounding box of a placed local map.
void MapBounds(const PlacedLocalMap& placed, Eigen::Vector2d* lo, Eigen::Vector2d* hi);
// The union of those boxes over a set of maps.
void MapsBounds(const std::vector<PlacedLocalMap>& maps, Eigen::Vector2d* lo, Eigen::Vector2d* hi);
// The map-frame box of a placed map's known rectangle (LocalMap::known_bounds: every cell it can
// contribute lies inside), grown by `margin` on each side; false for a map never written.
bool KnownBounds(const PlacedLocalMap& placed, double margin, Eigen::Vector2d* lo, Eigen::Vector2d* hi);

// The maps in groups whose known boxes (KnownBounds) overlap, or come within `margin` of each
// other, transitively: maps of different groups share no cell, so each group can be rendered and
// pruned on its own raster — a store holding several buildings far apart then never allocates the
// empty space between them. A map never written is placed by its whole grid. Indices into `maps`,
// each group ascending, groups by their first index. O(L log L + pairs overlapping in x) by a
// sweep along x.
std::vector<std::vector<size_t>> OverlappingGroups(const std::vector<PlacedLocalMap>& maps, double margin);

// One render per group of OverlappingGroups (margin: two cells), in the groups' order, with the
// maps' indices of each: a store of several buildings rendered building by building. With
// `rasters`, it is resized to maps.size() and holds every map's Rasterize on its group's grid (with
// sessions under kNewest), the same rasters the render was summed from: a caller that needs them
// (the pruner under kNewest) does not resample each map a second time. O(Σ covered cells) of memory.
struct Rasterized;
struct GroupRender {
  std::vector<size_t> members;  // indices into the maps given
  RenderedGrid grid;
};
std::vector<GroupRender> RenderGroups(const std::vector<PlacedLocalMap>& maps, double resolution,
                                      Combination combination = Combination::kAnyOccupied,
                                      std::vector<Rasterized>* rasters = nullptr);

// The lattice point (a multiple of `resolution` in x and y) at or below `point`. Every render
// starts its raster on this lattice, so renders of any subsets, and the incremental renderer's,
// put a local map's cells into the same global cells and compare cell for cell.
Eigen::Vector2d LatticeFloor(const Eigen::Vector2d& point, double resolution);

// One local map resampled into a global raster: the bounding box there of its known cells
// (LocalMap::known_bounds; empty for a map never written), its states inside it (0 unknown,
// 1 free, 2 occupied, CV_8U) and, when asked for, its cell sessions (CV_16U; for kNewest).
// O(covered cells).
struct Rasterized {
  cv::Rect roi;
  cv::Mat states;
  cv::Mat sessions;
};
// Adds (sign +1) or subtracts (sign −1) a rasterized map to / from a grid's counts. Under kNewest
// the raster must hold sessions, and subtracting is refused (std::logic_error): Recombine.
void Accumulate(const Rasterized& raster, int sign, RenderedGrid* grid);
// Sets the cells of `region` to the combination of `rasters` there (each clipped to it), as a
// render of those maps alone would: O(region + Σ overlaps).
void Recombine(const std::vector<const Rasterized*>& rasters, const cv::Rect& region, RenderedGrid* grid);
// Removes one map's contribution from a grid it was added to. Under kAnyOccupied a subtraction
// (`others` unread). Under kNewest a subtraction at every cell where other maps hold evidence as
// new as the map's, or it is older than the newest there; the cells where it alone held the
// newest evidence are combined again from `others` (the maps left over it; not the map itself):
// O(its cells + Σ over the others of the lone cells in their rows + |others| log(lone cells)).
void Remove(const Rasterized& raster, const std::vector<const Rasterized*>& others, RenderedGrid* grid);
Rasterized Rasterize(const PlacedLocalMap& placed, const Eigen::Vector2d& origin, double resolution,
                     const cv::Rect& bounds, bool with_sessions = false);

// Renders `maps` (any subset) into a grid of `resolution` covering every cell they know: the
// union of their known boxes, two cells wider on each side, on the render lattice (not their
// whole grids: a building's 50 m maps would add 25 m of unknown cells around it). Maps none of
// which was ever written give their whole grids, unknown; an empty subset gives an empty grid.
RenderedGrid Render(const std::vector<PlacedLocalMap>& maps, double resolution,
                    Combination combination = Combination::kAnyOccupied);

// Renders into the given raster (origin, size) instead of one fitted to the maps, so renders of
// different subsets can be compared cell by cell.
RenderedGrid RenderInto(const std::vector<PlacedLocalMap>& maps, const Eigen::Vector2d& origin, double resolution,
                        const cv::Size& size, Combination combination = Combination::kAnyOccupied);

}  // namespace local_maps
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_LOCAL_MAPS_RENDERER_H_
