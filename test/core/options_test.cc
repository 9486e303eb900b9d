// config/slam.yaml and the options table agree: every parameter documented, every key known.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "lifelong_mapping/local_maps/local_maps_options.h"
#include "lifelong_mapping/pose_graph/graph_reduction.h"
#include "lifelong_mapping/slam/laser_slam.h"
#include "lifelong_mapping/slam/laser_slam_options.h"
#include "../../tools/tool_arguments.h"
#include "temp_dir.h"

namespace lifelong_mapping {
namespace slam {
namespace {

TEST(Options, SlamYamlListsEveryParameterWithItsDefault) {
  const YAML::Node root = YAML::LoadFile(std::string(LM_SOURCE_DIR) + "/config/slam.yaml");
  std::set<std::string> in_yaml;
  const LaserSlamOptions defaults;
  for (const auto& entry : root) {
    const std::string name = entry.first.as<std::string>();
    in_yaml.insert(name);
    LaserSlamOptions probe;
    const std::string text = entry.second.as<std::string>();
    const double value = text == "true" ? 1.0 : text == "false" ? 0.0 : entry.second.as<double>();
    EXPECT_TRUE(SetOption(name, value, &probe)) << "unknown parameter " << name;
    EXPECT_DOUBLE_EQ(value, GetOption(name, defaults)) << name << ": the YAML and the code disagree on the default";
  }
  for (const std::string& name : OptionNames()) EXPECT_EQ(in_yaml.count(name), 1u) << name << " missing in slam.yaml";
}

TEST(Options, SetAndGetRoundTrip) {
  LaserSlamOptions options;
  EXPECT_TRUE(SetOption("keyframe_distance", 0.7, &options));
  EXPECT_DOUBLE_EQ(options.keyframe_distance, 0.7);
  EXPECT_TRUE(SetOption("loop_closure", 0.0, &options));
  EXPECT_FALSE(options.loop_closure);
  EXPECT_TRUE(SetOption("ceres_rotation_weight", 9.0, &options));
  EXPECT_DOUBLE_EQ(options.ceres.rotation_weight, 9.0);
  EXPECT_FALSE(SetOption("no_such_parameter", 1.0, &options));
}

TEST(Options, BadSlamParametersAreRefusedByName) {
  EXPECT_EQ(ValidateOptions(LaserSlamOptions()), "");
  // Each value would otherwise end in an OpenCV assertion, a Ceres error or an endless loop.
  const std::vector<std::pair<std::string, double>> bad = {
      {"resolution", 0.0},          {"resolution", -0.05},        {"field_sigma", 0.0},
      {"max_range", -1.0},          {"branch_and_bound_depth", 40}, {"branch_and_bound_depth", 0},
      {"optimizer_max_iterations", -1}, {"loop_query_every", 0},  {"submap_keyframes", 1},
      {"loop_min_score", 1.5},      {"odom_min_trans_stddev", 0.0}, {"ceres_max_iterations", 0},
      {"resolution", std::nan("")},  {"resolution", 1e-6}};
  for (const auto& [name, value] : bad) {
    LaserSlamOptions options;
    ASSERT_TRUE(SetOption(name, value, &options)) << name;
    const std::string why = ValidateOptions(options);
    EXPECT_NE(why.find(name), std::string::npos) << name << " = " << value << ": \"" << why << "\"";
  }
  LaserSlamOptions windows;
  windows.loop_min_window_linear = 5.0;  // above loop_max_window_linear (4)
  EXPECT_NE(ValidateOptions(windows).find("loop_min_window_linear"), std::string::npos);
  EXPECT_THROW(LaserSlam{windows}, std::invalid_argument);
  EXPECT_NO_THROW(LaserSlam{LaserSlamOptions()});
}

// A value its field cannot hold is refused, naming the parameter, instead of being cut to fit
// (0.5 became true, 2.5 became 2, 3e9 wrapped round an int).
TEST(Options, AValueItsFieldCannotHoldIsRefusedByName) {
  const std::vector<std::pair<std::string, double>> bad = {
      {"loop_closure", 0.5},      {"loop_closure", -3.0},         {"submap_keyframes", 2.5},
      {"min_points", 3e9},        {"ceres_max_iterations", 1e12}, {"min_points", -3e9},
      {"submap_keyframes", std::nan("")}, {"loop_closure", std::numeric_limits<double>::infinity()}};
  for (const auto& [name, value] : bad) {
    LaserSlamOptions options;
    const LaserSlamOptions before = options;
    try {
      SetOption(name, value, &options);
      ADD_FAILURE() << name << " = " << value << " was taken";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(name + " is ", 0), 0u) << e.what();
    }
    EXPECT_DOUBLE_EQ(GetOption(name, options), GetOption(name, before)) << name << " changed";
  }
  LaserSlamOptions options;
  EXPECT_TRUE(SetOption("loop_closure", 1.0, &options));
  EXPECT_TRUE(options.loop_closure);
  EXPECT_TRUE(SetOption("min_points", -5.0, &options));  // held exactly; ValidateOptions refuses it
  EXPECT_NE(ValidateOptions(options).find("min_points"), std::string::npos);
  EXPECT_TRUE(SetOption("submap_keyframes", 12.0, &options));
  EXPECT_EQ(options.submap_keyframes, 12);
}

TEST(Options, LocalMapsYamlListsEveryParameterWithItsDefault) {
  const YAML::Node root = YAML::LoadFile(std::string(LM_SOURCE_DIR) + "/config/local_maps.yaml");
  // The node's own parameters, next to the core's: the offline tools skip these names.
  const std::set<std::string>& node_only = tools::LocalMapsNodeParameters();
  const local_maps::AdaptiveLocalMapsOptions defaults;
  EXPECT_EQ(local_maps::ValidateOptions(defaults), "");
  std::set<std::string> in_yaml;
  for (const auto& entry : root) {
    const std::string name = entry.first.as<std::string>();
    in_yaml.insert(name);
    if (node_only.count(name)) continue;
    local_maps::AdaptiveLocalMapsOptions probe;
    const double value = entry.second.as<double>();
    EXPECT_TRUE(local_maps::SetOption(name, value, &probe)) << "unknown parameter " << name;
    EXPECT_NEAR(value, local_maps::GetOption(name, defaults), 1e-6) << name << ": the YAML and the code disagree";
  }
  for (const std::string& name : local_maps::OptionNames()) EXPECT_EQ(in_yaml.count(name), 1u) << name << " missing";
  for (const std::string& name : node_only) EXPECT_EQ(in_yaml.count(name), 1u) << name << " missing";
  const pose_graph::GraphReductionOptions reduction;
  EXPECT_NEAR(root["store_place_radius"].as<double>(), reduction.place_radius, 1e-9);
  EXPECT_NEAR(root["store_place_heading"].as<double>(), reduction.place_heading, 1e-9);
  local_maps::AdaptiveLocalMapsOptions bad;
  bad.map.resolution = 2.0 * bad.map.size;  // coarser than the map
  EXPECT_NE(local_maps::ValidateOptions(bad), "");
  bad = defaults;
  bad.map.ray.max_log_odds = 7.0f;  // beyond one byte per cell
  EXPECT_NE(local_maps::ValidateOptions(bad).find("byte"), std::string::npos);
  bad = defaults;
  bad.map.ray.free_threshold = 0.1f;  // a never-seen cell would read free
  EXPECT_NE(local_maps::ValidateOptions(bad).find("unknown"), std::string::npos);
  bad = defaults;
  bad.map.ray.hit_log_odds = -0.85;  // a hit would lower a cell (and could wrap its byte)
  EXPECT_NE(local_maps::ValidateOptions(bad).find("hit_log_odds"), std::string::npos);
  bad = defaults;
  bad.map.ray.min_log_odds = 0.5;
  EXPECT_NE(local_maps::ValidateOptions(bad).find("min_log_odds"), std::string::npos);
  bad = defaults;
  bad.rebuild_min_shift = -0.01;
  EXPECT_NE(local_maps::ValidateOptions(bad).find("rebuild_min_shift"), std::string::npos);
  // A beam's end is cast to a cell index: a range no finite cell holds is refused up front.
  for (double range : {std::nan(""), 1e9, -1.0}) {
    bad = defaults;
    bad.map.ray.no_return_free_range = range;
    EXPECT_NE(local_maps::ValidateOptions(bad).find("no_return_free_range"), std::string::npos) << range;
  }
  bad = defaults;
  bad.map.ray.max_range = std::numeric_limits<double>::infinity();
  EXPECT_NE(local_maps::ValidateOptions(bad).find("max_range"), std::string::npos);
  bad = defaults;
  bad.map.ray.miss_log_odds = -0.01;  // rounds to no step of a cell's byte: casting would change nothing
  EXPECT_NE(local_maps::ValidateOptions(bad).find("0.025"), std::string::npos);
  // An odd number of cells a side would put a centred grid's cell edges half a cell off the
  // render lattice; an even one passes.
  bad = defaults;
  bad.map.size = 6.05;  // 121 cells at 0.05 m
  EXPECT_NE(local_maps::ValidateOptions(bad).find("even number of cells (it is 121"), std::string::npos)
      << local_maps::ValidateOptions(bad);
  bad.map.size = 6.1;  // 122
  EXPECT_EQ(local_maps::ValidateOptions(bad), "");
}

// The offline tools' config reader: a local_maps.yaml with the node's own names passes; a
// misspelt name, or a core parameter that is not a number, stops the tool naming it.
TEST(Options, AnOfflineToolRefusesAMisspeltNameInTheLocalMapsYaml) {
  const std::string path = testing_files::TempFile("options.yaml");
  auto load = [&](const std::string& text) {
    std::ofstream(path) << text;
    local_maps::AdaptiveLocalMapsOptions options;
    tools::LoadConfig(path, [&](const std::string& n, double v) { return local_maps::SetOption(n, v, &options); },
                      tools::LocalMapsNodeParameters());
    return options;
  };
  EXPECT_NEAR(load("sigma_min: 0.07\nmap_frame: world\ngraph_node: g\nprune_gain: 2\n").sigma_min, 0.07, 1e-12);
  try {
    load("sigma_mn: 0.07\n");
    ADD_FAILURE() << "a misspelt name was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'sigma_mn'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load("sigma_min: small\n"), std::runtime_error);
  EXPECT_THROW(load("frame_of_map: map\n"), std::runtime_error);  // a string under an unknown name
  std::remove(path.c_str());
}

}  // namespace
}  // namespace slam
}  // namespace lifelong_mapping
