#include "lifelong_mapping/local_maps/adaptive_local_maps.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lifelong_mapping/pose_graph/relative_covariance.h"

namespace lifelong_mapping {
namespace local_maps {

double AdaptiveLocalMaps::Coverage(const LocalMap& map, const std::vector<Eigen::Vector2d>& points) {
  if (points.empty()) return 1.0;
  size_t inside = 0;
  for (const auto& p : points) inside += map.Covers(p);
  return static_cast<double>(inside) / static_cast<double>(points.size());
}

IntegrationResult AdaptiveLocalMaps::Integrate(const pose_graph::PoseGraph& graph, pose_graph::NodeId node,
                                               const geometry::Pose2& robot_in_node, const sensor::LaserScan& scan,
                                               double stamp, int32_t session) {
  if (!graph.HasNode(node)) throw std::invalid_argument("local maps: node " + std::to_string(node) + " is not in the graph");
  const std::vector<Eigen::Vector2d> returns = sensor::ScanToRobotFramePoints(scan, options_.map.ray.max_range);
  // The nearby test (seed 000 Sec. III-B): one bounded search gives Σ to every anchor inside σ_min.
  // Only the anchors of maps whose grid holds the robot can take the scan (the Covers test
  // below), so those are the search's targets: it ends once they are settled, with the labels it
  // would give them anyway, instead of settling all the graph inside σ_min, which is the whole
  // graph once loop closures make it certain. O(maps) to find them.
  pose_graph::PathCovarianceOptions gate;
  gate.max_trace = options_.sigma_min;
  for (const auto& [id, map] : maps_) {  // (the same robot_in_anchor as below, to the last bit)
    if (!graph.HasNode(map.anchor())) continue;
    const geometry::Pose2 robot_in_anchor =
        geometry::Compose(geometry::Between(graph.node(map.anchor()).pose, graph.node(node).pose), robot_in_node);
    if (map.Covers(robot_in_anchor.translation())) gate.targets.push_back(map.anchor());
  }
  const auto nearby = gate.targets.empty() ? std::map<pose_graph::NodeId, pose_graph::RelativeUncertainty>()
                                           : pose_graph::PathCovariances(graph, node, gate);
  IntegrationResult best;
  geometry::Pose2 best_robot_in_anchor;
  double best_trace = std::numeric_limits<double>::infinity();
  for (const auto& [anchor, uncertainty] : nearby) {
    if (uncertainty.trace >= options_.sigma_min) continue;
    auto range = by_anchor_.equal_range(anchor);
    if (range.first == range.second) continue;
    // Robot in the anchor's frame at the graph's current (optimized) estimate: anchor⁻¹ ⊕ node ⊕
    // robot_in_node. (The path's compounded measurements would ignore what loop closures corrected.)
    const geometry::Pose2 robot_in_anchor = geometry::Compose(
        geometry::Between(graph.node(anchor).pose, graph.node(node).pose), robot_in_node);
    std::vector<Eigen::Vector2d> points;
    geometry::AppendTransformed(robot_in_anchor, returns, &points);
    for (auto it = range.first; it != range.second; ++it) {
      const LocalMap& candidate = maps_.at(it->second);
      if (!candidate.Covers(robot_in_anchor.translation()) || Coverage(candidate, points) < options_.min_coverage) continue;
      if (uncertainty.trace < best_trace) {
        best_trace = uncertainty.trace;
        best.map = candidate.id();
        best.trace = uncertainty.trace;
        best_robot_in_anchor = robot_in_anchor;
      }
    }
  }
  if (best.map < 0) {
    // No anchor nearby (seed 000 Sec. III-B): a new local map anchored to the scan's node.
    // The grid's frame: axis-aligned with the map frame, its origin on the render lattice, as
    // the anchor stands now (see LocalMap).
    const geometry::Pose2& anchor_pose = graph.node(node).pose;
    const double res = options_.map.resolution;
    const geometry::Pose2 on_lattice(std::round(anchor_pose.x / res) * res, std::round(anchor_pose.y / res) * res, 0.0);
    LocalMap created(next_id_++, node, session, stamp, options_.map, geometry::Between(anchor_pose, on_lattice));
    best.map = created.id();
    best.created = true;
    best.trace = 0.0;
    best_robot_in_anchor = robot_in_node;
    by_anchor_.emplace(node, created.id());
    history_[created.id()];
    maps_.emplace(created.id(), std::move(created));
  }
  LocalMap& map = maps_.at(best.map);
  auto history = history_.find(best.map);
  if (history == history_.end()) {  // a restored map, first cast into by this run: keep it as loaded
    as_loaded_.emplace(best.map, map.Copy());
    history = history_.emplace(best.map, std::vector<IntegratedScan>()).first;
  }
  map.Integrate(scan, best_robot_in_anchor, session);
  history->second.push_back({node, robot_in_node, best_robot_in_anchor, session});
  return best;
}

std::vector<LocalMapId> AdaptiveLocalMaps::RebuildMoved(const pose_graph::PoseGraph& graph, const ScanLookup& scan_of) {
  std::vector<LocalMapId> rebuilt;
  if (!(options_.rebuild_min_shift > 0.0)) return rebuilt;
  const double lever = options_.map.ray.max_range;
  for (auto& [id, scans] : history_) {
    LocalMap& map = maps_.at(id);
    if (!graph.HasNode(map.anchor())) continue;
    const geometry::Pose2& anchor = graph.node(map.anchor()).pose;
    bool moved = false, complete = true;
    std::vector<geometry::Pose2> now(scans.size());
    for (size_t i = 0; i < scans.size(); ++i) {
      if (!graph.HasNode(scans[i].node) || scan_of(scans[i].node) == nullptr) {
        complete = false;
        break;
      }
      now[i] = geometry::Compose(geometry::Between(anchor, graph.node(scans[i].node).pose), scans[i].robot_in_node);
      const geometry::Pose2 change = geometry::Between(scans[i].robot_in_anchor, now[i]);
      moved = moved || change.translation().norm() + std::abs(change.theta) * lever > options_.rebuild_min_shift;
    }
    if (!complete || !moved) continue;
    auto loaded = as_loaded_.find(id);
    if (loaded == as_loaded_.end()) map.Clear();
    else map.ResetCells(loaded->second);
    for (size_t i = 0; i < scans.size(); ++i) {
      map.Integrate(*scan_of(scans[i].node), now[i], scans[i].session);
      scans[i].robot_in_anchor = now[i];
    }
    rebuilt.push_back(id);
  }
  return rebuilt;
}

bool AdaptiveLocalMaps::Remove(LocalMapId id) {
  auto it = maps_.find(id);
  if (it == maps_.end()) return false;
  auto range = by_anchor_.equal_range(it->second.anchor());
  for (auto a = range.first; a != range.second; ++a) {
    if (a->second == id) {
      by_anchor_.erase(a);
      break;
    }
  }
  maps_.erase(it);
  history_.erase(id);
  as_loaded_.erase(id);
  return true;
}

void AdaptiveLocalMaps::Insert(LocalMap map) {
  const LocalMapId id = map.id();
  Remove(id);
  by_anchor_.emplace(map.anchor(), id);
  next_id_ = std::max(next_id_, id + 1);
  maps_.emplace(id, std::move(map));
}

void AdaptiveLocalMaps::UnpackAll() {
  for (auto& [id, map] : maps_) map.Unpack();
}

std::vector<PlacedLocalMap> AdaptiveLocalMaps::Placed(const pose_graph::PoseGraph& graph) const {
  std::vector<PlacedLocalMap> placed;
  placed.reserve(maps_.size());
  for (const auto& [id, map] : maps_) {
    if (graph.HasNode(map.anchor())) placed.push_back({&map, graph.node(map.anchor()).pose});
  }
  return placed;
}

}  // namespace local_maps
}  // namespace lifelong_mapping
