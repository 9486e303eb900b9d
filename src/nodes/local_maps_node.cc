// local_maps_node: the ROS adapter of local_maps::AdaptiveLocalMaps (seed 000 Sec. III-B). Scans
// arrive on /scan and wait in a short buffer; when the SLAM graph (followed through slam_graph_node's
// ~graph_updates, ros_conversions::GraphFollower) gains a node, the scan the node was made from (same stamp) is integrated into the nearby local map of
// that node — or a new one anchored to it — so every cell is tied to an optimized graph pose.
// The node renders the global grid incrementally (IncrementalRenderer) and publishes it on /map
// (latched, at most every ~publish_period) with ~local_map_bounds, and serves ~get_local_maps,
// ~remove_local_maps, ~render and ~save_map. With ~store it continues a stored map: it loads the
// local maps, keyframe scans and session log at start and saves the whole store (with the graph
// slam_graph_node holds) on ~save_store (after asking it to optimize), every ~autosave_period
// while it maps (the graph as last received), and on shutdown (SIGINT: after its final graph arrived,
// final_graph_wait passed, or a SIGTERM came, as roslaunch sends one 15 s after its SIGINT).
// Parameters: config/local_maps.yaml.
//
// Only the keyframe scans are integrated: their pose is exactly the graph node's, so a loop
// closure that moves the node moves the scan's cells with it; in-between scans would be anchored
// by odometry alone.
#include <lifelong_mapping/GetLocalMaps.h>
#include <lifelong_mapping/OptimizeGraph.h>
#include <lifelong_mapping/RemoveLocalMaps.h>
#include <lifelong_mapping/RenderLocalMaps.h>
#include <lifelong_mapping/SaveMap.h>
#include <lifelong_mapping/SaveStore.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <set>

#include "lifelong_mapping/grid/occupancy_grid.h"
#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/local_maps/incremental_renderer.h"
#include "lifelong_mapping/local_maps/local_maps_options.h"
#include "lifelong_mapping/pose_graph/relative_covariance.h"
#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "lifelong_mapping/sensor/node_scan_pairing.h"
#include "lifelong_mapping/store/map_store.h"
#include "lifelong_mapping/store/snapshot_reduction.h"
#include "lifelong_mapping_ros/conversions.h"
#include "lifelong_mapping_ros/graph_follower.h"
#include "lifelong_mapping_ros/huge_page_malloc.h"
#include "lifelong_mapping_ros/node_parameters.h"
#include "lifelong_mapping_ros/node_paths.h"
#include "lifelong_mapping_ros/scan_input.h"
#include "lifelong_mapping_ros/shutdown_request.h"

namespace lm = lifelong_mapping;
namespace conv = lifelong_mapping::ros_conversions;
using lm::local_maps::LocalMapId;

namespace {

// A stamp matches a graph node's when they differ by less than this (the graph message carries
// the stamp as ROS time, the core as double seconds).
constexpr double kStampMatch = 1e-4;

// The core's parameters from the private namespace (names of local_maps::OptionNames()).
lm::local_maps::AdaptiveLocalMapsOptions ReadOptions(conv::NodeParameters* params) {
  lm::local_maps::AdaptiveLocalMapsOptions options;
  params->ReadOptions(lm::local_maps::OptionNames(),
                      [&](const std::string& name, double value) { lm::local_maps::SetOption(name, value, &options); });
  const std::string invalid = lm::local_maps::ValidateOptions(options);
  if (!invalid.empty()) throw std::invalid_argument("local_maps_node: " + invalid);
  return options;
}

// The ids of a request, checked: not empty, no repeats, all known. Returns "" or the problem.
template <typename Maps>
std::string CheckIds(const std::vector<int64_t>& ids, const Maps& maps, bool empty_allowed) {
  if (ids.empty() && !empty_allowed) return "ids is empty: name the local maps (ids from ~get_local_maps)";
  std::set<int64_t> seen;
  std::vector<int64_t> unknown;
  for (int64_t id : ids) {
    if (!seen.insert(id).second) return "id " + std::to_string(id) + " is given twice";
    if (maps.count(id) == 0) unknown.push_back(id);
  }
  if (unknown.empty()) return "";
  std::string message = "unknown local map id(s):";
  for (int64_t id : unknown) message += " " + std::to_string(id);
  message += maps.empty() ? " (there are no local maps)"
                          : " (ids are " + std::to_string(maps.begin()->first) + ".." +
                                std::to_string(maps.rbegin()->first) + ", " + std::to_string(maps.size()) + " maps)";
  return message + "; nothing changed";
}

class LocalMapsNode {
 public:
  LocalMapsNode() : private_nh_("~"), tf_listener_(tf_buffer_) {
    conv::NodeParameters params(private_nh_);
    lm::local_maps::AdaptiveLocalMapsOptions map_options = ReadOptions(&params);
    // The newest-evidence render needs the cells' sessions, which the maps then record and store.
    map_options.map.cell_sessions = params.Get("newest_evidence", false);
    combination_ = lm::local_maps::CombinationOf(map_options.map.cell_sessions);
    maps_ = std::make_unique<lm::local_maps::AdaptiveLocalMaps>(map_options);
    map_frame_ = params.Get<std::string>("map_frame", "map");
    base_frame_ = params.Get<std::string>("base_frame", "base_link");
    render_resolution_ = params.GetResolution("render_resolution", 0.05);
    publish_period_ = params.GetSeconds("publish_period", 1.0, conv::kMaxPeriodSeconds);
    scan_buffer_ = params.Get("scan_buffer", 2000);
    // A scan this far before the newest buffered is a log's own step back (sensor::ScanBuffer),
    // which slam_graph_node's max_time_jitter accepts too; further back, a restart of the data.
    max_time_jitter_ = params.Get("max_time_jitter", 1.0);
    session_ = params.Get("session", -1);
    store_ = conv::AbsoluteNodePath(params.Get<std::string>("store", ""), "local_maps_node: store");
    save_on_shutdown_ = params.Get("save_on_shutdown", true);
    autosave_period_ = params.GetSeconds("autosave_period", 300.0, conv::kMaxPeriodSeconds);
    params.Get("store_place_radius", &reduction_.place_radius);
    params.Get("store_place_heading", &reduction_.place_heading);
    if (const std::string invalid = lm::pose_graph::ValidateGraphReductionOptions(reduction_); !invalid.empty()) {
      throw std::invalid_argument("local_maps_node: bad store_place_* parameters: " + invalid);
    }
    prune_at_end_ = params.Get("prune_at_end", false);
    prune_epsilon_pct_ = params.Get("prune_epsilon_q_pct", 0.0);
    params.Get("prune_gain", &prune_.gain);
    params.Get("prune_penalty", &prune_.penalty);
    params.Get("prune_lambda", &prune_.lambda);
    params.Get("prune_sort_by_cost", &prune_.sort_by_cost);
    prune_unreachable_ = params.Get("prune_unreachable_uncertainty", 100.0);
    prune_.resolution = render_resolution_;
    prune_.combination = combination_;
    std::string bad_prune = lm::pruning::ValidatePruningOptions(prune_);
    if (bad_prune.empty()) bad_prune = lm::pruning::ValidateUnreachableUncertainty(prune_unreachable_);
    if (bad_prune.empty() && !(prune_epsilon_pct_ >= 0.0 && prune_epsilon_pct_ <= 100.0)) bad_prune = "prune_epsilon_q_pct must lie in [0, 100]";
    if (!bad_prune.empty()) throw std::invalid_argument("local_maps_node: bad prune_* parameters: " + bad_prune);
    uncertainty_color_max_ = params.Get("uncertainty_color_max", 0.5);
    const double tf_wait = params.GetSeconds("tf_wait", 0.2, conv::kMaxTfWaitSeconds);
    const std::string graph_node = params.Get<std::string>("graph_node", "slam_graph_node");
    params.Renamed("graph_topic", "set graph_node to the SLAM node's name, e.g. slam_graph_node; the graph comes on its ~graph_updates");
    optimize_service_ = params.Get<std::string>("optimize_service", "slam_graph_node/optimize");
    final_graph_wait_ = params.GetSeconds("final_graph_wait", 10.0, conv::kMaxPeriodSeconds);
    params.RejectUnknown();
    if (!(publish_period_ > 0.0) || scan_buffer_ < 1 || !(uncertainty_color_max_ > 0.0)) {
      throw std::invalid_argument("local_maps_node: publish_period, scan_buffer and uncertainty_color_max must be positive");
    }
    if (!(max_time_jitter_ >= 0.0)) throw std::invalid_argument("local_maps_node: max_time_jitter must be >= 0");
    pairing_ = std::make_unique<lm::sensor::NodeScanPairing>(static_cast<size_t>(scan_buffer_), max_time_jitter_, kStampMatch);
    renderer_ = std::make_unique<lm::local_maps::IncrementalRenderer>(render_resolution_, 5.0, combination_);
    // A mission on a stored map: its local maps, and the keyframe scans and session log to save
    // back with this mission's. A foreign or damaged store stops the node (never overwritten).
    lm::store::MapSnapshot prior;
    if (!store_.empty() && save_on_shutdown_) lm::store::RequireWritable(store_);  // now, not when the mission is over
    if (!store_.empty() && lm::store::StoreExists(store_)) prior = lm::store::LoadStore(store_, maps_->options().map);
    if (!store_.empty()) saved_generations_[CanonicalPath(store_)] = prior.generation;
    if (session_ < 0) session_ = lm::store::NextSession(prior);
    lm::store::RequireNewSession(prior, session_, store_);
    for (auto& map : prior.local_maps) maps_->Insert(std::move(map));
    keyframe_scans_ = std::move(prior.scans);
    sessions_ = std::move(prior.sessions);
    prior_graph_ = std::move(prior.graph);
    for (const auto& [id, node] : prior_graph_.nodes()) seen_.insert(id);
    if (!store_.empty()) {
      ROS_INFO("local_maps_node: store %s: %zu local maps, %zu keyframes of %zu session(s); this is session %d",
               store_.c_str(), maps_->maps().size(), keyframe_scans_.size(), sessions_.size(), session_);
    }
    dirty_ = !maps_->maps().empty();
    scan_input_ = std::make_unique<conv::ScanInput>(tf_buffer_, base_frame_, tf_wait);

    map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
    bounds_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("local_map_bounds", 1, true);
    // As many as the buffer holds: the node is single-threaded, and a long service call (~save_store
    // waits for slam_graph_node's ~optimize, then writes the store) must not drop keyframe scans.
    scan_sub_ = nh_.subscribe("scan", static_cast<uint32_t>(scan_buffer_), &LocalMapsNode::OnScan, this);
    follower_ = std::make_unique<conv::GraphFollower>(
        nh_, graph_node, [this](bool is_final) { OnGraph(is_final); }, [this] { OnSlamRestart(); });
    get_srv_ = private_nh_.advertiseService("get_local_maps", &LocalMapsNode::OnGet, this);
    remove_srv_ = private_nh_.advertiseService("remove_local_maps", &LocalMapsNode::OnRemove, this);
    render_srv_ = private_nh_.advertiseService("render", &LocalMapsNode::OnRender, this);
    save_srv_ = private_nh_.advertiseService("save_map", &LocalMapsNode::OnSaveMap, this);
    save_store_srv_ = private_nh_.advertiseService("save_store", &LocalMapsNode::OnSaveStore, this);
    timer_ = nh_.createWallTimer(ros::WallDuration(publish_period_), &LocalMapsNode::OnTimer, this);
    watch_timer_ = nh_.createWallTimer(ros::WallDuration(kWatchPeriod), &LocalMapsNode::OnWatch, this);
    if (!store_.empty() && save_on_shutdown_ && autosave_period_ > 0.0) {
      autosave_timer_ = nh_.createWallTimer(ros::WallDuration(autosave_period_), &LocalMapsNode::OnAutosave, this);
    }
    const auto& o = maps_->options();
    ROS_INFO("local_maps_node: sigma_min %.3f, local maps %.1f m at %.3f m, graph from %s", o.sigma_min, o.map.size,
             o.map.resolution, follower_->updates_topic().c_str());
  }

 private:
  // Every kWatchPeriod s of wall time until scans and the SLAM node's graph updates are there:
  // says which is missing, where the node would otherwise wait in silence (another scan topic, a
  // graph_node misspelt or not started).
  void OnWatch(const ros::WallTimerEvent&) {
    if (!got_scan_) {
      ROS_WARN("local_maps_node: no scan on %s yet (%u publisher(s)); is the laser on another topic (scan_topic:=...)?",
               scan_sub_.getTopic().c_str(), scan_sub_.getNumPublishers());
    }
    // From the second check on: a SLAM node started beside this one may take more than one period
    // to advertise on a busy machine. (With a publisher, the graph comes with its first keyframe.)
    if (++watch_checks_ >= 2 && !follower_->HasPublisher()) {
      ROS_WARN("local_maps_node: nothing publishes %s; is graph_node the SLAM node's name, and is it running?",
               follower_->updates_topic().c_str());
    }
    if (got_scan_ && (follower_->has_graph() || follower_->HasPublisher())) watch_timer_.stop();
  }

  void OnScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
    got_scan_ = true;
    lm::sensor::LaserScan scan;
    std::string why;
    if (!scan_input_->Convert(*msg, nullptr, &scan, &why)) {
      ROS_WARN_THROTTLE(2.0, "local_maps_node: skipping scan at %.3f from frame '%s': %s", msg->header.stamp.toSec(),
                        msg->header.frame_id.c_str(), why.c_str());
      return;
    }
    const double stamp = scan.stamp;
    const lm::sensor::NodeScanPairing::ScanAdded added = pairing_->AddScan(std::move(scan));
    if (added.restarted) {
      ROS_WARN("local_maps_node: scan at %.3f is more than %.1f s before the newest buffered: the data restarted (a bag played "
               "again, a clock step); the scans buffered are dropped, and %zu graph node(s) waiting for them not mapped",
               stamp, max_time_jitter_, added.nodes_dropped);
    }
    try {
      IntegratePending();
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5.0, "local_maps_node: integrating a scan failed: %s", e.what());
    }
  }

  // The graph the SLAM node holds, once one arrived; the stored graph before that.
  const lm::pose_graph::PoseGraph& Graph() const { return follower_ && follower_->has_graph() ? follower_->graph() : prior_graph_; }

  // The graph changed (a keyframe, an optimization): this session's new nodes wait for their scans.
  void OnGraph(bool is_final) {
    if (is_final) final_graph_ = true;
    if (!frame_warned_ && !follower_->frame_id().empty() && follower_->frame_id() != map_frame_) {
      frame_warned_ = true;
      ROS_ERROR("local_maps_node: the SLAM node's graph is in frame '%s' but map_frame is '%s': /map would be drawn "
                "in the wrong frame; give both nodes the same map_frame (map_frame:= on the launch files)",
                follower_->frame_id().c_str(), map_frame_.c_str());
    }
    if (other_map_ || !SameMapAsTheSlamNode()) return;
    // Newer than any node seen: a walk back from the newest, O(new nodes) (ids grow with time).
    std::vector<std::pair<lm::pose_graph::NodeId, double>> added;
    const auto& nodes = Graph().nodes();
    for (auto it = nodes.rbegin(); it != nodes.rend() && (seen_.empty() || it->first > *seen_.rbegin()); ++it) {
      if (it->second.session == session_) {
        added.emplace_back(it->first, it->second.stamp);
      } else if (!prior_graph_.HasNode(it->first)) {
        StopForOtherMap("slam_graph_node maps session " + std::to_string(it->second.session) + " (node " +
                        std::to_string(it->first) + "), this node session " + std::to_string(session_));
        return;
      }
    }
    for (auto it = added.rbegin(); it != added.rend(); ++it) {
      seen_.insert(it->first);
      pairing_->AddNode(it->first, it->second);
    }
    try {
      IntegratePending();
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5.0, "local_maps_node: integrating a scan failed: %s", e.what());
    }
    MarkDirty();
  }

  // Whether the SLAM node's graph holds the map this node loaded: every node of the store's graph,
  // with its session and stamp (poses may have moved). Checked once, on the first graph: O(stored
  // nodes). When not — the SLAM node was given another store or none, or it loaded the store as it
  // was before this node's autosave of a mission that crashed — going on would anchor this
  // session's maps to nodes that mean other places, and save them so: the node stops, saving nothing.
  bool SameMapAsTheSlamNode() {
    if (graph_checked_) return true;
    graph_checked_ = true;
    for (const auto& [id, stored] : prior_graph_.nodes()) {
      if (!Graph().HasNode(id) || Graph().node(id).session != stored.session ||
          std::abs(Graph().node(id).stamp - stored.stamp) > kStampMatch) {
        StopForOtherMap("node " + std::to_string(id) + " of the store (session " + std::to_string(stored.session) + ") is " +
                        (Graph().HasNode(id) ? "another node" : "missing") + " in slam_graph_node's graph");
        return false;
      }
    }
    return true;
  }

  void StopForOtherMap(const std::string& what) {
    other_map_ = true;
    ROS_ERROR("local_maps_node: slam_graph_node holds another map than the one this node loaded%s: %s. Give both nodes "
              "the same store and start them together; local_maps_node stops without saving and exits with status 1",
              store_.empty() ? " (none)" : (" from " + store_).c_str(), what.c_str());
  }

  // The SLAM node restarted: its new run's node ids start again and name other nodes, so this
  // session cannot go on (its local maps are anchored to the old run's nodes). The main loop ends;
  // the store is saved from the old run's last graph, which the follower keeps, and the node exits 1.
  void OnSlamRestart() {
    slam_restarted_ = true;
    ROS_ERROR("local_maps_node: %s restarted (a new run of the SLAM node, whose node ids start again and name other "
              "nodes); this session's local maps are anchored to the old run's nodes, so local_maps_node stops%s and "
              "exits with status 1: restart it together with slam_graph_node (the whole launch)",
              follower_->updates_topic().c_str(),
              store_.empty() || !save_on_shutdown_ ? "" : ", saves the store from the old run's last graph (not optimized again)");
  }

  // Integrates the scan of every waiting node whose scan is buffered (sensor::NodeScanPairing);
  // warns of the nodes whose scan can no longer come.
  void IntegratePending() {
    lm::sensor::NodeScanPairing::Ready ready = pairing_->TakeReady();
    for (const auto& [id, stamp] : ready.lost) {
      ROS_WARN_THROTTLE(2.0, "local_maps_node: the scan of graph node %ld (stamp %.3f) is not buffered; node not mapped",
                        static_cast<long>(id), stamp);
    }
    for (auto& [id, scan] : ready.paired) {
      if (!Graph().HasNode(id)) continue;
      const double stamp = Graph().node(id).stamp;
      lm::local_maps::IntegrationResult result;
      try {  // one node's failure, not the others' taken with it
        result = maps_->Integrate(Graph(), id, lm::geometry::Pose2(), scan, stamp, session_);
      } catch (const std::exception& e) {
        ROS_ERROR_THROTTLE(5.0, "local_maps_node: integrating the scan of graph node %ld failed: %s", static_cast<long>(id), e.what());
        continue;
      }
      keyframe_scans_[id] = std::move(scan);
      if (first_stamp_ < 0.0) first_stamp_ = stamp;
      last_stamp_ = stamp;
      ++integrated_;
      if (result.created) ROS_DEBUG("local_maps_node: local map %ld anchored to node %ld", static_cast<long>(result.map), static_cast<long>(id));
      MarkDirty();
    }
  }

  // tr(Σ) from the newest node to every anchor (seed 000 Eq. 7); -1 where there is no path.
  std::map<lm::pose_graph::NodeId, double> AnchorUncertainty() const {
    std::map<lm::pose_graph::NodeId, double> traces;
    if (Graph().nodes().empty()) return traces;
    for (const auto& [id, u] : lm::pose_graph::PathCovariances(Graph(), Graph().nodes().rbegin()->first)) traces[id] = u.trace;
    return traces;
  }

  void OnTimer(const ros::WallTimerEvent&) {
    if (!dirty_) return;
    try {
      Publish();
    } catch (const std::exception& e) {  // never let a callback end the node (and skip the store)
      ROS_ERROR_THROTTLE(5.0, "local_maps_node: publishing /map failed: %s", e.what());
    }
  }

  // The maps this run cast into whose scans the loop closures moved, cast again at the current
  // poses, a loaded map on its cells as loaded (AdaptiveLocalMaps::RebuildMoved; rebuild_min_shift).
  void RebuildMovedMaps() {
    const auto rebuilt = maps_->RebuildMoved(Graph(), [this](lm::pose_graph::NodeId id) -> const lm::sensor::LaserScan* {
      auto it = keyframe_scans_.find(id);
      return it == keyframe_scans_.end() ? nullptr : &it->second;
    });
    if (rebuilt.empty()) return;
    MarkDirty();
    ROS_DEBUG("local_maps_node: %zu local maps cast again at corrected poses", rebuilt.size());
  }

  // Re-renders and publishes /map (and the bounds); dirty_ stays set if it throws, so the timer tries again.
  void Publish() {
    RebuildMovedMaps();
    const auto stats = renderer_->Update(maps_->Placed(Graph()));
    const ros::Time stamp = Graph().nodes().empty() ? ros::Time::now() : conv::ToRosTime(Graph().nodes().rbegin()->second.stamp);
    map_pub_.publish(conv::ToOccupancyGridMsg(renderer_->grid(), map_frame_, stamp));
    ROS_DEBUG("local_maps_node: /map from %zu local maps (%zu re-rasterized%s)", maps_->maps().size(), stats.rasterized,
              stats.full ? ", full" : "");
    dirty_ = false;
    if (bounds_pub_.getNumSubscribers() > 0) PublishBounds(stamp);  // a graph search over every session
  }

  void PublishBounds(const ros::Time& stamp) {
    visualization_msgs::MarkerArray markers;
    visualization_msgs::Marker clear;
    clear.action = visualization_msgs::Marker::DELETEALL;
    markers.markers.push_back(clear);
    const auto traces = AnchorUncertainty();
    for (const auto& placed : maps_->Placed(Graph())) {
      const lm::local_maps::LocalMap& map = *placed.map;
      visualization_msgs::Marker m;
      m.header.frame_id = map_frame_;
      m.header.stamp = stamp;
      m.ns = "local_maps";
      m.id = static_cast<int>(map.id());
      m.type = visualization_msgs::Marker::LINE_STRIP;
      m.action = visualization_msgs::Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.scale.x = 0.04;
      const double w = map.width() * map.resolution(), h = map.height() * map.resolution();
      for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0), Eigen::Vector2d(w, h),
                                            Eigen::Vector2d(0, h), Eigen::Vector2d(0, 0)}) {
        const Eigen::Vector2d p = lm::local_maps::GridPose(placed) * (map.origin() + corner);
        geometry_msgs::Point point;
        point.x = p.x();
        point.y = p.y();
        m.points.push_back(point);
      }
      // Green (certain relative to the robot) to red (at uncertainty_color_max and above); grey: no path.
      auto it = traces.find(map.anchor());
      m.color.a = 0.8f;
      if (it == traces.end()) {
        m.color.r = m.color.g = m.color.b = 0.5f;
      } else {
        const double t = std::min(1.0, it->second / uncertainty_color_max_);
        m.color.r = static_cast<float>(t);
        m.color.g = static_cast<float>(1.0 - t);
      }
      markers.markers.push_back(m);
    }
    bounds_pub_.publish(markers);
  }

  bool OnGet(lifelong_mapping::GetLocalMaps::Request& req, lifelong_mapping::GetLocalMaps::Response& res) {
    res.message = CheckIds(req.ids, maps_->maps(), true);
    res.success = res.message.empty();
    if (!res.success) return true;
    // The cells as /map will show them: maps whose scans the latest graph moved are cast again
    // first (else pruning would judge cells the next render no longer has).
    if (req.with_cells) RebuildMovedMaps();
    std::vector<int64_t> ids = req.ids;
    if (ids.empty()) {
      for (const auto& [id, map] : maps_->maps()) ids.push_back(id);
    }
    const auto traces = AnchorUncertainty();
    for (int64_t id : ids) {
      const auto& map = maps_->maps().at(id);
      const bool placed = Graph().HasNode(map.anchor());
      const auto trace = traces.find(map.anchor());
      res.local_maps.push_back(conv::ToLocalMapMsg(map, placed ? Graph().node(map.anchor()).pose : lm::geometry::Pose2(),
                                                   trace == traces.end() ? -1.0 : trace->second, req.with_cells));
      res.local_maps.back().anchor_in_graph = placed;
    }
    res.message = std::to_string(ids.size()) + " local map(s)";
    return true;
  }

  bool OnRemove(lifelong_mapping::RemoveLocalMaps::Request& req, lifelong_mapping::RemoveLocalMaps::Response& res) {
    res.message = CheckIds(req.ids, maps_->maps(), false);
    if (res.message.empty() && !req.versions.empty()) {
      if (req.versions.size() != req.ids.size()) {
        res.message = "versions must be empty or give one version per id; nothing changed";
      } else {
        for (size_t i = 0; i < req.ids.size() && res.message.empty(); ++i) {
          const uint64_t now = maps_->maps().at(req.ids[i]).version();
          if (now != req.versions[i]) {
            res.message = "local map " + std::to_string(req.ids[i]) + " changed since (version " +
                          std::to_string(req.versions[i]) + ", now " + std::to_string(now) + "); nothing changed";
          }
        }
      }
    }
    res.success = res.message.empty();
    if (res.success) {
      for (int64_t id : req.ids) {
        maps_->Remove(id);
        res.removed.push_back(id);
      }
      res.message = "removed " + std::to_string(req.ids.size()) + " local map(s)";
      ROS_INFO("local_maps_node: %s, %zu left", res.message.c_str(), maps_->maps().size());
      MarkDirty();
      try {
        Publish();
      } catch (const std::exception& e) {  // the maps are removed either way; the timer renders /map again
        ROS_ERROR("local_maps_node: publishing /map after the removal failed: %s", e.what());
      }
    }
    res.remaining = static_cast<uint32_t>(maps_->maps().size());
    return true;
  }

  bool OnRender(lifelong_mapping::RenderLocalMaps::Request& req, lifelong_mapping::RenderLocalMaps::Response& res) {
    res.message = CheckIds(req.ids, maps_->maps(), false);
    res.success = res.message.empty();
    if (!res.success) return true;
    std::vector<lm::local_maps::PlacedLocalMap> subset;
    for (int64_t id : req.ids) {
      const auto& map = maps_->maps().at(id);
      if (!Graph().HasNode(map.anchor())) {
        res.success = false;
        res.message = "local map " + std::to_string(id) + ": its anchor node " + std::to_string(map.anchor()) +
                      " is not in the graph";
        return true;
      }
      subset.push_back({&map, Graph().node(map.anchor()).pose});
    }
    const auto grid = lm::local_maps::Render(subset, render_resolution_, combination_);
    res.grid = conv::ToOccupancyGridMsg(grid, map_frame_, ros::Time::now());
    res.occupied_cells = static_cast<uint32_t>(grid.CountCells(lm::grid::CellState::kOccupied));
    res.free_cells = static_cast<uint32_t>(grid.CountCells(lm::grid::CellState::kFree));
    res.message = "rendered " + std::to_string(subset.size()) + " local map(s)";
    return true;
  }

  bool OnSaveMap(lifelong_mapping::SaveMap::Request& req, lifelong_mapping::SaveMap::Response& res) {
    try {
      if (req.directory.empty()) throw std::runtime_error("directory is empty");
      if (maps_->maps().empty()) throw std::runtime_error("there are no local maps yet");
      const std::string dir = conv::AbsoluteNodePath(req.directory, "local_maps_node: ~save_map's directory");
      std::filesystem::create_directories(dir);
      const auto grid = lm::local_maps::Render(maps_->Placed(Graph()), render_resolution_, combination_);
      res.files = lm::grid::WriteMapFiles(dir + "/local_maps", grid.ToImage(), grid.origin, grid.resolution);
      res.success = true;
      res.message = "rendered " + std::to_string(maps_->maps().size()) + " local maps from " +
                    std::to_string(integrated_) + " keyframe scans (" + std::to_string(pairing_->lost()) + " not buffered): " +
                    std::to_string(grid.CountCells(lm::grid::CellState::kOccupied)) + " occupied, " +
                    std::to_string(grid.CountCells(lm::grid::CellState::kFree)) + " free cells";
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  // The whole map in one transaction (store::SaveStore): the graph as slam_graph_node last
  // published it, reduced to one node per place (store_place_*) with the keyframe scans of the
  // nodes it keeps, the local maps and the session log with this session.
  std::string SaveStore(const std::string& path) {
    if (path.empty()) throw std::runtime_error("no store: give a path or set ~store");
    if (other_map_) throw std::runtime_error("slam_graph_node holds another map than this node's; nothing is saved");
    if (Graph().nodes().empty()) throw std::runtime_error("no graph received yet; nothing to save");
    RebuildMovedMaps();
    lm::store::MapSnapshot snapshot;
    snapshot.graph = Graph();
    for (const auto& [id, scan] : keyframe_scans_) {
      if (Graph().HasNode(id)) snapshot.scans.emplace(id, scan);
    }
    for (const auto& [id, map] : maps_->maps()) snapshot.local_maps.push_back(map);
    snapshot.sessions = sessions_;
    if (first_stamp_ >= 0.0) snapshot.sessions.push_back({session_, first_stamp_, last_stamp_, "local_maps_node"});
    const size_t nodes = snapshot.graph.nodes().size();
    lm::store::ReduceSnapshot(reduction_, &snapshot);
    // Over a store this node loaded or saved, the generation it left (another process's save
    // since is refused); any other file must hold no map yet.
    const std::string key = CanonicalPath(path);
    const auto known = saved_generations_.find(key);
    snapshot.generation = known != saved_generations_.end() ? known->second : lm::store::MapSnapshot::kNotLoaded;
    const uint64_t changes = changes_;
    saved_generations_[key] = lm::store::SaveStore(path, snapshot);
    if (key == CanonicalPath(store_)) changes_at_save_ = changes;  // (a copy saved elsewhere leaves the store behind)
    return "saved " + std::to_string(snapshot.graph.nodes().size()) + " of " + std::to_string(nodes) +
           " graph nodes (one per place), " + std::to_string(snapshot.scans.size()) +
           " keyframe scans, " + std::to_string(snapshot.local_maps.size()) + " local maps, " +
           std::to_string(snapshot.sessions.size()) + " session(s) to " + path;
  }

  static std::string CanonicalPath(const std::string& path) {
    std::error_code error;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(std::filesystem::absolute(path), error);
    return error ? path : canonical.string();
  }

  // In mid-mission the graph may hold loop closures not optimized yet (the running optimization
  // waits for optimize_every_loops of them): the SLAM node optimizes now, and the graph it then
  // holds is fetched whole (its update may still be on its way). Warns and keeps the graph as last
  // received when it cannot.
  void OptimizeBeforeSaving() {
    if (!optimize_service_.empty()) {
      lifelong_mapping::OptimizeGraph optimize;
      if (ros::service::waitForService(optimize_service_, ros::Duration(1.0)) && ros::service::call(optimize_service_, optimize) &&
          optimize.response.success) {
        std::string why;  // the optimized graph, whole (its update may still be on its way)
        if (follower_->Fetch(2.0, &why)) {
          OnGraph(false);
        } else {
          ROS_WARN("local_maps_node: saving the graph as last received: %s", why.c_str());
        }
      } else {
        ROS_WARN("local_maps_node: %s did not optimize the graph (%s); saving the graph as last received",
                 optimize_service_.c_str(), optimize.response.message.c_str());
      }
    }
  }

  bool OnSaveStore(lifelong_mapping::SaveStore::Request& req, lifelong_mapping::SaveStore::Response& res) {
    OptimizeBeforeSaving();
    try {
      res.message = SaveStore(req.path.empty() ? store_ : conv::AbsoluteNodePath(req.path, "local_maps_node: ~save_store's path"));
      res.success = true;
      ROS_INFO("local_maps_node: %s", res.message.c_str());
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
    }
    return true;
  }

  // Every autosave_period: the store saved as the shutdown saves it, with the graph as last
  // received (a copy for a crash, so the SLAM node is not asked to optimize: a run's graph would
  // then depend on when the timer fired), when the maps or the graph changed since the store was
  // last saved, so that a crash of the node (or of the machine) loses at most that period; the
  // save at shutdown then replaces it with the whole mission (the save count is this node's
  // own). A failed save is said and tried again at the next period. Not once shutdown has begun.
  void OnAutosave(const ros::WallTimerEvent&) {
    if (must_stop() || lm::ros_conversions::ShutdownRequested() || changes_ == changes_at_save_ || Graph().nodes().empty()) return;
    try {
      const ros::WallTime start = ros::WallTime::now();
      const std::string message = SaveStore(store_);
      ROS_INFO("local_maps_node: autosave in %.2f s: %s", (ros::WallTime::now() - start).toSec(), message.c_str());
    } catch (const std::exception& e) {
      ROS_ERROR("local_maps_node: autosave of %s failed (tried again in %.0f s): %s", store_.c_str(), autosave_period_, e.what());
    }
  }

 public:
  // At SIGINT, with ROS still up: the final graph of slam_graph_node (is_final, after it mapped its
  // queued scans and optimized once more), waited for up to final_graph_wait while the callbacks
  // run, so that the store holds the mission's optimized poses and its last keyframes.
  bool slam_restarted() const { return slam_restarted_; }
  // The main loop ends: the SLAM node restarted, or it holds another map (then nothing is saved).
  bool must_stop() const { return slam_restarted_ || other_map_; }
  bool other_map() const { return other_map_; }

 private:
  // The maps or the graph changed: /map is rendered again, and the next autosave saves.
  void MarkDirty() {
    dirty_ = true;
    ++changes_;
  }

 public:

  void AwaitFinalGraph() {
    autosave_timer_.stop();  // callAvailable below runs timers too: no autosave beside the shutdown's
    const bool saves = !store_.empty() && save_on_shutdown_;
    if (!saves && !prune_at_end_) return;              // nothing at shutdown needs the final graph
    ros::getGlobalCallbackQueue()->callAvailable();  // a final update that came with the SIGINT
    if (final_graph_ || !follower_->HasPublisher()) return;  // no SLAM node: nothing to wait for
    std::fprintf(stderr, "local_maps_node: waiting up to %.1f s for the final graph from %s before saving\n",
                 final_graph_wait_, follower_->updates_topic().c_str());
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(final_graph_wait_);
    while (!final_graph_ && !slam_restarted_ && ros::ok() && ros::WallTime::now() < until &&
           !lm::ros_conversions::StopWaitingRequested()) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    }
    if (!final_graph_ && lm::ros_conversions::StopWaitingRequested()) {
      std::fprintf(stderr, "local_maps_node: told again to stop before the final graph from %s came; saving the graph as last received\n",
                   follower_->updates_topic().c_str());
    } else if (!final_graph_) {
      std::fprintf(stderr, "local_maps_node: no final graph from %s within %.1f s; saving the graph as last received\n",
                   follower_->updates_topic().c_str(), final_graph_wait_);
    }
  }

  // The end of a mission: pruning (seed 000 Algorithm 1, "at the end of a mapping run") when
  // prune_at_end, then, with a store and save_on_shutdown, the store. false: the save failed (the
  // node then exits with status 1, for rosrun or a supervisor; roslaunch does not pass it on).
  bool SaveOnShutdown() {
    if (prune_at_end_ && !maps_->maps().empty()) try {
      RebuildMovedMaps();
      maps_->UnpackAll();  // pruning reads every map three times; a packed one would be decoded each time
      lm::pruning::PruningOptions options = prune_;
      const auto placed = maps_->Placed(Graph());
      options.epsilon_q_fraction = prune_epsilon_pct_ / 100.0;
      std::vector<const lm::local_maps::LocalMap*> pointers;
      for (const auto& [id, map] : maps_->maps()) pointers.push_back(&map);
      const auto result =
          lm::pruning::PruneLocalMaps(placed, lm::pruning::LocalMapUncertainties(Graph(), pointers, prune_unreachable_), options);
      for (auto id : result.pruned) maps_->Remove(id);
      std::fprintf(stderr, "local_maps_node: pruned %zu of %zu local maps at the end of the mission, q %ld -> %ld\n",
                   result.pruned.size(), result.maps_before, result.q_before, result.q_after);
    } catch (const std::exception& e) {  // the mission is still saved, unpruned
      std::fprintf(stderr, "local_maps_node: pruning at the end of the mission failed: %s\n", e.what());
    }
    if (store_.empty() || !save_on_shutdown_ || Graph().nodes().empty()) return true;
    try {
      std::fprintf(stderr, "local_maps_node: %s\n", SaveStore(store_).c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "local_maps_node: saving the store on shutdown failed: %s\n", e.what());
      return false;
    }
    return true;
  }

 private:
  ros::NodeHandle nh_, private_nh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Publisher map_pub_, bounds_pub_;
  ros::Subscriber scan_sub_;
  ros::ServiceServer get_srv_, remove_srv_, render_srv_, save_srv_, save_store_srv_;
  ros::WallTimer timer_, watch_timer_, autosave_timer_;
  double autosave_period_ = 300.0;
  static constexpr double kWatchPeriod = 10.0;  // s (wall time), OnWatch
  bool got_scan_ = false;
  int watch_checks_ = 0;
  std::string map_frame_, base_frame_;
  double render_resolution_ = 0.05, publish_period_ = 1.0, uncertainty_color_max_ = 0.5;
  lm::local_maps::Combination combination_ = lm::local_maps::Combination::kAnyOccupied;  // c of Eq. 5
  int scan_buffer_ = 2000, session_ = 0;
  // By absolute path: the generation of each store this node loaded or saved (store::SaveStore).
  std::map<std::string, int64_t> saved_generations_;
  double max_time_jitter_ = 1.0;
  std::unique_ptr<conv::ScanInput> scan_input_;

  // All below is touched by the callbacks of the single-threaded spinner only.
  std::unique_ptr<lm::local_maps::AdaptiveLocalMaps> maps_;
  std::unique_ptr<lm::local_maps::IncrementalRenderer> renderer_;
  std::unique_ptr<conv::GraphFollower> follower_;  // the SLAM node's graph (~graph_updates)
  lm::pose_graph::PoseGraph prior_graph_;          // the store's, until the SLAM node's arrives
  bool slam_restarted_ = false;                    // the follower saw another run of the SLAM node
  bool graph_checked_ = false;                     // SameMapAsTheSlamNode ran (on the first graph)
  bool other_map_ = false;                         // the SLAM node holds another map (StopForOtherMap)
  bool frame_warned_ = false;                      // the graph's frame differs from map_frame_ (said once)
  std::unique_ptr<lm::sensor::NodeScanPairing> pairing_;  // graph nodes and the scans they wait for
  std::set<lm::pose_graph::NodeId> seen_;
  size_t integrated_ = 0;
  // Changes of the maps or the graph (each time dirty_ is set), in all and when the store was last saved.
  uint64_t changes_ = 0, changes_at_save_ = 0;
  bool dirty_ = false;
  std::string store_;
  lm::pose_graph::GraphReductionOptions reduction_;
  bool save_on_shutdown_ = true, prune_at_end_ = false;
  double prune_epsilon_pct_ = 0.0;
  double prune_unreachable_ = 100.0;  // u(ℓ) of a map no landmark reaches (Eq. 7), at the end-of-mission pruning
  std::string optimize_service_;      // slam_graph_node's ~optimize, called before ~save_store; "": not
  double final_graph_wait_ = 10.0;
  bool final_graph_ = false;          // slam_graph_node's final graph (is_final) has arrived
  lm::pruning::PruningOptions prune_;
  std::map<lm::pose_graph::NodeId, lm::sensor::LaserScan> keyframe_scans_;  // of every node, prior and new
  std::vector<lm::store::SessionRecord> sessions_;                           // the store's, before this one
  double first_stamp_ = -1.0, last_stamp_ = -1.0;                            // of this session's keyframes
};

}  // namespace

int main(int argc, char** argv) {
  lm::ros_conversions::UseHugePageMalloc(argv);  // re-executes once (lifelong_mapping_ros/huge_page_malloc.h)
  ros::init(argc, argv, "local_maps_node", ros::init_options::NoSigintHandler);
  lm::ros_conversions::InstallShutdownRequest();
  // Held for the whole of main: when a constructor throws, its own handles go, and with the last
  // one roscpp shuts down and ROS_FATAL below would print nothing (ros/ros_comm#688).
  ros::NodeHandle keep_ros_up;
  try {
    LocalMapsNode node;
    // ros::spin(), until SIGINT (then the final graph is awaited with ROS still up), until ROS
    // shuts down by itself (rosnode kill: the store is saved with the graph as last received) or
    // until the SLAM node restarts (saved with the old run's last graph; exit status 1).
    while (ros::ok() && !lm::ros_conversions::ShutdownRequested() && !node.must_stop()) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    }
    if (ros::ok() && !node.must_stop()) node.AwaitFinalGraph();
    const bool saved = node.other_map() || node.SaveOnShutdown();
    ros::shutdown();
    if (!saved || node.must_stop()) return 1;
  } catch (const std::exception& e) {
    ROS_FATAL("%s", e.what());
    return 1;
  }
  return 0;
}
