#include "lifelong_mapping_ros/graph_follower.h"

#include <lifelong_mapping/GetPoseGraph.h>

#include <exception>
#include <utility>

#include "lifelong_mapping_ros/conversions.h"

namespace lifelong_mapping {
namespace ros_conversions {

GraphFollower::GraphFollower(ros::NodeHandle nh, const std::string& graph_node, OnChange on_change, OnRestart on_restart)
    : on_change_(std::move(on_change)), on_restart_(std::move(on_restart)) {
  const std::string node = nh.resolveName(graph_node);
  updates_topic_ = node + "/graph_updates";
  get_service_ = node + "/get_graph";
  // Deltas are small; a deep queue keeps a busy follower from dropping (and then fetching).
  sub_ = nh.subscribe(updates_topic_, 1000, &GraphFollower::OnUpdate, this);
}

bool GraphFollower::Fetch(double wait, std::string* why) {
  lifelong_mapping::GetPoseGraph get;
  if (!ros::service::waitForService(get_service_, ros::Duration(wait))) {
    *why = get_service_ + " is not available";
    return false;
  }
  if (!ros::service::call(get_service_, get)) {
    *why = "the call of " + get_service_ + " failed";
    return false;
  }
  if (OfAnotherRun(get.response.origin)) {
    *why = get_service_ + " answered with the graph of another run (the SLAM node restarted)";
    return false;
  }
  try {
    replica_.Apply(WholeGraphDelta(get.response.graph, get.response.origin, get.response.revision));
    frame_id_ = get.response.graph.header.frame_id;
  } catch (const std::exception& e) {
    *why = std::string("the graph from ") + get_service_ + " is malformed: " + e.what();
    return false;
  }
  ++fetches_;
  return true;
}

bool GraphFollower::OfAnotherRun(uint64_t origin) {
  if (!replica_.has_graph() || origin == replica_.origin()) return false;
  if (!restarted_) {
    restarted_ = true;
    if (on_restart_) on_restart_();
  }
  return true;
}

void GraphFollower::OnUpdate(const lifelong_mapping::PoseGraphUpdate::ConstPtr& msg) {
  if (OfAnotherRun(msg->origin)) return;
  frame_id_ = msg->header.frame_id;
  pose_graph::GraphReplica::Result result;
  try {
    result = replica_.Apply(FromPoseGraphUpdateMsg(*msg));
  } catch (const std::exception& e) {  // the replica kept its last good graph: the whole graph mends it
    ROS_WARN_THROTTLE(2.0, "%s: %s", updates_topic_.c_str(), e.what());
    result = pose_graph::GraphReplica::Result::kGap;
  }
  if (result == pose_graph::GraphReplica::Result::kGap) {
    std::string why;
    if (!Fetch(1.0, &why)) {
      ROS_WARN_THROTTLE(2.0, "%s: update %lu does not follow the graph held (revision %lu) and the whole graph could "
                        "not be fetched: %s; waiting for the next update", updates_topic_.c_str(),
                        static_cast<unsigned long>(msg->revision), static_cast<unsigned long>(replica_.revision()), why.c_str());
      return;
    }
  }
  // A stale final update still means the replica (fetched meanwhile) holds the final graph.
  const bool held = replica_.has_graph() && replica_.origin() == msg->origin && replica_.revision() >= msg->revision;
  if (result == pose_graph::GraphReplica::Result::kStale && !msg->is_final) return;
  if (held || result == pose_graph::GraphReplica::Result::kApplied) on_change_(msg->is_final && held);
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
