// File paths that users pass to the nodes (~store, ~save_map's directory, ~save_store's path).
// roslaunch starts every node in ROS_HOME (~/.ros), not in the shell's directory, so a relative
// path would silently land there: it is made absolute, and the node says where it points.
#ifndef LIFELONG_MAPPING_ROS_NODE_PATHS_H_
#define LIFELONG_MAPPING_ROS_NODE_PATHS_H_

#include <string>

namespace lifelong_mapping {
namespace ros_conversions {

// `path` made absolute against the node's working directory ("" stays ""); a relative one is
// reported with ROS_WARN, naming `what` (e.g. "store") and where it resolved to.
std::string AbsoluteNodePath(const std::string& path, const std::string& what);

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_NODE_PATHS_H_
