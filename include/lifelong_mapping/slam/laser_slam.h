// Graph-based 2D laser SLAM (the "SLAM system" of seed 000 Sec. III-A): scans with odometry in,
// a pose graph of keyframes out. Local scan-to-submap matching (correlative search + Ceres
// refinement) corrects odometry; loop closures are searched inside the gate given by the relative
// uncertainty Σ(a, b) (seed 000 Eq. 7), matched by branch and bound, refined, and the graph is
// optimized by Ceres with a robust loss. Every scan keeps its pose relative to a keyframe, so the
// trajectory of all scans follows the optimized graph.
#ifndef LIFELONG_MAPPING_SLAM_LASER_SLAM_H_
#define LIFELONG_MAPPING_SLAM_LASER_SLAM_H_

#include <list>
#include <map>
#include <set>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lifelong_mapping/pose_graph/pose_graph.h"
#include "lifelong_mapping/scan_matching/branch_and_bound_matcher.h"
#include "lifelong_mapping/scan_matching/likelihood_field.h"
#include "lifelong_mapping/sensor/laser_scan.h"
#include "lifelong_mapping/slam/laser_slam_options.h"

namespace lifelong_mapping {
namespace slam {

struct AddScanResult {
  bool accepted = false;      // false: skipped (the reason says why)
  std::string reason;
  bool keyframe = false;
  bool matched = false;       // local scan matching succeeded
  int loop_closures = 0;      // loop closures found for this scan
  geometry::Pose2 pose;       // map-frame pose of the robot at the scan
  // Accepted although stamped this many seconds (> max_time_jitter) before the latest scan:
  // odometry went on, so the clock stepped and the run goes on from this stamp (0: no step).
  double clock_stepped_back = 0.0;
};

struct LaserSlamStats {
  size_t scans = 0, skipped = 0, keyframes = 0, local_match_failures = 0, matches_skipped = 0;
  size_t loop_queries = 0, loop_matches_tried = 0, loop_closures = 0, loop_closures_rejected = 0, optimizations = 0;
  size_t loop_matches_ambiguous = 0;  // loop matches refused for a rival as good elsewhere in the window
  size_t loop_unique_checks = 0;      // rival searches run for the uniqueness test
  size_t matchers_built = 0;          // branch-and-bound matchers built (a miss of the matcher cache)
  double local_seconds = 0, loop_seconds = 0, optimize_seconds = 0;
  // On a loaded map: relocalizations accepted, and the session keyframe (0-based) at which the
  // first was (-1: never).
  size_t relocalizations = 0;
  long first_relocalization_keyframe = -1;
  size_t clock_steps_back = 0;  // scans taken although the clock stepped back (AddScanResult)
};

struct Keyframe {
  pose_graph::NodeId id = 0;
  double stamp = 0.0;
  std::vector<Eigen::Vector2d> points;  // robot frame
  sensor::LaserScan scan;               // the full scan, for map rendering
};

class LaserSlam {
 public:
  // Throws std::invalid_argument naming the parameter when ValidateOptions(options) fails.
  explicit LaserSlam(const LaserSlamOptions& options, int session = 0);

  // Multi-session use (lifelong missions): before the first scan, the graph and keyframe scans of
  // earlier sessions. Their nodes keep their ids and sessions; their scans make loop-closure
  // submaps. The new session starts disconnected (its first node holds the gauge) at `start`, a
  // guess in the prior's frame (e.g. the dock), until relocalization ties it in. Throws
  // std::logic_error after the first scan.
  void LoadPrior(const pose_graph::PoseGraph& graph, const std::map<pose_graph::NodeId, sensor::LaserScan>& scans,
                 const geometry::Pose2& start);
  // Whether this session is tied by a loop closure to the map where it runs: of the prior's
  // components near its estimate, the one with the oldest gauge — the first mission in this
  // building, not an earlier session here that never relocalized (true without a prior).
  bool ConnectedToPrior() const { return !has_prior_ || connected_; }

  AddScanResult AddScan(const sensor::LaserScan& scan);
  // Optimizes this session's component now, to optimizer.function_tolerance. Before the
  // session's first keyframe it does nothing: a loaded map stays as it was saved.
  void Optimize() { Optimize(options_.optimizer.function_tolerance); }
  // Ends the run: final optimization (if enabled).
  void Finish();
  // Frees the branch-and-bound matchers and submap fields kept for loop closure (up to
  // matcher_cache_size of each, some 100 MB on a loaded store). A later search builds them again,
  // as it does after evicting one from the cache. Call it once the loop search is over, before
  // work that needs memory of its own (pruning and rendering at the end of a mission).
  void ReleaseMatchers();
  size_t NumCachedMatchers() const { return matcher_cache_.size(); }

  const pose_graph::PoseGraph& graph() const { return graph_; }
  const std::map<pose_graph::NodeId, Keyframe>& keyframes() const { return keyframes_; }
  // The scan of a keyframe of this run, or nullptr (a prior node, or no such node).
  const sensor::LaserScan* KeyframeScan(pose_graph::NodeId id) const {
    auto it = keyframes_.find(id);
    return it == keyframes_.end() ? nullptr : &it->second.scan;
  }
  // The map-frame pose of every accepted scan (original stamp, pose) at the current graph estimate.
  std::vector<std::pair<double, geometry::Pose2>> Trajectory() const;
  geometry::Pose2 CurrentPose() const { return current_pose_; }
  // map → odom at the latest scan: CurrentPose() ⊕ ⊖odometry.
  geometry::Pose2 MapToOdom() const;
  const LaserSlamStats& stats() const { return stats_; }
  const LaserSlamOptions& options() const { return options_; }

 private:
  struct ScanRecord {
    double stamp;
    pose_graph::NodeId keyframe;
    geometry::Pose2 relative;  // robot pose in the keyframe's frame
  };
  struct Submap {
    pose_graph::NodeId anchor = 0;
    pose_graph::NodeId first = 0, last = 0;
    std::vector<pose_graph::NodeId> ids;                    // its keyframes
    // Its keyframes' points in the anchor's frame, drawn when it closed; empty for a prior submap
    // (drawn at the graph's poses when its field is built).
    std::vector<Eigen::Vector2d> points;
    std::shared_ptr<scan_matching::LikelihoodField> field;  // in the anchor's frame; null: not built now
  };

  pose_graph::Edge OdometryEdge(pose_graph::NodeId from, pose_graph::NodeId to, const geometry::Pose2& delta) const;
  void RebuildLocalField();
  void MaybeCloseSubmap();
  // A submap of the given keyframes (in id order), anchored at the middle one; with `draw_now`
  // its points are drawn at the keyframes' poses now (a submap this run closes), else when its
  // field is first built (a prior submap).
  void AddSubmap(const std::vector<pose_graph::NodeId>& ids, bool draw_now);
  // The submap's keyframe points in its anchor's frame at the graph's current poses.
  std::vector<Eigen::Vector2d> SubmapPoints(const Submap& submap) const;
  // The submap's likelihood field, built on demand; the matcher_cache_size most recently used
  // are kept. The reference lasts until the next call.
  const scan_matching::LikelihoodField& FieldFor(size_t index);
  int SearchLoopClosures(pose_graph::NodeId query);
  // Matches keyframe `query` against a submap around `predicted` (query in the anchor's frame):
  // branch and bound, Ceres refinement, Olson covariance. The loop-closure edge and its score, or
  // false; with `require_unique`, also false when a rival elsewhere in a wide window scores
  // nearly as well (loop_unique_*).
  bool MatchSubmap(pose_graph::NodeId query, size_t submap_index, const geometry::Pose2& predicted,
                   const scan_matching::SearchWindow& window, double min_score, bool require_unique,
                   pose_graph::Edge* edge, double* score);
  // The best match of keyframe `query` in the relocalization window against the nearest
  // reloc_max_candidates of `candidates` ((distance, submap) pairs, sorted here); false if none.
  bool BestWideMatch(pose_graph::NodeId query, std::vector<std::pair<double, size_t>>* candidates,
                     pose_graph::Edge* best);
  // Tries to tie a session that is not yet connected to the prior graph (LoadPrior), to the
  // prior's component with the oldest gauge among those with submaps near the estimate.
  bool Relocalize(pose_graph::NodeId query);
  // Once connected: matches keyframe `query` against submaps of other prior components near it
  // (islands: sessions here that never relocalized); on a match the island is moved onto the map
  // as a whole, tied by the closure, and its fixed nodes released. Whether one was merged.
  bool MergeIsland(pose_graph::NodeId query);
  // After outlier rejection: a merged island no longer tied to this session gets its gauge back.
  void RefixDetachedIslands();
  void UpdateConnection();
  const scan_matching::BranchAndBoundMatcher& MatcherFor(size_t submap_index);
  // Optimizes this session's component (dropping loop closures the optimum rejects).
  void Optimize(double function_tolerance);
  // During a run: to running_function_tolerance.
  void OptimizeRunning() { Optimize(options_.running_function_tolerance); }
  void AfterOptimization();

  LaserSlamOptions options_;
  int session_;
  pose_graph::PoseGraph graph_;
  std::map<pose_graph::NodeId, Keyframe> keyframes_;
  std::vector<ScanRecord> scans_;
  std::vector<Submap> submaps_;
  std::list<std::pair<size_t, std::unique_ptr<scan_matching::BranchAndBoundMatcher>>> matcher_cache_;
  std::list<size_t> built_fields_;  // submaps whose field is built, most recently used first

  bool initialized_ = false;
  bool has_prior_ = false, connected_ = false;
  std::map<pose_graph::NodeId, pose_graph::NodeId> prior_component_;  // prior node → its component's label
  std::map<pose_graph::NodeId, pose_graph::NodeId> component_gauge_;  // label → oldest fixed node
  pose_graph::NodeId home_component_ = -1;                           // the one relocalization tied to
  std::map<pose_graph::NodeId, std::vector<pose_graph::NodeId>> merged_;  // island label → its released fixed nodes
  geometry::Pose2 start_pose_;
  pose_graph::NodeId session_first_ = -1;  // this session's first node
  double last_stamp_ = 0.0;
  geometry::Pose2 last_odometry_;
  geometry::Pose2 last_matched_odometry_;  // odometry of the last scan that was matched
  geometry::Pose2 current_pose_;
  pose_graph::NodeId last_keyframe_ = -1;
  pose_graph::NodeId next_id_ = 0;
  pose_graph::NodeId next_submap_start_ = 0;
  int loops_since_optimization_ = 0;
  bool local_field_dirty_ = true;
  bool keyframe_matched_since_last_ = true;
  Eigen::Matrix3d local_match_covariance_ = Eigen::Matrix3d::Identity() * 1e-4;
  scan_matching::LikelihoodField local_field_;
  LaserSlamStats stats_;
};

}  // namespace slam
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SLAM_LASER_SLAM_H_
