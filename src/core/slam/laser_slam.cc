#include "lifelong_mapping/slam/laser_slam.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>

#include "lifelong_mapping/pose_graph/relative_covariance.h"
#include "lifelong_mapping/scan_matching/ceres_scan_matcher.h"
#include "lifelong_mapping/scan_matching/correlative_scan_matcher.h"

namespace lifelong_mapping {
namespace slam {

using geometry::Pose2;
using pose_graph::Edge;
using pose_graph::EdgeType;
using pose_graph::NodeId;

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Covariance of a map-frame pose error expressed in the frame of a pose with heading theta.
Eigen::Matrix3d RotateCovarianceInto(const Eigen::Matrix3d& covariance, double theta) {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  r.topLeftCorner<2, 2>() = Pose2(0, 0, theta).rotation().transpose();
  return r * covariance * r.transpose();
}

Eigen::Matrix3d SymmetricInverse(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d inv = m.inverse();
  return 0.5 * (inv + inv.transpose());
}

}  // namespace

LaserSlam::LaserSlam(const LaserSlamOptions& options, int session) : options_(options), session_(session) {
  if (const std::string invalid = ValidateOptions(options); !invalid.empty()) {
    throw std::invalid_argument("laser SLAM: " + invalid);
  }
}

Edge LaserSlam::OdometryEdge(NodeId from, NodeId to, const Pose2& delta) const {
  // Motion model: translational and rotational noise grow with distance and turn.
  const double d = delta.translation().norm(), a = std::abs(delta.theta);
  const double st = std::max(options_.odom_min_trans_stddev, options_.odom_trans_per_m * d + options_.odom_trans_per_rad * a);
  const double sr = std::max(options_.odom_min_rot_stddev, options_.odom_rot_per_rad * a + options_.odom_rot_per_m * d);
  Edge edge;
  edge.from = from;
  edge.to = to;
  edge.measurement = delta;
  edge.information = Eigen::Vector3d(1.0 / (st * st), 1.0 / (st * st), 1.0 / (sr * sr)).asDiagonal();
  edge.type = EdgeType::kOdometry;
  return edge;
}

AddScanResult LaserSlam::AddScan(const sensor::LaserScan& scan) {
  AddScanResult result;
  ++stats_.scans;
  const std::string invalid = sensor::ValidateScan(scan);
  if (!invalid.empty() || !scan.has_odometry || !std::isfinite(scan.stamp)) {
    result.reason = !invalid.empty() ? invalid : (!scan.has_odometry ? "scan without odometry" : "invalid stamp");
    ++stats_.skipped;
    return result;
  }
  if (initialized_ && scan.stamp < last_stamp_ - options_.max_time_jitter) {
    // Further back than a log's own jitter. Where odometry went on from the last scan by no more
    // than local matching recovers, the clock stepped (an NTP step, a clock reset) and the robot
    // did not: the run goes on and later stamps count from this one. Otherwise a bag played again
    // from elsewhere or an odometry reset: refused, since nothing ties the scan to the last pose.
    const Pose2 step = geometry::Between(last_odometry_, scan.odometry);
    const double linear = std::max(options_.local_window_linear, options_.local_recovery_window_linear);
    const double angular = std::max(options_.local_window_angular, options_.local_recovery_window_angular);
    const double back = last_stamp_ - scan.stamp;
    if (!options_.take_clock_steps) {
      result.reason = "time went backwards by " + std::to_string(back) +
                      " s (simulated time: a bag played again? A run maps one pass of its data: restart the nodes to "
                      "map it again, with store:= as the store's next session)";
      ++stats_.skipped;
      return result;
    }
    if (step.translation().norm() > linear || std::abs(step.theta) > angular) {
      result.reason = "time went backwards by " + std::to_string(back) + " s and odometry moved " +
                      std::to_string(step.translation().norm()) + " m, " + std::to_string(step.theta) +
                      " rad from the last scan's (a bag played again or odometry reset?)";
      ++stats_.skipped;
      return result;
    }
    result.clock_stepped_back = back;  // taken into account once the scan is (below)
  }
  std::vector<Eigen::Vector2d> points = sensor::ScanToRobotFramePoints(scan, options_.max_range);
  if (static_cast<int>(points.size()) < options_.min_points) {
    result.reason = "only " + std::to_string(points.size()) + " valid returns";
    result.clock_stepped_back = 0.0;  // a skipped scan moves no time reference
    ++stats_.skipped;
    return result;
  }
  if (result.clock_stepped_back > 0.0) {
    ++stats_.clock_steps_back;
    last_stamp_ = scan.stamp;
  }
  const auto start = std::chrono::steady_clock::now();
  Pose2 pose;
  if (initialized_) {
    const Pose2 predicted = geometry::Compose(current_pose_, geometry::Between(last_odometry_, scan.odometry));
    pose = predicted;
    // Scans that barely moved since the last matched one (the Intel log has thousands 20 ms
    // apart) take the odometry prediction: over a few centimetres odometry is as good as a match.
    const Pose2 since_matched = geometry::Between(last_matched_odometry_, scan.odometry);
    const bool barely_moved = since_matched.translation().norm() < options_.match_min_linear &&
                              std::abs(since_matched.theta) < options_.match_min_angular;
    if (local_field_dirty_) RebuildLocalField();
    if (barely_moved) {
      result.matched = true;
      ++stats_.matches_skipped;
    } else if (!local_field_.empty()) {
      scan_matching::ScanMatchResult best = scan_matching::CeresRefine(local_field_, points, predicted, options_.ceres);
      // A correlative search in `window` around the prediction, refined; kept if it scores better.
      const auto search = [&](const scan_matching::SearchWindow& window) {
        const scan_matching::ScanMatchResult coarse = scan_matching::CorrelativeMatch(local_field_, points, predicted, window);
        const scan_matching::ScanMatchResult fine =
            scan_matching::CeresRefine(local_field_, points, coarse.pose, options_.ceres);
        if (fine.score > best.score) best = fine;
      };
      if (best.score < options_.local_good_score) search({options_.local_window_linear, options_.local_window_angular});
      const bool wider = options_.local_recovery_window_angular > options_.local_window_angular ||
                         options_.local_recovery_window_linear > options_.local_window_linear;
      if (!(best.success && best.score >= options_.local_min_score) && wider) {
        search({options_.local_recovery_window_linear, options_.local_recovery_window_angular});
      }
      if (best.success && best.score >= options_.local_min_score) {
        pose = best.pose;
        result.matched = true;
        local_match_covariance_ = best.covariance;  // for the next keyframe's edge
        last_matched_odometry_ = scan.odometry;
      } else {
        ++stats_.local_match_failures;
      }
    }
  } else {
    pose = start_pose_;
    last_matched_odometry_ = scan.odometry;
  }
  stats_.local_seconds += SecondsSince(start);

  // This scan counts towards the edge to the next keyframe, this one's own included: an unmatched
  // scan that makes the keyframe must not lend the edge the covariance of an earlier match.
  if (!result.matched && initialized_) keyframe_matched_since_last_ = false;
  bool make_keyframe = !initialized_;
  if (initialized_) {
    const Pose2 since = geometry::Between(graph_.node(last_keyframe_).pose, pose);
    make_keyframe = since.translation().norm() >= options_.keyframe_distance ||
                    std::abs(since.theta) >= options_.keyframe_angle;
  }
  if (make_keyframe) {
    pose_graph::Node node;
    node.id = next_id_;
    node.session = session_;
    node.stamp = scan.stamp;
    node.pose = pose;
    // The edge from the last keyframe, made before the node: a graph never holds a keyframe's node
    // without its edge and its keyframe.
    std::optional<Edge> edge;
    if (last_keyframe_ >= 0) {
      const Pose2& from_pose = graph_.node(last_keyframe_).pose;
      const Pose2 delta = geometry::Between(from_pose, pose);
      edge = OdometryEdge(last_keyframe_, node.id, delta);
      if (keyframe_matched_since_last_) {
        const Eigen::Matrix3d covariance =
            options_.scan_match_covariance_scale * RotateCovarianceInto(local_match_covariance_, from_pose.theta);
        const Eigen::Matrix3d information = SymmetricInverse(covariance + edge->Covariance() * 0.1);
        // A match's covariance that does not invert to a valid information keeps the odometry edge.
        if (pose_graph::PoseGraph::IsValidInformation(information)) {
          edge->information = information;
          edge->type = EdgeType::kScanMatch;
        }
      }
    }
    ++next_id_;
    graph_.AddNode(node);
    if (session_first_ < 0) {
      session_first_ = node.id;
      // Not tied to the prior yet: this session's first node holds its gauge.
      if (has_prior_) graph_.mutable_node(node.id).fixed = true;
    }
    if (edge) graph_.AddEdge(*edge);
    Keyframe keyframe;
    keyframe.id = node.id;
    keyframe.stamp = scan.stamp;
    keyframe.points = std::move(points);
    keyframe.scan = scan;
    keyframes_.emplace(node.id, std::move(keyframe));
    last_keyframe_ = node.id;
    ++stats_.keyframes;
    local_field_dirty_ = true;
    result.keyframe = true;
    keyframe_matched_since_last_ = true;
    MaybeCloseSubmap();
    // Every Nth keyframe of this session (counted from its first, not by id: a mission's result
    // must not depend on how many nodes the loaded store happens to hold).
    const bool query_now = (node.id - session_first_) % std::max(1, options_.loop_query_every) == 0;
    if (has_prior_ && !connected_ && options_.relocalization && query_now) {
      const auto reloc_start = std::chrono::steady_clock::now();
      if (Relocalize(node.id)) {
        ++result.loop_closures;
        if (stats_.relocalizations++ == 0) stats_.first_relocalization_keyframe = static_cast<long>(stats_.keyframes) - 1;
        UpdateConnection();
        OptimizeRunning();
      }
      stats_.loop_seconds += SecondsSince(reloc_start);
    } else if (has_prior_ && connected_ && options_.merge_islands && query_now) {
      const auto merge_start = std::chrono::steady_clock::now();
      if (MergeIsland(node.id)) {
        ++result.loop_closures;
        OptimizeRunning();
      }
      stats_.loop_seconds += SecondsSince(merge_start);
    }
    if (options_.loop_closure && query_now) {
      const auto loop_start = std::chrono::steady_clock::now();
      result.loop_closures += SearchLoopClosures(node.id);
      stats_.loop_seconds += SecondsSince(loop_start);
      loops_since_optimization_ += result.loop_closures;
      if (result.loop_closures > 0 && loops_since_optimization_ >= options_.optimize_every_loops) {
        OptimizeRunning();
      }
    }
  }
  ScanRecord record;
  record.stamp = scan.stamp;
  record.keyframe = last_keyframe_;
  record.relative = geometry::Between(graph_.node(last_keyframe_).pose, pose);
  if (result.keyframe) record.relative = Pose2();
  scans_.push_back(record);
  current_pose_ = geometry::Compose(graph_.node(last_keyframe_).pose, record.relative);
  last_odometry_ = scan.odometry;
  last_stamp_ = initialized_ ? std::max(last_stamp_, scan.stamp) : scan.stamp;
  initialized_ = true;
  result.accepted = true;
  result.pose = current_pose_;
  return result;
}

void LaserSlam::RebuildLocalField() {
  std::vector<Eigen::Vector2d> points;
  int count = 0;
  // This session's latest keyframes only: a loaded prior's are not tied to it (yet).
  for (auto it = keyframes_.rbegin(); it != keyframes_.rend() && count < options_.local_keyframes; ++it, ++count) {
    if (has_prior_ && it->first < session_first_) break;
    const Pose2& pose = graph_.node(it->first).pose;
    geometry::AppendTransformed(pose, it->second.points, &points);
  }
  local_field_ = scan_matching::LikelihoodField(points, options_.resolution, options_.field_sigma, 1.0,
                                                options_.ceres.distance_residuals);
  local_field_dirty_ = false;
}

void LaserSlam::MaybeCloseSubmap() {
  const int length = std::max(2, options_.submap_keyframes);
  if (last_keyframe_ - next_submap_start_ + 1 < length) return;
  std::vector<NodeId> ids;
  for (NodeId id = next_submap_start_; id <= last_keyframe_; ++id) ids.push_back(id);
  AddSubmap(ids, true);
  next_submap_start_ += std::max(1, length / 2);
}

void LaserSlam::AddSubmap(const std::vector<NodeId>& ids, bool draw_now) {
  Submap submap;
  submap.first = ids.front();
  submap.last = ids.back();
  submap.anchor = ids[(ids.size() - 1) / 2];
  submap.ids = ids;
  if (draw_now) submap.points = SubmapPoints(submap);  // before it is listed: a throw leaves no submap half made
  submaps_.push_back(std::move(submap));
}

std::vector<Eigen::Vector2d> LaserSlam::SubmapPoints(const Submap& submap) const {
  const Pose2& anchor = graph_.node(submap.anchor).pose;
  std::vector<Eigen::Vector2d> points;
  for (NodeId id : submap.ids) {
    const Pose2 relative = geometry::Between(anchor, graph_.node(id).pose);
    geometry::AppendTransformed(relative, keyframes_.at(id).points, &points);
  }
  return points;
}

const scan_matching::LikelihoodField& LaserSlam::FieldFor(size_t index) {
  Submap& submap = submaps_[index];
  if (submap.field) {
    built_fields_.splice(built_fields_.begin(), built_fields_, std::find(built_fields_.begin(), built_fields_.end(), index));
    return *submap.field;
  }
  // Built on first use, from the points drawn when the submap closed (the same field every time),
  // or for a prior submap at the graph's current poses; at most matcher_cache_size of them are
  // kept (each some MB), so neither a long run nor a store of many missions fills the memory.
  const std::vector<Eigen::Vector2d> prior_points = submap.points.empty() ? SubmapPoints(submap) : std::vector<Eigen::Vector2d>();
  submap.field = std::make_shared<scan_matching::LikelihoodField>(submap.points.empty() ? prior_points : submap.points,
                                                                  options_.resolution, options_.field_sigma, 0.5,
                                                                  options_.ceres.distance_residuals,
                                                                  scan_matching::BranchAndBoundMatcher::Padding(
                                                                      options_.branch_and_bound_depth));
  built_fields_.push_front(index);
  while (static_cast<int>(built_fields_.size()) > std::max(1, options_.matcher_cache_size)) {
    submaps_[built_fields_.back()].field.reset();  // a matcher holding it keeps its own reference
    built_fields_.pop_back();
  }
  return *submap.field;
}

void LaserSlam::LoadPrior(const pose_graph::PoseGraph& graph, const std::map<NodeId, sensor::LaserScan>& scans,
                          const Pose2& start) {
  if (initialized_) throw std::logic_error("LaserSlam::LoadPrior: must come before the first scan");
  graph_ = graph;
  has_prior_ = !graph.nodes().empty();
  connected_ = false;
  start_pose_ = start;
  // Keyframes for the prior nodes with a scan, and submaps over each session's keyframes (in id
  // order, half-overlapping as in a live run).
  std::map<int32_t, std::vector<NodeId>> by_session;
  for (const auto& [id, node] : graph.nodes()) {
    auto it = scans.find(id);
    if (it == scans.end()) continue;
    Keyframe keyframe;
    keyframe.id = id;
    keyframe.stamp = node.stamp;
    keyframe.points = sensor::ScanToRobotFramePoints(it->second, options_.max_range);
    keyframe.scan = it->second;
    keyframes_.emplace(id, std::move(keyframe));
    by_session[node.session].push_back(id);
  }
  // A reduced graph (graph_reduction.h) keeps scattered keyframes of later sessions: a submap only
  // spans runs of keyframes whose neighbours are within prior_submap_max_gap, and a run shorter
  // than a submap (but of 3 or more) makes one submap of its own; the last window of a run ends
  // at the run's end.
  const size_t length = static_cast<size_t>(std::max(2, options_.submap_keyframes));
  const size_t stride = std::max<size_t>(1, length / 2);
  auto add_run = [&](const std::vector<NodeId>& run) {
    if (run.size() < std::min<size_t>(3, length)) return;
    size_t begin = 0;
    for (;; begin += stride) {
      const size_t end = std::min(run.size(), begin + length);
      const size_t start = end - std::min(run.size(), length);
      AddSubmap(std::vector<NodeId>(run.begin() + static_cast<long>(start), run.begin() + static_cast<long>(end)), false);
      if (end == run.size()) break;
    }
  };
  for (const auto& [session, ids] : by_session) {
    std::vector<NodeId> run;
    for (NodeId id : ids) {
      if (!run.empty() && geometry::Between(graph.node(run.back()).pose, graph.node(id).pose).translation().norm() >
                              options_.prior_submap_max_gap) {
        add_run(run);
        run.clear();
      }
      run.push_back(id);
    }
    add_run(run);
  }
  next_id_ = graph.nodes().empty() ? 0 : graph.nodes().rbegin()->first + 1;
  next_submap_start_ = next_id_;
  // Components of the prior (labelled by their smallest id) and each one's gauge: its oldest
  // fixed node, else its first node.
  prior_component_ = pose_graph::ConnectedComponents(graph);
  component_gauge_.clear();
  for (const auto& [id, label] : prior_component_) {
    auto it = component_gauge_.emplace(label, label).first;  // no fixed node: its first one
    if (graph.node(id).fixed && (!graph.node(it->second).fixed || id < it->second)) it->second = id;
  }
}

bool LaserSlam::BestWideMatch(NodeId query, std::vector<std::pair<double, size_t>>* candidates, Edge* best) {
  std::sort(candidates->begin(), candidates->end());
  if (static_cast<int>(candidates->size()) > options_.reloc_max_candidates) candidates->resize(options_.reloc_max_candidates);
  const Pose2& query_pose = graph_.node(query).pose;
  double best_score = -1.0;
  for (const auto& [distance, index] : *candidates) {
    ++stats_.loop_matches_tried;
    Edge edge;
    double score = 0.0;
    const Pose2 predicted = geometry::Between(graph_.node(submaps_[index].anchor).pose, query_pose);
    if (MatchSubmap(query, index, predicted, {options_.reloc_window_linear, options_.reloc_window_angular},
                    options_.reloc_min_score, false, &edge, &score) &&
        score > best_score) {
      *best = edge;
      best_score = score;
    }
  }
  return best_score >= 0.0;
}

bool LaserSlam::Relocalize(NodeId query) {
  const Pose2& query_pose = graph_.node(query).pose;
  // The prior submaps near the estimate, of the map here: the component with the oldest gauge
  // among those near (a later session that never relocalized is an island with a younger one).
  std::vector<std::pair<double, size_t>> near;
  for (size_t i = 0; i < submaps_.size(); ++i) {
    if (submaps_[i].anchor >= session_first_) continue;
    const double d = geometry::Between(graph_.node(submaps_[i].anchor).pose, query_pose).translation().norm();
    if (d <= options_.reloc_max_distance) near.emplace_back(d, i);
  }
  NodeId home = -1;
  for (const auto& [d, i] : near) {
    const NodeId c = prior_component_.at(submaps_[i].anchor);
    if (home < 0 || component_gauge_.at(c) < component_gauge_.at(home)) home = c;
  }
  std::vector<std::pair<double, size_t>> nearest;  // (distance, submap) among the home map's submaps
  for (const auto& [d, i] : near) {
    if (prior_component_.at(submaps_[i].anchor) == home) nearest.emplace_back(d, i);
  }
  Edge best;
  if (!BestWideMatch(query, &nearest, &best)) return false;
  home_component_ = home;
  graph_.AddEdge(best);
  ++stats_.loop_closures;
  // Move this session as a whole onto the prior's frame, so the optimizer starts near the optimum.
  const Pose2 corrected = geometry::Compose(graph_.node(best.from).pose, best.measurement);
  const Pose2 correction = geometry::Compose(corrected, geometry::Inverse(query_pose));
  for (auto& [id, node] : graph_.nodes()) {
    if (id >= session_first_) graph_.mutable_node(id).pose = geometry::Compose(correction, node.pose);
  }
  return true;
}

bool LaserSlam::MergeIsland(NodeId query) {
  const Pose2& query_pose = graph_.node(query).pose;
  std::vector<std::pair<double, size_t>> nearest;  // (distance, submap) of islands near the query
  for (size_t i = 0; i < submaps_.size(); ++i) {
    if (submaps_[i].anchor >= session_first_) continue;
    const NodeId c = prior_component_.at(submaps_[i].anchor);
    if (c == home_component_ || merged_.count(c)) continue;
    const double d = geometry::Between(graph_.node(submaps_[i].anchor).pose, query_pose).translation().norm();
    if (d <= options_.reloc_max_distance) nearest.emplace_back(d, i);
  }
  if (nearest.empty()) return false;
  Edge best;
  if (!BestWideMatch(query, &nearest, &best)) return false;
  // Move the island as a whole so that the matched anchor agrees with the closure, release its
  // gauge (the map's holds the merged component), and tie it in.
  const NodeId island = prior_component_.at(best.from);
  const Pose2 anchor_now = geometry::Compose(query_pose, geometry::Inverse(best.measurement));
  const Pose2 correction = geometry::Compose(anchor_now, geometry::Inverse(graph_.node(best.from).pose));
  std::vector<NodeId>& released = merged_[island];
  for (const auto& [id, label] : prior_component_) {
    if (label != island) continue;
    pose_graph::Node& node = graph_.mutable_node(id);
    node.pose = geometry::Compose(correction, node.pose);
    if (node.fixed) {
      node.fixed = false;
      released.push_back(id);
    }
  }
  graph_.AddEdge(best);
  ++stats_.loop_closures;
  return true;
}

void LaserSlam::RefixDetachedIslands() {
  if (merged_.empty() || last_keyframe_ < 0) return;
  const std::set<NodeId> tied = pose_graph::ComponentOf(graph_, last_keyframe_);
  for (auto it = merged_.begin(); it != merged_.end();) {
    if (tied.count(it->first)) {
      ++it;
      continue;
    }
    for (NodeId id : it->second) graph_.mutable_node(id).fixed = true;
    it = merged_.erase(it);
  }
}

void LaserSlam::UpdateConnection() {
  if (!has_prior_ || session_first_ < 0) return;
  connected_ = false;
  for (const Edge& e : graph_.edges()) {
    const bool from_new = e.from >= session_first_, to_new = e.to >= session_first_;
    if (e.type == EdgeType::kLoopClosure && from_new != to_new && home_component_ >= 0 &&
        prior_component_.at(from_new ? e.to : e.from) == home_component_) {
      connected_ = true;
      break;
    }
  }
  graph_.mutable_node(session_first_).fixed = !connected_;
}

const scan_matching::BranchAndBoundMatcher& LaserSlam::MatcherFor(size_t submap_index) {
  for (auto it = matcher_cache_.begin(); it != matcher_cache_.end(); ++it) {
    if (it->first == submap_index) {
      matcher_cache_.splice(matcher_cache_.begin(), matcher_cache_, it);
      return *matcher_cache_.front().second;
    }
  }
  FieldFor(submap_index);
  ++stats_.matchers_built;
  matcher_cache_.emplace_front(submap_index, std::make_unique<scan_matching::BranchAndBoundMatcher>(
                                                 submaps_[submap_index].field, options_.branch_and_bound_depth));
  while (static_cast<int>(matcher_cache_.size()) > std::max(1, options_.matcher_cache_size)) matcher_cache_.pop_back();
  return *matcher_cache_.front().second;
}

int LaserSlam::SearchLoopClosures(NodeId query) {
  ++stats_.loop_queries;
  const Pose2& query_pose = graph_.node(query).pose;
  struct Candidate {
    double distance;
    double trace;  // tr Σ(query, anchor)
    size_t submap;
  };
  // The submaps that could be tried (old enough, near enough), and Σ to their anchors: the search
  // ends once those are settled.
  std::vector<Candidate> near;
  pose_graph::PathCovarianceOptions gate;
  gate.max_trace = options_.loop_max_trace;
  for (size_t i = 0; i < submaps_.size(); ++i) {
    const Submap& submap = submaps_[i];
    if (submap.last > query - options_.loop_min_keyframe_gap) continue;
    const double distance = geometry::Between(graph_.node(submap.anchor).pose, query_pose).translation().norm();
    if (distance > options_.loop_max_distance) continue;
    near.push_back({distance, 0.0, i});
    gate.targets.push_back(submap.anchor);
  }
  if (near.empty()) return 0;
  const auto reachable = pose_graph::PathCovariances(graph_, query, gate);
  std::vector<Candidate> candidates;
  for (Candidate c : near) {
    auto it = reachable.find(submaps_[c.submap].anchor);
    if (it == reachable.end()) continue;  // outside the uncertainty gate
    c.trace = it->second.trace;
    candidates.push_back(c);
  }
  // The nearest submaps (mostly those just behind us on this pass, which keep the pass straight)
  // and, when enabled, as many of the most uncertain ones (a closure to a submap we are unsure of
  // corrects the most: the loops of an earlier pass).
  std::vector<Candidate> chosen = candidates;
  std::sort(chosen.begin(), chosen.end(), [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  if (static_cast<int>(chosen.size()) > options_.loop_max_candidates) chosen.resize(options_.loop_max_candidates);
  if (options_.loop_most_uncertain_first) {
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.trace > b.trace; });
    for (const Candidate& c : candidates) {
      if (static_cast<int>(chosen.size()) >= 2 * options_.loop_max_candidates) break;
      if (std::none_of(chosen.begin(), chosen.end(), [&](const Candidate& o) { return o.submap == c.submap; })) chosen.push_back(c);
    }
  }
  candidates = std::move(chosen);
  int found = 0;
  for (const Candidate& candidate : candidates) {
    const Submap& submap = submaps_[candidate.submap];
    ++stats_.loop_matches_tried;
    // Σ of the query in the anchor's frame (the search gives the anchor in the query's frame).
    const geometry::UncertainPose2 anchor_in_query = reachable.at(submap.anchor).relative;
    const geometry::UncertainPose2 query_in_anchor = geometry::Inverse(anchor_in_query);
    const Eigen::Matrix3d& cov = query_in_anchor.covariance;
    scan_matching::SearchWindow window;
    // (A variance that is not a finite number ≥ 0 gives the widest window: std::clamp passes NaN.)
    const auto sigma = [](double variance) {
      return std::isfinite(variance) && variance >= 0.0 ? std::sqrt(variance) : std::numeric_limits<double>::infinity();
    };
    window.linear = std::clamp(options_.loop_sigma_multiplier * std::max(sigma(cov(0, 0)), sigma(cov(1, 1))),
                               options_.loop_min_window_linear, options_.loop_max_window_linear);
    window.angular = std::clamp(options_.loop_sigma_multiplier * sigma(cov(2, 2)),
                                options_.loop_min_window_angular, options_.loop_max_window_angular);
    const Pose2 predicted = geometry::Between(graph_.node(submap.anchor).pose, query_pose);
    Edge edge;
    if (!MatchSubmap(query, candidate.submap, predicted, window, options_.loop_min_score, true, &edge, nullptr)) continue;
    graph_.AddEdge(edge);
    ++found;
    ++stats_.loop_closures;
  }
  return found;
}

bool LaserSlam::MatchSubmap(NodeId query, size_t submap_index, const Pose2& predicted,
                            const scan_matching::SearchWindow& window, double min_score, bool require_unique,
                            Edge* edge, double* score) {
  const Submap& submap = submaps_[submap_index];
  const std::vector<Eigen::Vector2d>& points = keyframes_.at(query).points;
  const scan_matching::BranchAndBoundMatcher& matcher = MatcherFor(submap_index);
  const scan_matching::ScanMatchResult coarse = matcher.Match(points, predicted, window, min_score);
  if (!coarse.success) return false;
  // In a window wider than the map's structure repeats (a corridor with its doors, seen again
  // after a long loop) the best score may be one of several: accept it only when no pose farther
  // than loop_unique_separation scores within loop_unique_ratio of it (docs/design.md,
  // "Uniqueness of a wide-window match").
  if (require_unique && window.linear >= options_.loop_unique_min_window && options_.loop_unique_ratio > 0.0) {
    ++stats_.loop_unique_checks;
    const scan_matching::ScanMatchResult rival = matcher.Match(
        points, predicted, window, options_.loop_unique_ratio * coarse.score, &coarse.pose, options_.loop_unique_separation);
    if (rival.success) {
      ++stats_.loop_matches_ambiguous;
      return false;
    }
  }
  const scan_matching::LikelihoodField& field = matcher.field();
  const scan_matching::ScanMatchResult fine = scan_matching::CeresRefine(field, points, coarse.pose, options_.ceres);
  if (!fine.success || fine.score < min_score) return false;
  // The covariance of a closure from the score distribution around it (Olson 2009, Eq. 14-16):
  // along a corridor the scores stay flat, so such a closure constrains only across it.
  const scan_matching::ScanMatchResult spread = scan_matching::CorrelativeMatch(
      field, points, fine.pose,
      {options_.loop_covariance_window_linear, options_.loop_covariance_window_angular,
       options_.loop_covariance_window_angular / 4.0});
  const Eigen::Matrix3d covariance = spread.success ? Eigen::Matrix3d(spread.covariance + fine.covariance) : fine.covariance;
  edge->from = submap.anchor;
  edge->to = query;
  edge->measurement = fine.pose;
  edge->information = SymmetricInverse(options_.loop_covariance_scale * covariance);
  edge->type = EdgeType::kLoopClosure;
  if (Eigen::LLT<Eigen::Matrix3d>(edge->information).info() != Eigen::Success || !edge->information.allFinite()) return false;
  if (score != nullptr) *score = fine.score;
  return true;
}

void LaserSlam::Optimize(double function_tolerance) {
  // Before this session's first keyframe there is nothing of it to optimize, and a loaded map
  // stays exactly as it was saved (a mission whose every scan was refused must not move it).
  if (graph_.edges().empty() || last_keyframe_ < 0) return;
  pose_graph::OptimizerOptions optimizer = options_.optimizer;
  optimizer.function_tolerance = function_tolerance;
  const auto start = std::chrono::steady_clock::now();
  // Only this session's component: the rest of a loaded store has no edge to it (exact).
  const std::set<NodeId> component =
      last_keyframe_ >= 0 ? pose_graph::ComponentOf(graph_, last_keyframe_) : std::set<NodeId>();
  const std::set<NodeId>* only = last_keyframe_ >= 0 ? &component : nullptr;
  // freeze_prior: the map's own nodes are held where earlier sessions left them (islands merged
  // into it still move), and released again after, so the store keeps its own gauge flags.
  struct Held {  // released however this function ends (an optimizer exception included)
    pose_graph::PoseGraph& graph;
    std::vector<NodeId> ids;
    ~Held() {
      for (NodeId id : ids) graph.mutable_node(id).fixed = false;
    }
  } held{graph_, {}};
  if (options_.freeze_prior && has_prior_ && connected_) {
    for (NodeId id : component) {
      if (id >= session_first_ || prior_component_.at(id) != home_component_ || graph_.node(id).fixed) continue;
      graph_.mutable_node(id).fixed = true;
      held.ids.push_back(id);
    }
  }
  pose_graph::Optimize(optimizer, &graph_, only);
  // Loop closures the optimum cannot agree with are wrong matches: drop them, solve again.
  if (options_.loop_outlier_chi2 > 0.0) {
    const size_t removed = graph_.RemoveEdges([&](const Edge& e) {
      return e.type == EdgeType::kLoopClosure && (!only || only->count(e.from)) &&
             pose_graph::EdgeChiSquared(graph_, e) > options_.loop_outlier_chi2;
    });
    if (removed > 0) {
      stats_.loop_closures_rejected += removed;
      UpdateConnection();  // a rejected relocalization leaves the session on its own again
      RefixDetachedIslands();
      pose_graph::Optimize(optimizer, &graph_, only);  // the same nodes, now maybe in two parts
    }
  }
  stats_.optimize_seconds += SecondsSince(start);
  ++stats_.optimizations;
  loops_since_optimization_ = 0;
  AfterOptimization();
}

void LaserSlam::AfterOptimization() {
  if (!scans_.empty()) current_pose_ = geometry::Compose(graph_.node(scans_.back().keyframe).pose, scans_.back().relative);
  local_field_dirty_ = true;
}

void LaserSlam::Finish() {
  if (options_.final_optimization) Optimize();
}

void LaserSlam::ReleaseMatchers() {
  matcher_cache_.clear();
  for (size_t index : built_fields_) submaps_[index].field.reset();
  built_fields_.clear();
}

std::vector<std::pair<double, Pose2>> LaserSlam::Trajectory() const {
  std::vector<std::pair<double, Pose2>> trajectory;
  trajectory.reserve(scans_.size());
  for (const ScanRecord& record : scans_) {
    trajectory.emplace_back(record.stamp, geometry::Compose(graph_.node(record.keyframe).pose, record.relative));
  }
  return trajectory;
}

Pose2 LaserSlam::MapToOdom() const { return geometry::Compose(current_pose_, geometry::Inverse(last_odometry_)); }

}  // namespace slam
}  // namespace lifelong_mapping
