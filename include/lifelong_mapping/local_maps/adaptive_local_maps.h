// Adaptive local maps (seed 000 Sec. III-B, Eq. 4 and the text after Eq. 5): for every scan, the
// local maps whose anchor is "nearby" — tr(Σ(p_t, p_g)) < σ_min for the relative covariance
// between the scan's graph node and the anchor (the text of Sec. III-B; Σ compounded along the
// least-trace path as for Eq. 7, pose_graph/relative_covariance.h) — and whose
// extent covers the scan are candidates; the least uncertain takes the scan. When none is nearby
// a new local map is anchored to the scan's node. The scan is then ray-cast in the anchor's frame.
//
// Re-integration (ours, not in seed 000): a scan is cast at its pose relative to the anchor as the
// graph knows it then; later loop closures may move it there, and its cells would stay behind.
// Every map remembers where each of this run's scans went, and RebuildMoved casts them again at
// the current poses once one of them has moved more than a tolerance. A map made in this run
// starts again from nothing; a map restored from the store (Insert), whose cells hold earlier
// runs' scans, starts again from its cells as loaded, kept aside the first time this run casts
// into it (one copy of each map a mission revisits, sharing the loaded bytes while the store's
// maps arrive packed, local_map.h). Without that a session that revisits the map
// would leave every scan where its live estimate was: on ACES 2.5 cm and 0.004 rad from the
// final estimate at the median, 9 cm and 0.014 rad at the 90th percentile (docs/benchmarks.md).
#ifndef LIFELONG_MAPPING_LOCAL_MAPS_ADAPTIVE_LOCAL_MAPS_H_
#define LIFELONG_MAPPING_LOCAL_MAPS_ADAPTIVE_LOCAL_MAPS_H_

#include <functional>
#include <map>
#include <vector>

#include "lifelong_mapping/local_maps/local_map.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"

namespace lifelong_mapping {
namespace local_maps {

struct AdaptiveLocalMapsOptions {
  double sigma_min = 0.05;    // σ_min: tr(Σ) below which an anchor is nearby (m² + rad²)
  double min_coverage = 0.9;  // share of the scan's returns that must fall inside a candidate map
  // 50 m: more than twice the 20 m range, so a scan taken near the anchor fits whole (a scan's
  // beams beyond the map's edge are lost to it). A cell is free after one miss (log-odds below
  // -0.3, as with OctoMap's defaults p_miss = 0.4 against a 0.5 threshold): with two, a cell
  // missed once from each of two maps stayed unknown in both (docs/benchmarks.md, map quality).
  LocalMapOptions map = [] {
    LocalMapOptions m{50.0, 0.05, {}};
    m.ray.free_threshold = -0.3f;
    return m;
  }();
  // A map is rebuilt once one of its scans moved this far (m) relative to its anchor, a turn
  // counting as the shift it makes at max_range; 0: never.
  double rebuild_min_shift = 0.025;
};

// The scan integrated at a graph node, or nullptr when it is not known (any more).
using ScanLookup = std::function<const sensor::LaserScan*(pose_graph::NodeId)>;

struct IntegrationResult {
  LocalMapId map = -1;
  bool created = false;
  double trace = 0.0;  // tr(Σ) between the scan's node and the chosen map's anchor
};

class AdaptiveLocalMaps {
 public:
  explicit AdaptiveLocalMaps(const AdaptiveLocalMapsOptions& options) : options_(options) {}

  // The scan was taken with the robot at `robot_in_node` in the frame of graph node `node`.
  // Throws std::invalid_argument if the node is not in the graph.
  IntegrationResult Integrate(const pose_graph::PoseGraph& graph, pose_graph::NodeId node,
                              const geometry::Pose2& robot_in_node, const sensor::LaserScan& scan, double stamp,
                              int32_t session);

  const std::map<LocalMapId, LocalMap>& maps() const { return maps_; }
  // Casts again, at the graph's current poses, this run's scans of every map one of whose scans
  // has moved relative to the anchor by more than rebuild_min_shift (see above), on its cells as
  // loaded for a restored map; a map some of whose nodes or scans are gone keeps its cells.
  // Returns the ids rebuilt. O(this run's scans) to check, plus one ray cast per scan of each map
  // rebuilt.
  std::vector<LocalMapId> RebuildMoved(const pose_graph::PoseGraph& graph, const ScanLookup& scan_of);
  // Removes a local map; false if there is none with that id.
  bool Remove(LocalMapId id);
  // Adds a restored map (from the store); replaces one with the same id.
  void Insert(LocalMap map);
  // Unpacks every packed map (LocalMap::Pack; the store's maps arrive packed): for a pass that
  // reads every map several times, such as pruning (three rasters of each), which would decode a
  // packed map each time. O(cells of the packed maps).
  void UnpackAll();
  // Every local map at its anchor's current pose (maps whose anchor left the graph are skipped).
  std::vector<PlacedLocalMap> Placed(const pose_graph::PoseGraph& graph) const;
  const AdaptiveLocalMapsOptions& options() const { return options_; }

 private:
  // Share of `points_in_anchor` inside `map`; 1 for no points (a scan with no return in range
  // misses no map: whether the map holds the robot decides, not a new map for every such scan).
  static double Coverage(const LocalMap& map, const std::vector<Eigen::Vector2d>& points_in_anchor);

  // Where one scan went: its node, the robot in that node, the robot in the anchor as cast, and
  // the session it was cast in.
  struct IntegratedScan {
    pose_graph::NodeId node;
    geometry::Pose2 robot_in_node, robot_in_anchor;
    int32_t session;
  };

  AdaptiveLocalMapsOptions options_;
  std::map<LocalMapId, LocalMap> maps_;
  std::map<LocalMapId, std::vector<IntegratedScan>> history_;  // this run's scans, per map
  std::map<LocalMapId, LocalMap> as_loaded_;  // restored maps this run cast into, as loaded
  std::multimap<pose_graph::NodeId, LocalMapId> by_anchor_;
  LocalMapId next_id_ = 0;
};

}  // namespace local_maps
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_LOCAL_MAPS_ADAPTIVE_LOCAL_MAPS_H_
