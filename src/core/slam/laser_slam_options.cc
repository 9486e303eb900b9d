#include "lifelong_mapping/slam/laser_slam_options.h"

#include "lifelong_mapping/common/option_table.h"

namespace lifelong_mapping {
namespace slam {
namespace {

using Table = common::OptionTable<LaserSlamOptions>;
constexpr auto Field = [](auto member) { return Table::Field(member); };
constexpr auto Nested = [](auto outer, auto member) { return Table::Nested(outer, member); };

const Table& Options() {
  static const Table table({
      {"max_range", Field(&LaserSlamOptions::max_range)},
      {"min_points", Field(&LaserSlamOptions::min_points)},
      {"max_time_jitter", Field(&LaserSlamOptions::max_time_jitter)},
      {"keyframe_distance", Field(&LaserSlamOptions::keyframe_distance)},
      {"keyframe_angle", Field(&LaserSlamOptions::keyframe_angle)},
      {"resolution", Field(&LaserSlamOptions::resolution)},
      {"field_sigma", Field(&LaserSlamOptions::field_sigma)},
      {"local_keyframes", Field(&LaserSlamOptions::local_keyframes)},
      {"local_window_linear", Field(&LaserSlamOptions::local_window_linear)},
      {"local_window_angular", Field(&LaserSlamOptions::local_window_angular)},
      {"local_good_score", Field(&LaserSlamOptions::local_good_score)},
      {"local_min_score", Field(&LaserSlamOptions::local_min_score)},
      {"local_recovery_window_linear", Field(&LaserSlamOptions::local_recovery_window_linear)},
      {"local_recovery_window_angular", Field(&LaserSlamOptions::local_recovery_window_angular)},
      {"match_min_linear", Field(&LaserSlamOptions::match_min_linear)},
      {"match_min_angular", Field(&LaserSlamOptions::match_min_angular)},
      {"ceres_translation_weight", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::translation_weight)},
      {"ceres_rotation_weight", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::rotation_weight)},
      {"ceres_distance_residuals", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::distance_residuals)},
      {"ceres_max_iterations", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::max_iterations)},
      {"ceres_function_tolerance", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::function_tolerance)},
      {"ceres_parameter_tolerance", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::parameter_tolerance)},
      {"ceres_min_translation_stddev", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::min_translation_stddev)},
      {"ceres_min_rotation_stddev", Nested(&LaserSlamOptions::ceres, &scan_matching::CeresScanMatcherOptions::min_rotation_stddev)},
      {"odom_trans_per_m", Field(&LaserSlamOptions::odom_trans_per_m)},
      {"odom_trans_per_rad", Field(&LaserSlamOptions::odom_trans_per_rad)},
      {"odom_rot_per_rad", Field(&LaserSlamOptions::odom_rot_per_rad)},
      {"odom_rot_per_m", Field(&LaserSlamOptions::odom_rot_per_m)},
      {"odom_min_trans_stddev", Field(&LaserSlamOptions::odom_min_trans_stddev)},
      {"odom_min_rot_stddev", Field(&LaserSlamOptions::odom_min_rot_stddev)},
      {"scan_match_covariance_scale", Field(&LaserSlamOptions::scan_match_covariance_scale)},
      {"loop_closure", Field(&LaserSlamOptions::loop_closure)},
      {"submap_keyframes", Field(&LaserSlamOptions::submap_keyframes)},
      {"loop_min_keyframe_gap", Field(&LaserSlamOptions::loop_min_keyframe_gap)},
      {"loop_max_trace", Field(&LaserSlamOptions::loop_max_trace)},
      {"loop_sigma_multiplier", Field(&LaserSlamOptions::loop_sigma_multiplier)},
      {"loop_min_window_linear", Field(&LaserSlamOptions::loop_min_window_linear)},
      {"loop_max_window_linear", Field(&LaserSlamOptions::loop_max_window_linear)},
      {"loop_min_window_angular", Field(&LaserSlamOptions::loop_min_window_angular)},
      {"loop_max_window_angular", Field(&LaserSlamOptions::loop_max_window_angular)},
      {"loop_max_distance", Field(&LaserSlamOptions::loop_max_distance)},
      {"loop_min_score", Field(&LaserSlamOptions::loop_min_score)},
      {"loop_max_candidates", Field(&LaserSlamOptions::loop_max_candidates)},
      {"loop_most_uncertain_first", Field(&LaserSlamOptions::loop_most_uncertain_first)},
      {"loop_query_every", Field(&LaserSlamOptions::loop_query_every)},
      {"loop_unique_min_window", Field(&LaserSlamOptions::loop_unique_min_window)},
      {"loop_unique_separation", Field(&LaserSlamOptions::loop_unique_separation)},
      {"loop_unique_ratio", Field(&LaserSlamOptions::loop_unique_ratio)},
      {"branch_and_bound_depth", Field(&LaserSlamOptions::branch_and_bound_depth)},
      {"loop_covariance_scale", Field(&LaserSlamOptions::loop_covariance_scale)},
      {"loop_covariance_window_linear", Field(&LaserSlamOptions::loop_covariance_window_linear)},
      {"loop_covariance_window_angular", Field(&LaserSlamOptions::loop_covariance_window_angular)},
      {"matcher_cache_size", Field(&LaserSlamOptions::matcher_cache_size)},
      {"relocalization", Field(&LaserSlamOptions::relocalization)},
      {"merge_islands", Field(&LaserSlamOptions::merge_islands)},
      {"freeze_prior", Field(&LaserSlamOptions::freeze_prior)},
      {"reloc_max_distance", Field(&LaserSlamOptions::reloc_max_distance)},
      {"reloc_window_linear", Field(&LaserSlamOptions::reloc_window_linear)},
      {"reloc_window_angular", Field(&LaserSlamOptions::reloc_window_angular)},
      {"reloc_min_score", Field(&LaserSlamOptions::reloc_min_score)},
      {"reloc_max_candidates", Field(&LaserSlamOptions::reloc_max_candidates)},
      {"prior_submap_max_gap", Field(&LaserSlamOptions::prior_submap_max_gap)},
      {"optimizer_huber_scale", Nested(&LaserSlamOptions::optimizer, &pose_graph::OptimizerOptions::loop_closure_huber_scale)},
      {"optimizer_max_iterations", Nested(&LaserSlamOptions::optimizer, &pose_graph::OptimizerOptions::max_iterations)},
      {"loop_outlier_chi2", Field(&LaserSlamOptions::loop_outlier_chi2)},
      {"optimize_every_loops", Field(&LaserSlamOptions::optimize_every_loops)},
      {"running_function_tolerance", Field(&LaserSlamOptions::running_function_tolerance)},
      {"final_optimization", Field(&LaserSlamOptions::final_optimization)},
  });
  return table;
}

}  // namespace

bool SetOption(const std::string& name, double value, LaserSlamOptions* options) {
  return Options().Set(name, value, options);
}

double GetOption(const std::string& name, const LaserSlamOptions& options) { return Options().Get(name, options); }

std::vector<std::string> OptionNames() { return Options().Names(); }

namespace {

// "name must ..." for the first check that fails, else "".
struct Checks {
  std::string failed;
  void Require(bool ok, const char* what) {
    if (failed.empty() && !ok) failed = what;
  }
};

}  // namespace

std::string ValidateOptions(const LaserSlamOptions& o) {
  Checks c;
  // Written as !(x > 0) where NaN must fail too.
  c.Require(o.max_range > 0.0, "max_range must be positive");
  c.Require(o.min_points >= 1, "min_points must be at least 1");
  c.Require(o.max_time_jitter >= 0.0, "max_time_jitter must not be negative");
  c.Require(o.keyframe_distance >= 0.0 && o.keyframe_angle >= 0.0, "keyframe_distance and keyframe_angle must not be negative");
  // Below a millimetre the likelihood fields of a 20 m range hold 10^10 cells and more.
  c.Require(o.resolution >= 0.001 && o.resolution <= 1.0, "resolution must lie in [0.001, 1] m");
  c.Require(o.field_sigma > 0.0, "field_sigma must be positive");
  c.Require(o.local_keyframes >= 1, "local_keyframes must be at least 1");
  c.Require(o.local_window_linear >= 0.0 && o.local_window_angular >= 0.0 && o.local_recovery_window_linear >= 0.0 &&
                o.local_recovery_window_angular >= 0.0,
            "local_window_* and local_recovery_window_* must not be negative");
  c.Require(o.local_min_score >= 0.0 && o.local_min_score <= 1.0 && o.local_good_score >= 0.0 && o.local_good_score <= 1.0,
            "local_min_score and local_good_score must lie in [0, 1] (scores are mean likelihoods)");
  c.Require(o.match_min_linear >= 0.0 && o.match_min_angular >= 0.0, "match_min_linear and match_min_angular must not be negative");
  c.Require(o.ceres.translation_weight >= 0.0 && o.ceres.rotation_weight >= 0.0,
            "ceres_translation_weight and ceres_rotation_weight must not be negative");
  c.Require(o.ceres.max_iterations >= 1, "ceres_max_iterations must be at least 1");
  c.Require(o.ceres.function_tolerance >= 0.0 && o.ceres.parameter_tolerance >= 0.0,
            "ceres_function_tolerance and ceres_parameter_tolerance must not be negative");
  c.Require(o.ceres.min_translation_stddev > 0.0 && o.ceres.min_rotation_stddev > 0.0,
            "ceres_min_translation_stddev and ceres_min_rotation_stddev must be positive");
  c.Require(o.odom_trans_per_m >= 0.0 && o.odom_trans_per_rad >= 0.0 && o.odom_rot_per_rad >= 0.0 && o.odom_rot_per_m >= 0.0,
            "odom_*_per_* must not be negative");
  c.Require(o.odom_min_trans_stddev > 0.0 && o.odom_min_rot_stddev > 0.0,
            "odom_min_trans_stddev and odom_min_rot_stddev must be positive (an edge needs an information matrix)");
  c.Require(o.scan_match_covariance_scale > 0.0 && o.loop_covariance_scale > 0.0,
            "scan_match_covariance_scale and loop_covariance_scale must be positive");
  c.Require(o.submap_keyframes >= 2, "submap_keyframes must be at least 2");
  c.Require(o.loop_min_keyframe_gap >= 0, "loop_min_keyframe_gap must not be negative");
  c.Require(o.loop_max_trace > 0.0 && o.loop_sigma_multiplier > 0.0 && o.loop_max_distance > 0.0,
            "loop_max_trace, loop_sigma_multiplier and loop_max_distance must be positive");
  c.Require(o.loop_min_window_linear >= 0.0 && o.loop_min_window_linear <= o.loop_max_window_linear,
            "loop_min_window_linear must lie in [0, loop_max_window_linear]");
  c.Require(o.loop_min_window_angular >= 0.0 && o.loop_min_window_angular <= o.loop_max_window_angular,
            "loop_min_window_angular must lie in [0, loop_max_window_angular]");
  c.Require(o.loop_min_score > 0.0 && o.loop_min_score <= 1.0 && o.reloc_min_score > 0.0 && o.reloc_min_score <= 1.0,
            "loop_min_score and reloc_min_score must lie in (0, 1]");
  c.Require(o.loop_max_candidates >= 1 && o.reloc_max_candidates >= 1, "loop_max_candidates and reloc_max_candidates must be at least 1");
  c.Require(o.loop_query_every >= 1, "loop_query_every must be at least 1");
  c.Require(o.loop_unique_min_window >= 0.0 && o.loop_unique_separation >= 0.0 && o.loop_unique_ratio >= 0.0 &&
                o.loop_unique_ratio <= 1.0,
            "loop_unique_min_window and loop_unique_separation must not be negative, loop_unique_ratio must lie in [0, 1]");
  // 2^depth cells per side of the coarsest level: beyond 12 a level outgrows any floor plan.
  c.Require(o.branch_and_bound_depth >= 1 && o.branch_and_bound_depth <= 12, "branch_and_bound_depth must lie in [1, 12]");
  c.Require(o.loop_covariance_window_linear > 0.0 && o.loop_covariance_window_angular > 0.0,
            "loop_covariance_window_linear and loop_covariance_window_angular must be positive");
  c.Require(o.matcher_cache_size >= 0, "matcher_cache_size must not be negative (0 keeps one, as 1 does)");
  c.Require(o.reloc_max_distance > 0.0 && o.reloc_window_linear >= 0.0 && o.reloc_window_angular >= 0.0,
            "reloc_max_distance must be positive, reloc_window_linear and reloc_window_angular not negative");
  c.Require(o.prior_submap_max_gap > 0.0, "prior_submap_max_gap must be positive");
  c.Require(o.optimizer.loop_closure_huber_scale >= 0.0, "optimizer_huber_scale must not be negative (0: no robust loss)");
  c.Require(o.optimizer.max_iterations >= 1, "optimizer_max_iterations must be at least 1");
  c.Require(o.loop_outlier_chi2 >= 0.0, "loop_outlier_chi2 must not be negative (0: keep all)");
  c.Require(o.optimize_every_loops >= 0, "optimize_every_loops must not be negative (0: after every closure, as 1)");
  c.Require(o.running_function_tolerance > 0.0, "running_function_tolerance must be positive");
  return c.failed;
}

}  // namespace slam
}  // namespace lifelong_mapping
