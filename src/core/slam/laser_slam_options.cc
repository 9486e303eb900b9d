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

}  // namespace slam
}  // namespace lifelong_mapping
