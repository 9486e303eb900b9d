#include "lifelong_mapping_ros/node_paths.h"

#include <ros/console.h>

#include <filesystem>

namespace lifelong_mapping {
namespace ros_conversions {

std::string AbsoluteNodePath(const std::string& path, const std::string& what) {
  if (path.empty()) return path;
  const std::filesystem::path given(path);
  if (given.is_absolute()) return path;
  const std::string absolute = std::filesystem::absolute(given).lexically_normal().string();
  ROS_WARN("%s '%s' is a relative path: it is %s (roslaunch runs nodes in ROS_HOME, ~/.ros by default; "
           "give an absolute path, e.g. $PWD/%s)",
           what.c_str(), path.c_str(), absolute.c_str(), path.c_str());
  return absolute;
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
