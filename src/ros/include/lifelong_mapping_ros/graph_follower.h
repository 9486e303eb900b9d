// A replica of slam_graph_node's pose graph in another node (local_maps_node): it
// applies ~graph_updates (PoseGraphUpdate.msg, pose_graph::GraphReplica), O(change) per keyframe,
// and fetches the whole graph from ~get_graph when it finds a gap (it started late, a message was
// dropped). It follows one run of the SLAM node: when the node restarts, its updates and its
// ~get_graph carry another origin and a new run's graph, whose node ids start again and mean
// other nodes. That graph is not taken; the replica keeps the old run's last graph, restarted()
// turns true and on_restart is called once, so that the caller (whose maps are anchored to the
// old run's nodes) can save what it holds against the graph it was made on.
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
  // Called once, when a graph of another run of the SLAM node first arrives (see above).
  using OnRestart = std::function<void()>;
  // `graph_node`: the SLAM node's name (resolved in `nh`'s namespace); its ~graph_updates and
  // ~get_graph are used. Callbacks run on `nh`'s callback queue.
  GraphFollower(ros::NodeHandle nh, const std::string& graph_node, OnChange on_change, OnRestart on_restart = {});

  bool has_graph() const { return replica_.has_graph(); }
  const pose_graph::PoseGraph& graph() const { return replica_.graph(); }
  // Fetches the whole graph from ~get_graph now (waiting up to `wait` s for the service); false,
  // with the reason in `why`, if it could not (also when it is another run's: see above).
  // on_change is not called.
  bool Fetch(double wait, std::string* why);
  // Whether a SLAM node publishes ~graph_updates.
  bool HasPublisher() const { return sub_.getNumPublishers() > 0; }
  const std::string& updates_topic() const { return updates_topic_; }
  // The run of the SLAM node whose graph is held (0 before any).
  uint64_t origin() const { return replica_.origin(); }
  // The frame the SLAM node names its graph in (the header of what it last sent; "" before any).
  const std::string& frame_id() const { return frame_id_; }
  // Whether a graph of another run than the one held has arrived (the SLAM node restarted).
  bool restarted() const { return restarted_; }
  size_t fetches() const { return fetches_; }

 private:
  void OnUpdate(const lifelong_mapping::PoseGraphUpdate::ConstPtr& msg);
  // True (and restarted() from then on) when `origin` is not the run whose graph is held.
  bool OfAnotherRun(uint64_t origin);

  pose_graph::GraphReplica replica_;
  OnChange on_change_;
  OnRestart on_restart_;
  bool restarted_ = false;
  std::string updates_topic_, get_service_, frame_id_;
  ros::Subscriber sub_;
  size_t fetches_ = 0;
};

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_GRAPH_FOLLOWER_H_
