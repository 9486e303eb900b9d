// A replica of slam_graph_node's pose graph in another node (local_maps_node, pruning_node): it
// applies ~graph_updates (PoseGraphUpdate.msg, pose_graph::GraphReplica), O(change) per keyframe,
// and fetches the whole graph from ~get_graph when it finds a gap (it started late, a message was
// dropped). A SLAM node that restarted is followed too (its updates carry another origin), but
// its graph is a new run's: origin() tells the caller, whose own state (maps anchored to the old
// run's nodes) it cannot mend.
#ifndef LIFELONG_MAPPING_ROS_GRAPH_FOLLOWER_H_
#define LIFELONG_MAPPING_ROS_GRAPH_FOLLOWER_H_

#include <lifelong_mapping/PoseGraphUpdate.h>
#include <ros/ros.h>

#include <functional>
#include <string>

#include "lifelong_mapping/pose_graph/graph_delta.h"

namespace lifelong_mapping {
namespace ros_conversions {

class GraphFollower {
 public:
  // Called after the replica changed; `is_final`: it now holds the session's final graph.
  using OnChange = std::function<void(bool is_final)>;
  // `graph_node`: the SLAM node's name (resolved in `nh`'s namespace); its ~graph_updates and
  // ~get_graph are used. Callbacks run on `nh`'s callback queue.
  GraphFollower(ros::NodeHandle nh, const std::string& graph_node, OnChange on_change);

  bool has_graph() const { return replica_.has_graph(); }
  const pose_graph::PoseGraph& graph() const { return replica_.graph(); }
  // Fetches the whole graph from ~get_graph now (waiting up to `wait` s for the service); false,
  // with the reason in `why`, if it could not. on_change is not called.
  bool Fetch(double wait, std::string* why);
  // Whether a SLAM node publishes ~graph_updates.
  bool HasPublisher() const { return sub_.getNumPublishers() > 0; }
  const std::string& updates_topic() const { return updates_topic_; }
  // The run of the SLAM node whose graph is held (0 before any).
  uint64_t origin() const { return replica_.origin(); }
  size_t fetches() const { return fetches_; }

 private:
  void OnUpdate(const lifelong_mapping::PoseGraphUpdate::ConstPtr& msg);

  pose_graph::GraphReplica replica_;
  OnChange on_change_;
  std::string updates_topic_, get_service_;
  ros::Subscriber sub_;
  size_t fetches_ = 0;
};

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_GRAPH_FOLLOWER_H_
