// A local occupancy map (seed 000 Sec. III-B, after Llofriu et al.): a fixed-size grid in the frame
// of its anchor node of the pose graph, so that when loop closures move the node, the occupancy
// moves with it. Cells hold clamped log-odds quantized to one signed byte, updated by ray casting
// (Eq. 4 with c_i = clamped log-odds addition) and read as free / occupied / unknown (Eq. 1). Only
// the rectangle the map's scans reached is held in memory (grown in 32-cell blocks as scans reach
// further; a 50 m map of a 30 m building holds about a third of its cells): every other cell is
// unknown. Serializes to compressed bytes for the map store.
//
// Packed maps (ours): a map can hold its known cells as those compressed bytes instead (Pack), a
// quarter of the memory for a synthetic room, an eighteenth for the maps of the 50-mission store.
// A map loaded from the store arrives packed and stays so until a scan is cast into it (Integrate
// unpacks), so a mission holds the cells of the maps it revisits, not those of every building in
// the store. What reads cells as a whole (the renderer, CountCells, FullCells, Serialize) decodes
// a packed map on the fly, one map at a time; reading single cells (Units, State) of a packed map
// is refused: Unpack() first. An unpacked map keeps those bytes until its cells change, so that
// saving a map no scan changed since it was loaded (or packed) encodes nothing again.
//
// Cell sessions (ours, with LocalMapOptions::cell_sessions, which the newest-evidence render
// needs: renderer.h, Combination): every cell also holds the session of the last scan cast
// through it (0: none). Two bytes a cell beside the one of its log-odds, stored as a second PNG
// (16-bit; map format 4). Without the option a map holds and stores its log-odds alone (format 3)
// and reads its own session at every known cell, as does a map loaded from format 3 with it; a
// map of format 4 loaded without it drops its cells' sessions.
#ifndef LIFELONG_MAPPING_LOCAL_MAPS_LOCAL_MAP_H_
#define LIFELONG_MAPPING_LOCAL_MAPS_LOCAL_MAP_H_

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "lifelong_mapping/geometry/pose2.h"
#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace local_maps {

using LocalMapId = int64_t;

struct LocalMapOptions {
  double size = 10.0;        // m, side of the square grid, centred on the anchor
  double resolution = 0.05;  // m
  grid::RayCastOptions ray;  // hit/miss log-odds, clamps, thresholds, ranges
  bool cell_sessions = false;  // record each cell's last session (see LocalMap)
};

class LocalMap {
 public:
  // One log-odds unit of a cell: ±127 units span ±6.35, the clamps of RayCastOptions fit inside.
  static constexpr float kLogOddsPerUnit = 0.05f;

  // `frame_in_anchor`: the pose of the grid's own frame in the anchor's frame (fixed for the
  // map's life). AdaptiveLocalMaps picks it so that, when the map is created, the grid is
  // axis-aligned with the map frame and its cells lie on the global render lattice: rendering
  // then resamples nothing until a loop closure moves the anchor.
  LocalMap(LocalMapId id, pose_graph::NodeId anchor, int32_t session, double created_stamp,
           const LocalMapOptions& options, const geometry::Pose2& frame_in_anchor = geometry::Pose2());

  // The largest session a cell records (sessions above it are recorded as it).
  static constexpr int32_t kMaxCellSession = 65535;

  // Ray-casts a scan taken with the robot at `robot_in_anchor` (the robot pose in the anchor's
  // frame) into the grid (seed 000 Eq. 4), recording `session` (< 0: the map's own) as the cells'
  // last session. Bumps the version.
  void Integrate(const sensor::LaserScan& scan, const geometry::Pose2& robot_in_anchor, int32_t session = -1);
  // Forgets every cell (all unknown again) and bumps the version: the start of a re-integration
  // of the map's scans at corrected poses (AdaptiveLocalMaps::RebuildMoved).
  void Clear();
  // A copy with cells of its own. A LocalMap copied by value shares its cells with the original,
  // as cv::Mat does (the store's snapshots copy every map), until either grows them: casting into
  // one then writes into both.
  LocalMap Copy() const;
  // Takes the cells of `earlier`, this same map at an earlier state (its cells as loaded from the
  // store), and bumps the version past both: the start of a re-integration of a restored map.
  // Throws std::invalid_argument if `earlier` is another map or of another size.
  void ResetCells(const LocalMap& earlier);

  // Eq. 1: occupied above the occupied threshold, free below the free one, else unknown.
  // Throws std::logic_error for a packed map.
  grid::CellState State(int col, int row) const;
  int8_t Units(int col, int row) const {
    if (packed_) RefusePacked("Units");
    if (!stored_.contains(cv::Point(col, row))) return 0;
    return cells_.at<int8_t>(row - stored_.y, col - stored_.x);
  }
  size_t CountCells(grid::CellState state) const;
  // The cells in each state in one pass (one decode when packed).
  struct StateCounts {
    size_t occupied = 0, free = 0, unknown = 0;
  };
  StateCounts CountStates() const;
  // Whether a point given in the anchor's frame lies inside the grid.
  bool Covers(const Eigen::Vector2d& point_in_anchor) const;
  const geometry::Pose2& frame_in_anchor() const { return frame_in_anchor_; }

  LocalMapId id() const { return id_; }
  pose_graph::NodeId anchor() const { return anchor_; }
  int32_t session() const { return session_; }
  double created_stamp() const { return created_stamp_; }
  uint64_t version() const { return version_; }
  int width() const { return size_; }
  int height() const { return size_; }
  double resolution() const { return options_.resolution; }
  // Corner of cell (0, 0) in the grid's frame (frame_in_anchor()).
  const Eigen::Vector2d& origin() const { return origin_; }
  // The cells held in memory: stored_cells()(r, c) is cell (stored_bounds().x + c,
  // stored_bounds().y + r), CV_8S log-odds units, row = y. Every cell outside holds 0 (unknown).
  // Both are empty for a packed map.
  const cv::Rect& stored_bounds() const { return stored_; }
  const cv::Mat& stored_cells() const { return cells_; }
  // The cells of known_bounds() (CV_8S, KnownCells()(r, c) is cell (known_bounds().x + c,
  // known_bounds().y + r)): a view of the cells held, or for a packed map decoded (O(cells)).
  cv::Mat KnownCells() const;
  // All width() × height() cells (CV_8S), for comparisons and tools: O(cells).
  cv::Mat FullCells() const;
  // The session of the last scan cast through each cell of known_bounds() (CV_16U, laid out as
  // KnownCells(); 0 where none was), decoded for a packed map; without cell sessions, session()
  // at every cell holding non-zero units (O(cells)).
  cv::Mat KnownSessions() const;
  // The last session of one cell (0: none), as KnownSessions(). Throws std::logic_error for a
  // packed map.
  int CellSession(int col, int row) const;
  // Every cell outside this rectangle holds 0 units (unknown; the options keep 0 unknown), so the
  // renderer samples only inside it. In memory it bounds every cell written by ray casting; after
  // Deserialize, the cells holding non-zero units (a written cell may be back at 0). Empty: none.
  const cv::Rect& known_bounds() const { return known_bounds_; }
  const LocalMapOptions& options() const { return options_; }
  // The cells held and the compressed bytes kept (those of a packed map, or of an unpacked one
  // whose cells have not changed since it was loaded or packed).
  size_t MemoryBytes() const {
    return cells_.total() * cells_.elemSize() + sessions_.total() * sessions_.elemSize() +
           (packed_ ? packed_->size() : 0) + (encoded_ ? encoded_->size() : 0);
  }

  // Whether the known cells are held compressed (see above). Pack compresses them (O(cells); the
  // version stays: the cells do not change), Unpack restores them; both do nothing when the map
  // already is so. A map with no known cell holds nothing either way and is never packed.
  bool packed() const { return packed_ != nullptr; }
  void Pack();
  void Unpack();

  // Bytes for the map store: a small header, the cells and their sessions PNG-compressed
  // (lossless). O(cells) to
  // encode, O(bytes) for a map whose compressed cells are kept (see above).
  std::vector<uint8_t> Serialize() const;
  // Throws std::runtime_error saying what is wrong for truncated, foreign or corrupt bytes (the
  // cells are decoded and checked either way). `packed`: the map comes back packed, keeping the
  // bytes given when their rectangle is exactly the known cells (no second encoding).
  static LocalMap Deserialize(const std::vector<uint8_t>& bytes, const LocalMapOptions& options, bool packed = false);

 private:
  LocalMapId id_;
  pose_graph::NodeId anchor_;
  int32_t session_;
  double created_stamp_;
  uint64_t version_ = 0;
  LocalMapOptions options_;
  geometry::Pose2 frame_in_anchor_, anchor_in_frame_;
  // Grows the cells held to cover `needed` (grid cells), in whole blocks. O(cells held).
  void Store(const cv::Rect& needed);
  [[noreturn]] void RefusePacked(const char* what) const;

  Eigen::Vector2d origin_;
  int size_ = 0;       // cells per side of the whole grid
  cv::Rect stored_;    // the cells held in cells_
  cv::Mat cells_;
  cv::Mat sessions_;  // CV_16U, laid out as cells_: the last session cast through each cell (cell_sessions)
  cv::Rect known_bounds_;
  // A packed map's known cells (and with cell_sessions their sessions): the cell bytes of
  // Serialize (shared by copies; never changed).
  std::shared_ptr<const std::vector<uint8_t>> packed_;
  // An unpacked map's known cells as those bytes while they are unchanged since the map was unpacked
  // (dropped by Integrate, Clear). Copies by value share it with the cells: casting into one of
  // two copies that share cells leaves the other's bytes stale, as its cells are not (see Copy).
  std::shared_ptr<const std::vector<uint8_t>> encoded_;
};

}  // namespace local_maps
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_LOCAL_MAPS_LOCAL_MAP_H_
