// pruning_node: the ROS adapter of pruning::PruneLocalMaps (seed 000 Sec. III-D). ~prune fetches
// every local map with its cells from local_maps_node (~get_local_maps), computes u(ℓ) (Eq. 7)
// on the SLAM graph, fetched whole from slam_graph_node's ~get_graph at each call with λ ≠ 0
// (O(graph) per call, none between calls; waiting up to service_wait for it, then u = 0), runs Algorithm 1 and, unless it is a dry run, removes the pruned maps
// there (~remove_local_maps), which republishes /map. Each call's request and reply are published,
// latched, on ~result (PruningResult.msg). Parameters: local_maps_node and graph_node
// (their names), render_resolution, newest_evidence, unreachable_uncertainty, service_wait
// (launch/pruning.launch says what each is).
#include <lifelong_mapping/GetLocalMaps.h>
#include <lifelong_mapping/GetPoseGraph.h>
#include <lifelong_mapping/PruneLocalMaps.h>
#include <lifelong_mapping/PruningResult.h>
#include <lifelong_mapping/RemoveLocalMaps.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <deque>
#include <map>

#include "lifelong_mapping/local_maps/local_maps_options.h"
#include "lifelong_mapping/pruning/local_map_pruner.h"
#include "lifelong_mapping/pruning/map_uncertainty.h"
#include "lifelong_mapping_ros/conversions.h"
#include "lifelong_mapping_ros/huge_page_malloc.h"
#include "lifelong_mapping_ros/node_parameters.h"

namespace lm = lifelong_mapping;
namespace conv = lifelong_mapping::ros_conversions;

namespace {

class PruningNode {
 public:
  PruningNode() : private_nh_("~") {
    conv::NodeParameters params(private_nh_);
    // Resolved in this node's namespace, as its topics are (a launch under <group ns="robot1">).
    local_maps_node_ = nh_.resolveName(params.Get<std::string>("local_maps_node", "local_maps_node"));
    graph_node_ = nh_.resolveName(params.Get<std::string>("graph_node", "slam_graph_node"));
    params.Renamed("graph_topic", "set graph_node to the SLAM node's name, e.g. slam_graph_node; the graph comes on its ~graph_updates");
    // The render pruning checks is the one local_maps_node publishes: its resolution unless set here.
    // Unset, it is looked up now and not written back: a respawned node looks it up again.
    params.Declare("render_resolution");
    resolution_ = private_nh_.hasParam("render_resolution")
                      ? params.GetResolution("render_resolution", 0.0)
                      : conv::NodeParameters(ros::NodeHandle(local_maps_node_), false).GetResolution("render_resolution", 0.05);
    // Likewise its combination function (Eq. 5).
    params.Declare("newest_evidence");
    const bool followed = conv::NodeParameters(ros::NodeHandle(local_maps_node_), false).Get("newest_evidence", false);
    newest_evidence_ = private_nh_.hasParam("newest_evidence") ? params.Get("newest_evidence", false) : followed;
    if (newest_evidence_ != followed) {
      ROS_WARN("pruning_node: newest_evidence is %s here but %s for %s: pruning checks another render than its /map%s",
               newest_evidence_ ? "true" : "false", followed ? "true" : "false", local_maps_node_.c_str(),
               newest_evidence_ ? " (and its maps carry no cell sessions: each reads its own session)" : "");
    }
    unreachable_ = params.Get("unreachable_uncertainty", 100.0);
    service_wait_ = params.GetSeconds("service_wait", 5.0, conv::kMaxPeriodSeconds);
    params.RejectUnknown();
    if (const std::string invalid = lm::pruning::ValidateUnreachableUncertainty(unreachable_); !invalid.empty()) {
      throw std::invalid_argument("pruning_node: unreachable_uncertainty: " + invalid);
    }
    result_pub_ = private_nh_.advertise<lifelong_mapping::PruningResult>("result", 1, true);
    prune_srv_ = private_nh_.advertiseService("prune", &PruningNode::OnPrune, this);
    ROS_INFO("pruning_node: prunes the local maps of %s, graph from %s/get_graph", local_maps_node_.c_str(),
             graph_node_.c_str());
  }

 private:
  // The local maps node's own options (thresholds of Eq. 1), read from its parameters, so that
  // the render pruning checks is the one that node publishes.
  lm::local_maps::LocalMapOptions MapOptions() const {
    lm::local_maps::AdaptiveLocalMapsOptions options;
    conv::ReadParams(ros::NodeHandle(local_maps_node_), lm::local_maps::OptionNames(),
                     [&](const std::string& name, double value) { lm::local_maps::SetOption(name, value, &options); });
    options.map.cell_sessions = newest_evidence_;  // the sessions the newest-evidence render reads
    return options.map;
  }

  bool OnPrune(lifelong_mapping::PruneLocalMaps::Request& req, lifelong_mapping::PruneLocalMaps::Response& res) {
    Prune(req, res);
    lifelong_mapping::PruningResult result;
    result.stamp = ros::Time::now();
    result.epsilon_q = req.epsilon_q;
    result.gain = req.gain;
    result.penalty = req.penalty;
    result.lambda = req.lambda;
    result.sort_by_cost = req.sort_by_cost;
    result.occupied_and_free = req.occupied_and_free;
    result.dry_run = req.dry_run;
    result.success = res.success;
    result.message = res.message;
    result.pruned_ids = res.pruned_ids;
    result.local_maps_before = res.local_maps_before;
    result.local_maps_after = res.local_maps_after;
    result.q_before = res.q_before;
    result.q_after = res.q_after;
    result.seconds = res.seconds;
    result_pub_.publish(result);
    return true;
  }

  // ~prune's work; the reply says what it did or why it did nothing.
  void Prune(const lifelong_mapping::PruneLocalMaps::Request& req, lifelong_mapping::PruneLocalMaps::Response& res) {
    res.success = false;
    lm::pruning::PruningOptions options;
    options.epsilon_q = req.epsilon_q;
    options.gain = req.gain;
    options.penalty = req.penalty;
    options.lambda = req.lambda;
    options.sort_by_cost = req.sort_by_cost;
    options.quality = req.occupied_and_free ? lm::pruning::Quality::kOccupiedAndFree : lm::pruning::Quality::kOccupied;
    options.resolution = resolution_;
    options.combination = lm::local_maps::CombinationOf(newest_evidence_);
    const std::string invalid = lm::pruning::ValidatePruningOptions(options);
    if (!invalid.empty()) {
      res.message = invalid + "; nothing pruned";
      return;
    }
    const std::string get_name = local_maps_node_ + "/get_local_maps";
    const std::string remove_name = local_maps_node_ + "/remove_local_maps";
    if (!ros::service::waitForService(get_name, ros::Duration(service_wait_))) {
      res.message = get_name + " is not available: is local_maps_node running?";
      return;
    }
    lifelong_mapping::GetLocalMaps get;
    get.request.with_cells = true;
    if (!ros::service::call(get_name, get)) {
      res.message = "could not fetch the local maps: the call of " + get_name + " failed";
      return;
    }
    if (!get.response.success) {
      res.message = "could not fetch the local maps: " + get_name + " says: " + get.response.message;
      return;
    }
    // The maps, at the anchor poses local_maps_node renders them at. A map whose anchor is not in
    // its graph is not in /map either: it is left out, so never pruned.
    std::deque<lm::local_maps::LocalMap> maps;
    std::map<int64_t, uint64_t> versions;
    std::vector<lm::local_maps::PlacedLocalMap> placed;
    std::vector<const lm::local_maps::LocalMap*> pointers;
    try {
      const lm::local_maps::LocalMapOptions map_options = MapOptions();  // read from the parameter server once
      for (const auto& m : get.response.local_maps) {
        if (!m.anchor_in_graph) continue;
        versions[m.id] = m.version;
        maps.push_back(conv::FromLocalMapMsg(m, map_options));
        placed.push_back({&maps.back(), conv::FromPose2D(m.anchor_pose)});
        pointers.push_back(&maps.back());
      }
    } catch (const std::exception& e) {
      res.message = std::string("a local map could not be decoded: ") + e.what();
      return;
    }
    std::map<lm::local_maps::LocalMapId, double> uncertainty;
    // u(ℓ) counts only through λ (Eq. 10): with λ = 0 the graph is not fetched at all.
    const std::string graph_name = graph_node_ + "/get_graph";
    lifelong_mapping::GetPoseGraph graph;
    std::string lambda_ignored;
    if (req.lambda == 0.0) {
    } else if (ros::service::waitForService(graph_name, ros::Duration(service_wait_)) && ros::service::call(graph_name, graph)) {
      try {
        uncertainty = lm::pruning::LocalMapUncertainties(conv::FromPoseGraphMsg(graph.response.graph), pointers, unreachable_);
      } catch (const std::exception& e) {
        res.message = "the graph of " + graph_name + " is malformed: " + e.what();
        return;
      }
    } else {  // pruned all the same, Eq. 10 without its λ term, and said so in the reply
      lambda_ignored = graph_name + " did not answer: u = 0 for every local map, lambda had no effect";
      ROS_WARN("pruning_node: %s", lambda_ignored.c_str());
    }
    const lm::pruning::PruningResult result = lm::pruning::PruneLocalMaps(placed, uncertainty, options);
    res.pruned_ids.assign(result.pruned.begin(), result.pruned.end());
    res.local_maps_before = static_cast<uint32_t>(result.maps_before);
    res.local_maps_after = static_cast<uint32_t>(result.maps_after);
    res.q_before = result.q_before;
    res.q_after = result.q_after;
    res.seconds = result.seconds;
    if (!req.dry_run && !result.pruned.empty()) {
      // With the versions the maps had when fetched: if mapping changed one since, nothing is
      // removed (the check was made on other cells) and the caller can prune again.
      lifelong_mapping::RemoveLocalMaps remove;
      remove.request.ids = res.pruned_ids;
      for (int64_t id : res.pruned_ids) remove.request.versions.push_back(versions.at(id));
      const bool called = ros::service::call(remove_name, remove);
      if (!called || !remove.response.success) {
        res.message = "pruning found " + std::to_string(result.pruned.size()) + " maps but removing them failed: " +
                      (called ? remove_name + " says: " + remove.response.message : "the call of " + remove_name + " failed");
        return;
      }
    }
    res.success = true;
    char text[256];
    std::snprintf(text, sizeof(text), "%s %zu of %zu local maps (%s order), q %ld -> %ld, %.3f s",
                  req.dry_run ? "would prune" : "pruned", result.pruned.size(), result.maps_before,
                  req.sort_by_cost ? "cost" : "naive", result.q_before, result.q_after, result.seconds);
    res.message = text;
    const size_t unplaced = get.response.local_maps.size() - placed.size();
    if (unplaced > 0) res.message += "; " + std::to_string(unplaced) + " local maps whose anchor is not in the graph left out";
    if (!lambda_ignored.empty()) res.message += "; " + lambda_ignored;
    ROS_INFO("pruning_node: %s", res.message.c_str());
  }

  ros::NodeHandle nh_, private_nh_;
  ros::ServiceServer prune_srv_;
  ros::Publisher result_pub_;
  std::string local_maps_node_, graph_node_;
  double resolution_ = 0.05, unreachable_ = 100.0, service_wait_ = 5.0;
  bool newest_evidence_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  lm::ros_conversions::UseHugePageMalloc(argv);  // re-executes once (lifelong_mapping_ros/huge_page_malloc.h)
  ros::init(argc, argv, "pruning_node");
  // Held for the whole of main: when a constructor throws, its own handles go, and with the last
  // one roscpp shuts down and ROS_FATAL below would print nothing (ros/ros_comm#688).
  ros::NodeHandle keep_ros_up;
  try {
    PruningNode node;
    ros::spin();  // one thread: a second ~prune waits for the first to finish
  } catch (const std::exception& e) {
    ROS_FATAL("%s", e.what());
    return 1;
  }
  return 0;
}
