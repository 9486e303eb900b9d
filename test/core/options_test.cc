// config/slam.yaml and the options table agree: every parameter documented, every key known.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <set>

#include "lifelong_mapping/slam/laser_slam_options.h"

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

}  // namespace
}  // namespace slam
}  // namespace lifelong_mapping
