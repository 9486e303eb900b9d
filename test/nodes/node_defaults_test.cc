// rostest: each node started with no parameter at all writes the value it takes for every one of
// its own parameters back to its namespace (NodeParameters); every such value must be in the
// launch file a user starts the node with (launch/*.launch with its config/*.yaml, read by
// `roslaunch --dump-params`, so nothing is started twice), and equal. A default changed in the
// code but not in the YAML, or a parameter added without a documented line, fails here.
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <map>
#include <set>
#include <string>

namespace {

// `roslaunch --dump-params` of a launch file of this package: "/node/name: value" lines.
YAML::Node DumpParams(const std::string& launch) {
  const std::string command = "roslaunch --dump-params " + std::string(LM_SOURCE_DIR) + "/launch/" + launch + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return YAML::Node();
  std::string text;
  std::array<char, 4096> buffer;
  for (size_t n; (n = fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0;) text.append(buffer.data(), n);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ADD_FAILURE() << command << " printed no YAML (" << e.what() << "):\n" << text;
    return YAML::Node();
  }
}

// "" when the node's value and the launch file's agree, else what each says.
std::string Compare(const XmlRpc::XmlRpcValue& node_value, const YAML::Node& launch_value) {
  XmlRpc::XmlRpcValue value = node_value;  // the accessors are not const
  const std::string given = launch_value.as<std::string>();
  switch (value.getType()) {
    case XmlRpc::XmlRpcValue::TypeDouble:
    case XmlRpc::XmlRpcValue::TypeInt: {
      const double code = value.getType() == XmlRpc::XmlRpcValue::TypeInt ? static_cast<int>(value) : static_cast<double>(value);
      double yaml = std::nan("");
      try {
        yaml = launch_value.as<double>();
      } catch (const YAML::Exception&) {
      }
      if (std::abs(code - yaml) <= 1e-9 * std::max(1.0, std::abs(code))) return "";
      return "code " + std::to_string(code) + ", launch " + given;
    }
    case XmlRpc::XmlRpcValue::TypeBoolean: {
      const bool code = value;
      if (given == (code ? "true" : "false")) return "";
      return std::string("code ") + (code ? "true" : "false") + ", launch " + given;
    }
    case XmlRpc::XmlRpcValue::TypeString: {
      const std::string code = value;
      if (given == code) return "";
      return "code \"" + code + "\", launch \"" + given + "\"";
    }
    default:
      return "a value of XmlRpc type " + std::to_string(value.getType()) + " in the code";
  }
}

// Waits for the bare node's service (its parameters are read before it is advertised), then
// checks each parameter it wrote back against `launch`; at least `own` of them (the node's own
// parameters, as many as it reads today: fewer means some are read around NodeParameters).
void ExpectDefaultsInLaunch(const std::string& node, const std::string& service, const std::string& launch, int own) {
  ASSERT_TRUE(ros::service::waitForService("/bare/" + node + "/" + service, ros::Duration(60.0))) << node << " did not start";
  XmlRpc::XmlRpcValue written;
  ASSERT_TRUE(ros::param::get("/bare/" + node, written));
  ASSERT_EQ(written.getType(), XmlRpc::XmlRpcValue::TypeStruct);
  const YAML::Node dumped = DumpParams(launch);
  ASSERT_TRUE(dumped.IsMap()) << launch;
  int compared = 0;
  for (auto& [name, value] : written) {
    const YAML::Node given = dumped["/" + node + "/" + name];
    if (!given) {
      ADD_FAILURE() << node << "/" << name << " is not in launch/" << launch << " or its config/*.yaml";
      continue;
    }
    EXPECT_EQ(Compare(value, given), "") << node << "/" << name;
    ++compared;
  }
  EXPECT_GE(compared, own) << node << " wrote back too few parameters to be reading them through NodeParameters";
}

TEST(NodeDefaults, SlamGraphNodeTakesItsLaunchFilesValues) {
  ExpectDefaultsInLaunch("slam_graph_node", "relative_covariance", "slam.launch", 16);
}

TEST(NodeDefaults, LocalMapsNodeTakesItsLaunchFilesValues) {
  ExpectDefaultsInLaunch("local_maps_node", "get_local_maps", "local_maps.launch", 23);
}

TEST(NodeDefaults, PruningNodeTakesItsLaunchFilesValues) {
  ExpectDefaultsInLaunch("pruning_node", "prune", "pruning.launch", 4);
}

// Started without a laser, both nodes say so within their watch period (10 s), naming the topic
// they listen on, instead of waiting in silence; the SLAM node's graph updates do have a
// publisher here, so local_maps_node does not call graph_node misspelt (a warning it gives from
// its second watch on: the test listens until local_maps_node has said "no scan" twice).
TEST(NodeDefaults, WithoutScansBothNodesSaySoNamingTheirTopic) {
  ros::NodeHandle nh;
  std::map<std::string, int> said_no_scan;
  std::set<std::string> said_no_graph;
  const ros::Subscriber rosout = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const rosgraph_msgs::Log::ConstPtr& log) {
    if (log->msg.find("no scan on /bare/scan yet") != std::string::npos) ++said_no_scan[log->name];
    if (log->msg.find("nothing publishes") != std::string::npos) said_no_graph.insert(log->name);
  });
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(45.0);
  while (ros::ok() && ros::WallTime::now() < end &&
         !(said_no_scan["/bare/slam_graph_node"] >= 1 && said_no_scan["/bare/local_maps_node"] >= 2)) {
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  for (const ros::WallTime after = ros::WallTime::now() + ros::WallDuration(1.0); ros::WallTime::now() < after;) {
    ros::spinOnce();  // a graph warning comes just after the second watch's scan warning
    ros::WallDuration(0.05).sleep();
  }
  EXPECT_GE(said_no_scan["/bare/slam_graph_node"], 1);
  EXPECT_GE(said_no_scan["/bare/local_maps_node"], 2) << "local_maps_node's second watch did not come";
  EXPECT_TRUE(said_no_graph.empty()) << "local_maps_node said nothing publishes the graph updates";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_defaults_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
