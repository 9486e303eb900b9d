// Every parameter of the laser SLAM front end and back end, gathered in one struct (read from YAML
// by the node and the offline runner in one place: config/slam.yaml documents each).
#ifndef LIFELONG_MAPPING_SLAM_LASER_SLAM_OPTIONS_H_
#define LIFELONG_MAPPING_SLAM_LASER_SLAM_OPTIONS_H_

#include <string>
#include <vector>

#include "lifelong_mapping/pose_graph/optimizer.h"
#include "lifelong_mapping/scan_matching/ceres_scan_matcher.h"

namespace lifelong_mapping {
namespace slam {

struct LaserSlamOptions {
  // Scans.
  double max_range = 20.0;     // m, returns beyond are ignored for matching
  int min_points = 20;         // scans with fewer valid returns are skipped
  // s: a stamp further back than this before the latest is refused, unless odometry went on from
  // the last scan within local_(recovery_)window_* (a clock step: taken, the run goes on).
  double max_time_jitter = 1.0;
  // Whether such a clock step is taken at all. Not a parameter: slam_graph_node turns it off under
  // simulated time, where time goes back only when a bag is played again, however near its end
  // lies to its start.
  bool take_clock_steps = true;

  // Keyframes (pose-graph nodes).
  double keyframe_distance = 0.25;  // m travelled since the last keyframe
  double keyframe_angle = 0.2;      // rad turned since the last keyframe

  // Local scan matching against the recent keyframes.
  double resolution = 0.05;          // m, likelihood field cells
  double field_sigma = 0.05;         // m, likelihood field spread
  int local_keyframes = 20;          // keyframes in the local submap
  double local_window_linear = 0.15; // m, correlative search window
  double local_window_angular = 0.1; // rad
  double local_good_score = 0.55;    // Ceres-only result accepted above this, else correlative first
  double local_min_score = 0.25;     // below: the match is refused and odometry is used
  // A match refused in the window above is searched again in this wider one before odometry is
  // used: an odometry glitch of a few tenths of a radian otherwise stays in the heading for good.
  // No wider than the local window (e.g. both 0): no second search.
  double local_recovery_window_linear = 0.3;   // m
  double local_recovery_window_angular = 0.35; // rad
  double match_min_linear = 0.0;     // m: scans that moved less since the last matched one are not matched (0: match all)
  double match_min_angular = 0.0;    // rad
  scan_matching::CeresScanMatcherOptions ceres;

  // Odometry motion model: σ_trans = a·d + b·|Δθ|, σ_rot = c·|Δθ| + e·d (plus floors).
  double odom_trans_per_m = 0.05;
  double odom_trans_per_rad = 0.02;
  double odom_rot_per_rad = 0.05;
  double odom_rot_per_m = 0.02;
  double odom_min_trans_stddev = 0.005;
  double odom_min_rot_stddev = 0.002;
  // Sequential scan-match edges: their covariance is the match covariance times this factor.
  double scan_match_covariance_scale = 1.0;

  // Loop closure.
  bool loop_closure = true;
  int submap_keyframes = 15;             // keyframes per loop-closure submap
  int loop_min_keyframe_gap = 30;        // a submap must end this many keyframes before the query
  double loop_max_trace = 200.0;         // gate: tr(Σ) of the relative covariance (m² + rad²)
  double loop_sigma_multiplier = 3.0;    // window = multiplier · σ, clamped below
  double loop_min_window_linear = 0.5;   // m
  double loop_max_window_linear = 4.0;   // m
  double loop_min_window_angular = 0.15; // rad
  double loop_max_window_angular = 0.6;  // rad
  double loop_max_distance = 8.0;        // m between query and submap anchor (predicted)
  double loop_min_score = 0.55;          // branch-and-bound and refined score to accept
  int loop_max_candidates = 3;           // nearest submaps tried per query keyframe
  bool loop_most_uncertain_first = true; // and as many of those with the largest tr Σ
  int loop_query_every = 2;              // try loop closure every Nth keyframe
  // Uniqueness of a loop match in a wide window: refused when a pose farther than the separation
  // from it scores at least ratio × its score (0: no test).
  double loop_unique_min_window = 1.0;   // m; narrower windows are not tested
  double loop_unique_separation = 1.0;   // m
  double loop_unique_ratio = 0.95;
  int branch_and_bound_depth = 6;
  double loop_covariance_scale = 1.0;
  double loop_covariance_window_linear = 0.3;   // m, window of the score spread giving a closure's covariance
  double loop_covariance_window_angular = 0.05; // rad
  int matcher_cache_size = 40;           // branch-and-bound matchers kept in memory

  // Relocalization of a new session against the map of earlier ones (LaserSlam::LoadPrior): until
  // a match ties the session to the prior graph, the keyframes are matched against the prior
  // submaps near the pose estimate, in a wide window.
  bool relocalization = true;
  // Once tied to the map, also tie earlier sessions here that never relocalized (islands) when a
  // keyframe matches one of their submaps: the island moves onto the map and its gauge is released.
  bool merge_islands = false;  // off: see docs/benchmarks.md (replayed logs make islands exact duplicates)
  // Once tied to the map, hold the map's nodes where the earlier sessions left them: only this
  // session's nodes (and merged islands) move in its optimizations, as in a localization mode.
  // The rendered map then never shifts under later sessions (docs/design.md, "A fixed prior").
  bool freeze_prior = true;
  double reloc_max_distance = 10.0;      // m, prior submap anchors this close to the estimate are tried
  double reloc_window_linear = 3.0;      // ± m
  double reloc_window_angular = 0.8;     // ± rad
  double reloc_min_score = 0.6;          // stricter than loop_min_score: nothing else vouches for the match
  int reloc_max_candidates = 3;          // nearest prior submaps tried per keyframe
  double prior_submap_max_gap = 3.0;     // m; a prior submap never spans two kept keyframes farther apart (reduced graphs)

  pose_graph::OptimizerOptions optimizer;
  double loop_outlier_chi2 = 25.0;       // after optimizing, drop loop closures with eᵀΩe above this (0: keep all)
  int optimize_every_loops = 40;         // optimize after this many new loop closures
  // The optimizations during a run (after new closures, a relocalization) stop once the cost
  // changes by less than this fraction; they only have to place the next loop search and the
  // local submap. Finish() and Optimize() use optimizer.function_tolerance.
  double running_function_tolerance = 1e-4;
  bool final_optimization = true;
};

}  // namespace slam
}  // namespace lifelong_mapping


namespace lifelong_mapping {
namespace slam {

// The options by name, as config/slam.yaml spells them: the one place where parameters are read.
// SetOption returns false for an unknown name; booleans and integers take a double.
bool SetOption(const std::string& name, double value, LaserSlamOptions* options);
double GetOption(const std::string& name, const LaserSlamOptions& options);
std::vector<std::string> OptionNames();
// "" or what is wrong with the options, naming the parameter as config/slam.yaml does.
std::string ValidateOptions(const LaserSlamOptions& options);

}  // namespace slam
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_SLAM_LASER_SLAM_OPTIONS_H_
