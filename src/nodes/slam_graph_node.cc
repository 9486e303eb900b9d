// slam_graph_node: the ROS adapter of slam::LaserSlam. Scans arrive on /scan, the odometry pose at
// each scan's stamp comes from TF (odom → base_link), the laser's mounting from TF too. A worker
// thread runs the SLAM core (matching, loop closure, Ceres optimization) so the callbacks never
// block, and /scan and the TF timer have callback queues and threads of their own, so that neither
// waits behind a service or render holding the SLAM core (map -> odom goes on during an
// optimization, and no scan is dropped while ~optimize runs); the node publishes ~graph_updates
// (the graph's changes, pose_graph/graph_delta.h), ~graph, ~path and ~markers (whole, only while
// subscribed), ~map and TF map → odom, and serves ~get_graph, ~relative_covariance, ~optimize and
// ~save_map. Stopped (SIGINT: Ctrl-C, or roslaunch at the end
// of a mission), it maps the scans it had queued (up to ~drain_seconds), optimizes once more and
// publishes that final graph (is_final) for local_maps_node to save, then shuts down.
// Parameters: config/slam.yaml (core) and launch/slam.launch.
#include <geometry_msgs/TransformStamped.h>
#include <lifelong_mapping/GetPoseGraph.h>
#include <lifelong_mapping/OptimizeGraph.h>
#include <lifelong_mapping/PoseGraph.h>
#include <lifelong_mapping/PoseGraphUpdate.h>
#include <lifelong_mapping/RelativeCovariance.h>
#include <lifelong_mapping/SaveMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <mutex>
#include <thread>

#include "lifelong_mapping/evaluation/relations_metric.h"
#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/io/graph_file.h"
#include "lifelong_mapping/pose_graph/relative_covariance.h"
#include "lifelong_mapping_ros/conversions.h"
#include "lifelong_mapping_ros/huge_page_malloc.h"
#include "lifelong_mapping_ros/node_parameters.h"
#include "lifelong_mapping_ros/node_paths.h"
#include "lifelong_mapping_ros/scan_input.h"
#include "lifelong_mapping_ros/shutdown_request.h"
#include "lifelong_mapping/slam/laser_slam.h"
#include "lifelong_mapping/store/map_store.h"

namespace lm = lifelong_mapping;
namespace conv = lifelong_mapping::ros_conversions;

namespace {

class SlamGraphNode {
 public:
  SlamGraphNode() : private_nh_("~"), tf_listener_(tf_buffer_) {
    lm::slam::LaserSlamOptions options;
    conv::NodeParameters params(private_nh_);
    params.ReadOptions(lm::slam::OptionNames(),
                       [&](const std::string& name, double value) { lm::slam::SetOption(name, value, &options); });
    map_frame_ = params.Get<std::string>("map_frame", "map");
    odom_frame_ = params.Get<std::string>("odom_frame", "odom");
    base_frame_ = params.Get<std::string>("base_frame", "base_link");
    map_resolution_ = params.GetResolution("map_resolution", 0.05);
    map_publish_period_ = params.GetSeconds("map_publish_period", 5.0, conv::kMaxPeriodSeconds);
    tf_publish_period_ = params.GetSeconds("tf_publish_period", 0.05, conv::kMaxPeriodSeconds);
    transform_tolerance_ = params.Get("transform_tolerance", 0.1);
    tf_wait_ = params.GetSeconds("tf_wait", 0.2, conv::kMaxTfWaitSeconds);
    queue_size_ = params.Get("queue_size", 1000);
    drain_seconds_ = params.GetSeconds("drain_seconds", 5.0, conv::kMaxPeriodSeconds);
    session_ = params.Get("session", -1);
    const std::string store = conv::AbsoluteNodePath(params.Get<std::string>("store", ""), "slam_graph_node: store");
    const lm::geometry::Pose2 start(params.Get("start_x", 0.0), params.Get("start_y", 0.0), params.Get("start_theta", 0.0));
    // Read again at each ~relative_covariance call (it may be changed at run time); checked now.
    if (params.Get("exact_covariance_max_nodes", 20000) < 1) {
      throw std::invalid_argument("slam_graph_node: exact_covariance_max_nodes must be at least 1");
    }
    params.RejectUnknown();
    if (!(map_publish_period_ > 0.0) || !(tf_publish_period_ > 0.0) || queue_size_ < 1) {
      throw std::invalid_argument("slam_graph_node: map_publish_period, tf_publish_period and queue_size must be positive");
    }
    if (!(transform_tolerance_ >= 0.0)) throw std::invalid_argument("slam_graph_node: transform_tolerance must be >= 0");
    // Stamping TF this far ahead is no tolerance any more (and far enough overflows ros::Time
    // inside the TF timer, which roscpp does not catch).
    if (transform_tolerance_ > 10.0) throw std::invalid_argument("slam_graph_node: transform_tolerance must be at most 10 s");
    // Under simulated time, time goes back only when a bag is played again: then a scan stamped
    // far back is refused even if the bag ends where it starts (its odometry then goes on).
    options.take_clock_steps = !ros::Time::isSimTime();
    ray_.max_range = options.max_range;
    scan_input_ = std::make_unique<conv::ScanInput>(tf_buffer_, base_frame_, tf_wait_);
    // A mission on a stored map (~store): the earlier sessions' graph and keyframe scans, and this
    // session's number after theirs unless ~session says otherwise. A foreign or damaged store
    // stops the node (it is never overwritten).
    lm::store::MapSnapshot prior;
    if (!store.empty() && lm::store::StoreExists(store)) prior = lm::store::LoadStore(store, {});
    if (session_ < 0) session_ = lm::store::NextSession(prior);
    lm::store::RequireNewSession(prior, session_, store);
    slam_ = std::make_unique<lm::slam::LaserSlam>(options, session_);
    if (!prior.graph.nodes().empty()) {
      slam_->LoadPrior(prior.graph, prior.scans, start);
      ROS_INFO("slam_graph_node: loaded %zu nodes of %zu session(s) from %s; this is session %d", prior.graph.nodes().size(),
               prior.sessions.size(), store.c_str(), session_);
    }

    // Latched: a follower that starts late gets the last update, finds the gap and fetches.
    updates_pub_ = private_nh_.advertise<lifelong_mapping::PoseGraphUpdate>("graph_updates", 100, true);
    graph_pub_ = private_nh_.advertise<lifelong_mapping::PoseGraph>("graph", 1, true);
    path_pub_ = private_nh_.advertise<nav_msgs::Path>("path", 1, true);
    markers_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 1, true);
    map_pub_ = private_nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    // Scans and TF on queues of their own (see the top of this file), each served by one thread.
    ros::NodeHandle scan_nh, tf_nh;
    scan_nh.setCallbackQueue(&scan_queue_);
    tf_nh.setCallbackQueue(&tf_queue_);
    scan_sub_ = scan_nh.subscribe("scan", 200, &SlamGraphNode::OnScan, this);
    covariance_srv_ = private_nh_.advertiseService("relative_covariance", &SlamGraphNode::OnRelativeCovariance, this);
    save_srv_ = private_nh_.advertiseService("save_map", &SlamGraphNode::OnSaveMap, this);
    optimize_srv_ = private_nh_.advertiseService("optimize", &SlamGraphNode::OnOptimize, this);
    get_graph_srv_ = private_nh_.advertiseService("get_graph", &SlamGraphNode::OnGetGraph, this);
    tf_timer_ = tf_nh.createWallTimer(ros::WallDuration(tf_publish_period_), &SlamGraphNode::PublishTf, this);
    map_timer_ = nh_.createWallTimer(ros::WallDuration(map_publish_period_), &SlamGraphNode::OnMapTimer, this);
    watch_timer_ = nh_.createWallTimer(ros::WallDuration(kWatchPeriod), &SlamGraphNode::OnWatch, this);
    worker_ = std::thread(&SlamGraphNode::Work, this);
    scan_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &scan_queue_);
    tf_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &tf_queue_);
    scan_spinner_->start();
    tf_spinner_->start();
    ROS_INFO("slam_graph_node: frames %s -> %s -> %s, %zu parameters", map_frame_.c_str(), odom_frame_.c_str(),
             base_frame_.c_str(), lm::slam::OptionNames().size());
  }

  ~SlamGraphNode() {
    if (scan_spinner_) scan_spinner_->stop();
    if (tf_spinner_) tf_spinner_->stop();
    StopWorker(ros::WallTime());
  }

  // The end of the session: the queued scans mapped (for up to drain_seconds), the final
  // optimization (LaserSlam::Finish), and the graph published with is_final, given time to reach
  // the subscribers before ROS goes down.
  void Finish() {
    finishing_ = true;  // ~optimize refuses from now on: the final graph must stay the last update
    const size_t queued = StopWorker(ros::WallTime::now() + ros::WallDuration(drain_seconds_));
    if (queued > 0) ROS_WARN("slam_graph_node: %zu queued scans left unmapped at shutdown (drain_seconds)", queued);
    {
      std::lock_guard<std::mutex> lock(slam_mutex_);
      const ros::WallTime start = ros::WallTime::now();
      try {
        if (!slam_->keyframes().empty()) slam_->Finish();
      } catch (const std::exception& e) {
        ROS_ERROR("slam_graph_node: the final optimization failed: %s", e.what());
      }
      // Published even when nothing was mapped, so that local_maps_node does not wait in vain.
      SetMapToOdom(false);
      PublishGraph(true);
      ROS_INFO("slam_graph_node: final graph published (%zu nodes, %zu loop closures, optimized in %.2f s)",
               slam_->graph().nodes().size(), slam_->graph().NumLoopClosures(), (ros::WallTime::now() - start).toSec());
    }
    // Unlocked: the message is written to the subscribers' sockets meanwhile, and ~get_graph answers.
    ros::WallDuration(1.0).sleep();
  }

 private:
  // Stops the worker once the queue is empty or at `drain_until` (at once if that has passed);
  // returns the scans left in the queue.
  size_t StopWorker(const ros::WallTime& drain_until) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      stop_ = true;
      drain_until_ = drain_until;
    }
    queue_cv_.notify_all();
    if (worker_.joinable()) worker_.join();
    std::lock_guard<std::mutex> lock(queue_mutex_);
    return queue_.size();
  }

  // Each kind of problem (the reason up to its first ':' or digit) is reported at most every 2 s
  // per scan frame: a scan from a frame nobody publishes is not hidden behind the transform the
  // node is waiting for on its own laser's scans.
  bool ShouldWarn(const std::string& reason, const std::string& frame = "") {
    const std::string kind = reason.substr(0, reason.find_first_of(":0123456789")) + "|" + frame;
    std::lock_guard<std::mutex> lock(warn_mutex_);
    const ros::WallTime now = ros::WallTime::now();
    auto it = last_warned_.find(kind);
    if (it != last_warned_.end() && (now - it->second).toSec() < 2.0) return false;
    last_warned_[kind] = now;
    return true;
  }

  // Every kWatchPeriod s of wall time until the input is there: says what is missing, where the
  // node would otherwise wait in silence (the laser on another topic; a bag under simulated time
  // played without --clock, which leaves the time at 0 and map -> odom unpublished).
  void OnWatch(const ros::WallTimerEvent&) {
    if (!got_scan_) {
      ROS_WARN("slam_graph_node: no scan on %s yet (%u publisher(s)); is the laser on another topic (scan_topic:=...)?",
               scan_sub_.getTopic().c_str(), scan_sub_.getNumPublishers());
    } else if (ros::Time::isSimTime() && ros::Time::now().isZero()) {
      ROS_WARN("slam_graph_node: /use_sim_time is true but no /clock has come: scans are mapped, but map -> odom is "
               "not published until the time runs (play the bag with --clock, or set use_sim_time false)");
    } else {
      watch_timer_.stop();
    }
  }

  void OnScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
    got_scan_ = true;
    lm::sensor::LaserScan scan;
    std::string why;
    if (!scan_input_->Convert(*msg, &odom_frame_, &scan, &why)) {
      if (ShouldWarn(why, msg->header.frame_id)) {
        ROS_WARN("slam_graph_node: skipping scan at %.3f from '%s': %s", msg->header.stamp.toSec(),
                 msg->header.frame_id.c_str(), why.c_str());
      }
      return;
    }
    std::lock_guard<std::mutex> lock(queue_mutex_);
    if (static_cast<int>(queue_.size()) >= queue_size_) {
      ROS_WARN_THROTTLE(2.0, "slam_graph_node: falling behind, dropping the oldest queued scan");
      queue_.pop_front();
    }
    queue_.push_back(std::move(scan));
    queue_cv_.notify_one();
  }

  void Work() {
    while (true) {
      lm::sensor::LaserScan scan;
      {
        std::unique_lock<std::mutex> lock(queue_mutex_);
        queue_cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
        if (stop_ && (queue_.empty() || ros::WallTime::now() >= drain_until_)) return;
        scan = std::move(queue_.front());
        queue_.pop_front();
      }
      std::lock_guard<std::mutex> lock(slam_mutex_);
      lm::slam::AddScanResult result;
      try {
        result = slam_->AddScan(scan);
      } catch (const std::exception& e) {  // a bug or an input nothing checked: this scan, not the node
        if (ShouldWarn(std::string("error ") + e.what())) {
          ROS_ERROR("slam_graph_node: scan at %.3f dropped, the SLAM core failed on it: %s", scan.stamp, e.what());
        }
        continue;
      }
      if (!result.accepted) {
        if (ShouldWarn(result.reason)) {
          ROS_WARN("slam_graph_node: scan at %.3f refused: %s", scan.stamp, result.reason.c_str());
        }
        continue;
      }
      if (result.clock_stepped_back > 0.0) {
        ROS_WARN("slam_graph_node: the clock stepped back by %.1f s at scan %.3f; odometry went on, so mapping goes on "
                 "from this stamp", result.clock_stepped_back, scan.stamp);
      }
      SetMapToOdom(true);
      last_stamp_ = conv::ToRosTime(scan.stamp);
      if (result.keyframe) PublishGraph();
      if (result.loop_closures > 0) {
        ROS_INFO("slam_graph_node: %d loop closure(s) at node %ld, %zu in all", result.loop_closures,
                 static_cast<long>(slam_->graph().nodes().rbegin()->first), slam_->stats().loop_closures);
      }
    }
  }

  // Called with slam_mutex_ held: map -> odom from the SLAM core for the TF timer, which reads it
  // under tf_mutex_ only. `mapped`: a scan was mapped (TF starts with the first one).
  void SetMapToOdom(bool mapped) {
    const lm::geometry::Pose2 map_to_odom = slam_->MapToOdom();
    std::lock_guard<std::mutex> lock(tf_mutex_);
    map_to_odom_ = map_to_odom;
    have_map_to_odom_ = have_map_to_odom_ || mapped;
  }

  // Called with slam_mutex_ held: the graph's change on ~graph_updates, O(change) (plus, after
  // an optimization moved nodes, a comparison of every node with what was sent, nanoseconds a
  // node: pose_graph/graph_delta.h); the whole graph on ~graph, and ~path and
  // ~markers, O(graph) each, only while something subscribes to them (and ~graph at the end).
  void PublishGraph(bool is_final = false) {
    const ros::Time stamp = last_stamp_;
    // The final update is whole: a follower that missed updates need not fetch while ROS goes
    // down. An empty change is not sent (nor numbered), so nothing replaces the latched final.
    const lm::pose_graph::GraphDelta delta = delta_writer_.Next(slam_->graph(), is_final);
    if (!delta.empty()) updates_pub_.publish(conv::ToPoseGraphUpdateMsg(delta, map_frame_, stamp, is_final));
    if (is_final || graph_pub_.getNumSubscribers() > 0) {
      lifelong_mapping::PoseGraph graph = conv::ToPoseGraphMsg(slam_->graph(), map_frame_, stamp);
      graph.is_final = is_final;
      graph_pub_.publish(graph);
    }
    if (path_pub_.getNumSubscribers() == 0 && markers_pub_.getNumSubscribers() == 0) return;
    nav_msgs::Path path;
    path.header.frame_id = map_frame_;
    path.header.stamp = stamp;
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker nodes, odometry, loops;
    for (auto* m : {&nodes, &odometry, &loops}) {
      m->header = path.header;
      m->ns = m == &nodes ? "nodes" : (m == &odometry ? "sequential_edges" : "loop_closures");
      m->id = 0;
      m->action = visualization_msgs::Marker::ADD;
      m->pose.orientation.w = 1.0;
      m->color.a = 1.0;
    }
    nodes.type = visualization_msgs::Marker::POINTS;
    nodes.scale.x = nodes.scale.y = 0.08;
    nodes.color.b = 1.0;
    odometry.type = loops.type = visualization_msgs::Marker::LINE_LIST;
    odometry.scale.x = 0.02;
    odometry.color.g = 0.7;
    loops.scale.x = 0.02;
    loops.color.r = 1.0;
    for (const auto& [id, node] : slam_->graph().nodes()) {
      geometry_msgs::PoseStamped pose;
      pose.header = path.header;
      pose.pose = conv::ToPose(node.pose);
      path.poses.push_back(pose);
      nodes.points.push_back(pose.pose.position);
    }
    for (const auto& edge : slam_->graph().edges()) {
      auto& m = edge.type == lm::pose_graph::EdgeType::kLoopClosure ? loops : odometry;
      m.points.push_back(conv::ToPose(slam_->graph().node(edge.from).pose).position);
      m.points.push_back(conv::ToPose(slam_->graph().node(edge.to).pose).position);
    }
    markers.markers = {nodes, odometry, loops};
    path_pub_.publish(path);
    markers_pub_.publish(markers);
  }

  void PublishTf(const ros::WallTimerEvent&) {
    geometry_msgs::TransformStamped t;
    {
      std::lock_guard<std::mutex> lock(tf_mutex_);
      if (!have_map_to_odom_) return;
      t.transform = conv::ToTransform(map_to_odom_);
    }
    // Stamped ahead by the tolerance (as gmapping and slam_toolbox do); never twice the same stamp.
    // A clock that jumps back (a bag played again, a clock step) is followed, with a warning, so
    // that map -> odom does not go silent until the clock passes its old maximum.
    const ros::Time now = ros::Time::now();
    if ((last_tf_time_ - now).toSec() > 1.0) {  // (a Time before 0 would throw: compare durations)
      ROS_WARN("slam_graph_node: the clock jumped back by %.1f s; map -> odom follows it", (last_tf_time_ - now).toSec());
    } else if (now <= last_tf_time_) {
      return;
    }
    last_tf_time_ = now;
    t.header.stamp = now + ros::Duration(transform_tolerance_);
    t.header.frame_id = map_frame_;
    t.child_frame_id = odom_frame_;
    tf_broadcaster_.sendTransform(t);
  }

  using KeyframeScans = std::vector<std::pair<lm::geometry::Pose2, const lm::sensor::LaserScan*>>;

  // Called with slam_mutex_ held: the keyframes' current poses and their scans. The scans are
  // never changed or removed once a keyframe exists, so the pointers stay valid unlocked.
  KeyframeScans SnapshotKeyframes() const {
    KeyframeScans scans;
    scans.reserve(slam_->keyframes().size());
    for (const auto& [id, keyframe] : slam_->keyframes()) scans.emplace_back(slam_->graph().node(id).pose, &keyframe.scan);
    return scans;
  }

  // Ray casting every keyframe scan is O(keyframes · beams · range / resolution): done without the
  // lock so that the SLAM worker never waits for a render.
  lm::grid::OccupancyGrid RenderMap(const KeyframeScans& scans) const {
    return lm::grid::BuildGrid(scans, map_resolution_, ray_);
  }

  // A failed render (say, memory for the grid of a store spanning kilometres) must not end the
  // node: roscpp catches exceptions in service callbacks only, not in timers.
  void OnMapTimer(const ros::WallTimerEvent& event) {
    try {
      PublishMap(event);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(30.0, "slam_graph_node: ~map not published: %s", e.what());
    }
  }

  void PublishMap(const ros::WallTimerEvent&) {
    // Every keyframe cast again, O(K) each period (some 6 s at 8,000 keyframes): only for someone
    // listening (the map of the local maps is local_maps_node's /map). A subscriber that comes
    // later gets a render at the next period, the keyframes since counted as unrendered.
    if (map_pub_.getNumSubscribers() == 0) return;
    KeyframeScans scans;
    ros::Time stamp;
    {
      std::lock_guard<std::mutex> lock(slam_mutex_);
      if (slam_->keyframes().size() == rendered_keyframes_ && slam_->stats().optimizations == rendered_optimizations_) return;
      rendered_keyframes_ = slam_->keyframes().size();
      rendered_optimizations_ = slam_->stats().optimizations;
      scans = SnapshotKeyframes();
      stamp = last_stamp_;
    }
    const lm::grid::OccupancyGrid grid = RenderMap(scans);
    nav_msgs::OccupancyGrid msg;
    msg.header.frame_id = map_frame_;
    msg.header.stamp = stamp;
    msg.info.resolution = static_cast<float>(grid.resolution());
    msg.info.width = grid.width();
    msg.info.height = grid.height();
    msg.info.origin.position.x = grid.origin().x();
    msg.info.origin.position.y = grid.origin().y();
    msg.info.origin.orientation.w = 1.0;
    msg.data = grid.ToOccupancyData(ray_);
    map_pub_.publish(msg);
  }

  bool OnRelativeCovariance(lifelong_mapping::RelativeCovariance::Request& req,
                            lifelong_mapping::RelativeCovariance::Response& res) {
    std::unique_lock<std::mutex> lock(slam_mutex_);
    const auto& graph = slam_->graph();
    if (!graph.HasNode(req.from_id) || !graph.HasNode(req.to_id)) {
      res.success = false;
      res.message = "unknown node id: the graph has nodes " +
                    (graph.nodes().empty() ? std::string("(none)")
                                           : std::to_string(graph.nodes().begin()->first) + ".." +
                                                 std::to_string(graph.nodes().rbegin()->first));
      return true;
    }
    Eigen::Matrix3d covariance;
    lm::geometry::Pose2 relative = lm::geometry::Between(graph.node(req.from_id).pose, graph.node(req.to_id).pose);
    if (req.exact) {
      // The exact marginal factors the whole component (sparse QR: 0.6 s for 20,000 nodes):
      // refused beyond a size (read at each call), and factored on a copy of the graph without
      // the lock, so that the SLAM worker maps on meanwhile (when it factored densely under the
      // lock, scans queued up and were dropped: 864 keyframes of Intel's first 900 s at 8x became 377).
      int exact_max_nodes = 0;
      try {  // changed at run time to something else than an integer ≥ 1: said, not thrown out of the callback
        exact_max_nodes = conv::NodeParameters(private_nh_).Get("exact_covariance_max_nodes", 20000);
      } catch (const std::exception& e) {
        res.success = false;
        res.message = e.what();
        return true;
      }
      if (exact_max_nodes < 1) {
        res.success = false;
        res.message = "~exact_covariance_max_nodes must be at least 1";
        return true;
      }
      const size_t component = graph.ComponentSize(graph.NumberOf(req.from_id));
      if (static_cast<long>(component) > exact_max_nodes) {
        res.success = false;
        res.message = "exact: the component holds " + std::to_string(component) +
                      " nodes, more than ~exact_covariance_max_nodes (" + std::to_string(exact_max_nodes) +
                      "); ask for the path covariance (exact: false)";
        return true;
      }
      const lm::pose_graph::PoseGraph copy = graph;
      lock.unlock();
      const auto exact = lm::pose_graph::ExactRelativeCovariance(copy, req.from_id, req.to_id);
      if (!exact) {
        res.success = false;
        res.message = "the exact marginal could not be computed: the nodes are not connected, or no fixed node "
                      "holds the gauge of their component, which is then factored densely, and it holds more than " +
                      std::to_string(lm::pose_graph::kMaxDenseCovarianceNodes) + " nodes";
        return true;
      }
      covariance = *exact;
    } else {
      const auto path = lm::pose_graph::PathCovariance(graph, req.from_id, req.to_id);
      if (!path) {
        res.success = false;
        res.message = "no path between the nodes";
        return true;
      }
      covariance = path->relative.covariance;
      res.path.assign(path->path.begin(), path->path.end());
    }
    res.success = true;
    res.relative_pose = conv::ToPose2D(relative);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) res.covariance[3 * r + c] = covariance(r, c);
    res.trace = covariance.trace();
    return true;
  }

  // The whole graph for a follower that found a gap in ~graph_updates: the change since the last
  // update is published first, so that the graph answered is exactly that update's revision.
  bool OnGetGraph(lifelong_mapping::GetPoseGraph::Request&, lifelong_mapping::GetPoseGraph::Response& res) {
    std::lock_guard<std::mutex> lock(slam_mutex_);
    PublishGraph();
    res.graph = conv::ToPoseGraphMsg(slam_->graph(), map_frame_, last_stamp_);
    res.origin = delta_writer_.origin();
    res.revision = delta_writer_.revision();
    return true;
  }

  bool OnOptimize(lifelong_mapping::OptimizeGraph::Request&, lifelong_mapping::OptimizeGraph::Response& res) {
    std::lock_guard<std::mutex> lock(slam_mutex_);
    if (finishing_) {
      res.success = false;
      res.message = "shutting down: the final graph is (being) published";
      return true;
    }
    const ros::WallTime start = ros::WallTime::now();
    try {
      slam_->Optimize();
    } catch (const std::exception& e) {
      res.success = false;
      res.message = std::string("the optimization failed: ") + e.what();
      return true;
    }
    SetMapToOdom(false);
    PublishGraph();
    res.graph = conv::ToPoseGraphMsg(slam_->graph(), map_frame_, last_stamp_);
    res.seconds = (ros::WallTime::now() - start).toSec();
    res.success = true;
    res.message = "optimized " + std::to_string(slam_->graph().nodes().size()) + " nodes, " +
                  std::to_string(slam_->graph().NumLoopClosures()) + " loop closures";
    return true;
  }

  bool OnSaveMap(lifelong_mapping::SaveMap::Request& req, lifelong_mapping::SaveMap::Response& res) {
    try {
      if (req.directory.empty()) throw std::runtime_error("directory is empty");
      const std::string dir = conv::AbsoluteNodePath(req.directory, "slam_graph_node: ~save_map's directory");
      std::filesystem::create_directories(dir);
      KeyframeScans scans;
      size_t loops = 0;
      {
        std::lock_guard<std::mutex> lock(slam_mutex_);
        if (slam_->keyframes().empty()) throw std::runtime_error("no scan has been mapped yet");
        lm::io::WriteG2o(dir + "/graph.g2o", slam_->graph());
        lm::evaluation::Trajectory trajectory;
        for (const auto& [stamp, pose] : slam_->Trajectory()) trajectory.push_back({stamp, pose});
        lm::evaluation::WriteTrajectory(dir + "/trajectory.txt", trajectory);
        scans = SnapshotKeyframes();
        loops = slam_->graph().NumLoopClosures();
      }
      res.files = {dir + "/graph.g2o", dir + "/trajectory.txt"};
      for (const auto& f : lm::grid::WriteMapFiles(dir + "/map", RenderMap(scans), ray_)) res.files.push_back(f);
      res.success = true;
      res.message = "saved " + std::to_string(scans.size()) + " keyframes, " + std::to_string(loops) + " loop closures";
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  ros::NodeHandle nh_, private_nh_;
  ros::CallbackQueue scan_queue_, tf_queue_;  // before the subscriber and timer registered with them
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Publisher updates_pub_, graph_pub_, path_pub_, markers_pub_, map_pub_;
  ros::Subscriber scan_sub_;
  ros::ServiceServer covariance_srv_, save_srv_, optimize_srv_, get_graph_srv_;
  // Numbers ~graph_updates; its origin tells this run's from a restarted node's (under slam_mutex_).
  lm::pose_graph::GraphDeltaWriter delta_writer_{static_cast<uint64_t>(ros::WallTime::now().toNSec())};
  ros::WallTimer tf_timer_, map_timer_, watch_timer_;
  static constexpr double kWatchPeriod = 10.0;  // s (wall time), OnWatch
  std::atomic<bool> got_scan_{false};           // a scan arrived (OnScan, on the scan thread)
  std::atomic<bool> finishing_{false};          // Finish() has begun
  std::string map_frame_, odom_frame_, base_frame_;
  double map_resolution_ = 0.05, map_publish_period_ = 5.0, tf_publish_period_ = 0.05, transform_tolerance_ = 0.1;
  double tf_wait_ = 0.2;
  int queue_size_ = 1000, session_ = 0;
  double drain_seconds_ = 5.0;
  lm::grid::RayCastOptions ray_;
  std::unique_ptr<conv::ScanInput> scan_input_;

  std::mutex warn_mutex_;
  std::map<std::string, ros::WallTime> last_warned_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<lm::sensor::LaserScan> queue_;
  bool stop_ = false;
  ros::WallTime drain_until_;  // with stop_: the worker maps queued scans until then
  std::thread worker_;

  std::mutex slam_mutex_;
  std::unique_ptr<lm::slam::LaserSlam> slam_;
  ros::Time last_stamp_;
  std::mutex tf_mutex_;  // map_to_odom_ and have_map_to_odom_, written under slam_mutex_ too
  lm::geometry::Pose2 map_to_odom_;
  bool have_map_to_odom_ = false;
  ros::Time last_tf_time_;  // the TF timer's own
  std::unique_ptr<ros::AsyncSpinner> scan_spinner_, tf_spinner_;  // stopped first (destructor)
  size_t rendered_keyframes_ = 0, rendered_optimizations_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  lm::ros_conversions::UseHugePageMalloc(argv);  // re-executes once (lifelong_mapping_ros/huge_page_malloc.h)
  ros::init(argc, argv, "slam_graph_node", ros::init_options::NoSigintHandler);
  lm::ros_conversions::InstallShutdownRequest();
  // Held for the whole of main: when a constructor throws, its own handles go, and with the last
  // one roscpp shuts down and ROS_FATAL below would print nothing (ros/ros_comm#688).
  ros::NodeHandle keep_ros_up;
  try {
    SlamGraphNode node;
    ros::AsyncSpinner spinner(2);
    spinner.start();
    if (lm::ros_conversions::WaitForShutdownRequest()) node.Finish();
    ros::shutdown();
  } catch (const std::exception& e) {
    ROS_FATAL("slam_graph_node: %s", e.what());
    return 1;
  }
  return 0;
}
