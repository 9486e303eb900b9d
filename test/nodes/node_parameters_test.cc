// rostest of NodeParameters, the strict reader of a node's private parameters, on a real
// parameter server: a value of the wrong type and a name the node never asks for (a misspelt
// one) and a number that is not finite are errors naming the parameter; an integer passes for a number; a name declared for a
// later read is not taken for a misspelt one; an unset name is written back with the value taken.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "lifelong_mapping_ros/node_parameters.h"

namespace {

using lifelong_mapping::ros_conversions::NodeParameters;

// A fresh private namespace per test, so that the tests do not see each other's parameters.
ros::NodeHandle Namespace(const std::string& name) {
  ros::NodeHandle nh("~/" + name);
  nh.deleteParam("");
  return nh;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(NodeParameters, ReadsSetValuesAndKeepsDefaultsOfUnsetOnes) {
  ros::NodeHandle nh = Namespace("plain");
  nh.setParam("rate", 5);  // an integer where a number is expected
  nh.setParam("frame", std::string("odom"));
  nh.setParam("enabled", false);
  NodeParameters params(nh);
  EXPECT_DOUBLE_EQ(params.Get("rate", 1.0), 5.0);
  EXPECT_EQ(params.Get<std::string>("frame", "map"), "odom");
  EXPECT_FALSE(params.Get("enabled", true));
  EXPECT_EQ(params.Get("queue", 7), 7);
  EXPECT_EQ(ErrorOf([&] { params.RejectUnknown(); }), "");
}

// An unset name is written back with the value taken, so that `rosparam get` shows it; a set
// one is left as it is, and a look into another node's namespace writes nothing there.
TEST(NodeParameters, WritesBackTheValueTakenForAnUnsetName) {
  ros::NodeHandle nh = Namespace("written");
  nh.setParam("rate", 5);
  NodeParameters params(nh);
  EXPECT_DOUBLE_EQ(params.Get("rate", 1.0), 5.0);
  EXPECT_EQ(params.Get("queue", 7), 7);
  EXPECT_EQ(params.Get<std::string>("frame", "map"), "map");
  EXPECT_TRUE(params.Get("enabled", true));
  int rate = 0, queue = 0;
  std::string frame;
  bool enabled = false;
  EXPECT_TRUE(nh.getParam("rate", rate) && rate == 5) << "a set value was overwritten";
  EXPECT_TRUE(nh.getParam("queue", queue) && queue == 7);
  EXPECT_TRUE(nh.getParam("frame", frame) && frame == "map");
  EXPECT_TRUE(nh.getParam("enabled", enabled) && enabled);
  ros::NodeHandle other = Namespace("other_node");
  EXPECT_DOUBLE_EQ(NodeParameters(other, false).Get("render_resolution", 0.05), 0.05);
  EXPECT_FALSE(other.hasParam("render_resolution"));
}

TEST(NodeParameters, AValueOfTheWrongTypeIsAnErrorNamingIt) {
  ros::NodeHandle nh = Namespace("typed");
  nh.setParam("publish_period", std::string("2"));
  nh.setParam("map_frame", 5);
  NodeParameters params(nh);
  const std::string number = ErrorOf([&] { params.Get("publish_period", 1.0); });
  EXPECT_NE(number.find("typed/publish_period must be a number"), std::string::npos) << number;
  EXPECT_NE(number.find("(given the text \"2\"; quoted: write it without quotes)"), std::string::npos) << number;
  const std::string text = ErrorOf([&] { params.Get<std::string>("map_frame", "map"); });
  EXPECT_NE(text.find("typed/map_frame must be a string (given a number)"), std::string::npos) << text;
  nh.setParam("sigma_min", std::string("1e-4"));  // what PyYAML makes of `sigma_min: 1e-4`
  const std::string option = ErrorOf([&] {
    params.ReadOptions({"sigma_min"}, [](const std::string&, double) { ADD_FAILURE() << "a text was set"; });
  });
  EXPECT_NE(option.find("typed/sigma_min must be a number or a boolean (given the text \"1e-4\"; YAML 1.1 reads a "
                        "number without a dot, such as 1e-4, as text: write 1.0e-4)"),
            std::string::npos)
      << option;
}

// .nan and .inf mean nothing for any parameter of these nodes (a NaN tf_wait would throw inside a
// scan callback, an infinite start pose would poison the graph): refused by name, in the node's
// own reads and in a core option table's.
TEST(NodeParameters, ANonFiniteNumberIsAnErrorNamingIt) {
  ros::NodeHandle nh = Namespace("finite");
  nh.setParam("tf_wait", std::numeric_limits<double>::quiet_NaN());
  nh.setParam("start_x", std::numeric_limits<double>::infinity());
  nh.setParam("sigma_min", -std::numeric_limits<double>::infinity());
  NodeParameters params(nh);
  const std::string nan = ErrorOf([&] { params.Get("tf_wait", 0.2); });
  EXPECT_NE(nan.find("finite/tf_wait must be a finite number"), std::string::npos) << nan;
  const std::string inf = ErrorOf([&] { params.Get("start_x", 0.0); });
  EXPECT_NE(inf.find("finite/start_x must be a finite number"), std::string::npos) << inf;
  const std::string option = ErrorOf([&] {
    params.ReadOptions({"sigma_min"}, [](const std::string&, double) { ADD_FAILURE() << "an infinite value was set"; });
  });
  EXPECT_NE(option.find("finite/sigma_min must be a finite number"), std::string::npos) << option;
}

// A duration beyond roscpp's range (a "wait for ever" of 1e10 s would throw inside a timer or a
// callback) or below zero is refused by name at start, with the bound.
TEST(NodeParameters, ASecondsValueOutOfItsRangeIsAnErrorNamingIt) {
  ros::NodeHandle nh = Namespace("seconds");
  nh.setParam("final_graph_wait", 1e10);
  nh.setParam("tf_wait", -0.5);
  nh.setParam("drain_seconds", 5);
  NodeParameters params(nh);
  const std::string huge = ErrorOf([&] { params.GetSeconds("final_graph_wait", 10.0, 3600.0); });
  EXPECT_NE(huge.find("seconds/final_graph_wait must lie in [0, 3600] s"), std::string::npos) << huge;
  const std::string negative = ErrorOf([&] { params.GetSeconds("tf_wait", 0.2, 60.0); });
  EXPECT_NE(negative.find("seconds/tf_wait must lie in [0, 60] s"), std::string::npos) << negative;
  EXPECT_DOUBLE_EQ(params.GetSeconds("drain_seconds", 1.0, 3600.0), 5.0);
  EXPECT_DOUBLE_EQ(params.GetSeconds("service_wait", 0.25, 3600.0), 0.25);
}

// A grid resolution finer than grid::kMinResolution (or not positive) is refused by name, not left to
// fail the grid's allocation at every publish.
TEST(NodeParameters, AGridResolutionHasALowerBound) {
  ros::NodeHandle nh = Namespace("resolutions");
  nh.setParam("render_resolution", 1e-5);
  nh.setParam("map_resolution", -0.05);
  nh.setParam("fine_resolution", 0.005);
  NodeParameters params(nh);
  for (const char* name : {"render_resolution", "map_resolution"}) {
    const std::string error = ErrorOf([&] { params.GetResolution(name, 0.05); });
    EXPECT_NE(error.find(std::string("resolutions/") + name + " must be at least 0.005 m"), std::string::npos) << error;
  }
  EXPECT_DOUBLE_EQ(params.GetResolution("fine_resolution", 0.05), 0.005);
  EXPECT_DOUBLE_EQ(params.GetResolution("unset_resolution", 0.05), 0.05);
}

TEST(NodeParameters, ANameTheNodeNeverReadsIsAnError) {
  ros::NodeHandle nh = Namespace("misspelt");
  nh.setParam("sigma_mn", 0.1);
  nh.setParam("tf_wait", 0.5);
  nh.setParam("later", 3);
  nh.setParam("nested/deeper", 1.0);
  NodeParameters params(nh);
  EXPECT_DOUBLE_EQ(params.Get("tf_wait", 0.2), 0.5);
  params.ReadOptions({"sigma_min"}, [](const std::string&, double) { ADD_FAILURE() << "sigma_min is not set"; });
  params.Declare("later");
  nh.setParam("old_name", "x");
  params.Renamed("old_name", "use new_name");
  const std::string error = ErrorOf([&] { params.RejectUnknown(); });
  EXPECT_NE(error.find("old_name (renamed: use new_name)"), std::string::npos) << error;
  EXPECT_NE(error.find("sigma_mn"), std::string::npos) << error;
  EXPECT_NE(error.find("nested"), std::string::npos) << error;
  EXPECT_EQ(error.find("tf_wait"), std::string::npos) << error;
  EXPECT_EQ(error.find("later"), std::string::npos) << error;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "node_parameters_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
