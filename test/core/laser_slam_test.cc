// The laser SLAM on a synthetic office floor with drifting odometry: local matching and loop
// closure bring the trajectory back to the truth; bad input is refused with a reason.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <stdexcept>

#include "lifelong_mapping/pose_graph/optimizer.h"
#include "lifelong_mapping/slam/laser_slam.h"
#include "lifelong_mapping/store/snapshot_reduction.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace slam {
namespace {

using geometry::Pose2;

// Two laps round the ring corridor of OfficeFloor(), 0.1 m per step.
std::vector<Pose2> RingTrajectory() {
  const std::vector<Eigen::Vector2d> corners = {{-10, -5}, {10, -5}, {10, 5}, {-10, 5}};
  std::vector<Pose2> poses;
  for (int lap = 0; lap < 2; ++lap) {
    for (size_t c = 0; c < corners.size(); ++c) {
      const Eigen::Vector2d a = corners[c], b = corners[(c + 1) % corners.size()];
      const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
      const int steps = static_cast<int>((b - a).norm() / 0.1);
      for (int s = 0; s < steps; ++s) {
        const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(s) / steps);
        poses.emplace_back(p.x(), p.y(), heading);
      }
      // Turn on the spot at the corner.
      const double next = std::atan2(corners[(c + 2) % 4].y() - b.y(), corners[(c + 2) % 4].x() - b.x());
      for (int k = 1; k <= 8; ++k) poses.emplace_back(b.x(), b.y(), heading + geometry::NormalizeAngle(next - heading) * k / 8.0);
    }
  }
  return poses;
}

struct Simulation {
  std::vector<Pose2> truth;
  std::vector<sensor::LaserScan> scans;
  std::vector<Pose2> odometry;
};

Simulation Simulate(unsigned seed = 42) {
  const testing_data::SyntheticWorld world = testing_data::OfficeFloor();
  Simulation sim;
  sim.truth = RingTrajectory();
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::normal_distribution<double> range_noise(0.0, 0.01);
  Pose2 odom = sim.truth.front();
  for (size_t i = 0; i < sim.truth.size(); ++i) {
    if (i > 0) {
      // Odometry: the true increment with 2 % scale error, a heading bias and noise.
      const Pose2 step = geometry::Between(sim.truth[i - 1], sim.truth[i]);
      const Pose2 noisy(step.x * 1.02 + 0.003 * noise(rng), step.y + 0.003 * noise(rng),
                        step.theta + 0.004 * step.x + 0.002 * noise(rng));
      odom = geometry::Compose(odom, noisy);
    }
    sensor::LaserScan scan = world.Scan(sim.truth[i], 361, M_PI * 1.5, 15.0);
    for (float& r : scan.ranges) {
      if (std::isfinite(r)) r += static_cast<float>(range_noise(rng));
    }
    scan.stamp = 100.0 + 0.1 * static_cast<double>(i);
    scan.has_odometry = true;
    scan.odometry = odom;
    sim.scans.push_back(scan);
    sim.odometry.push_back(odom);
  }
  return sim;
}

double MaxError(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    // Both start at the same pose: compare in the frame of the first pose.
    const Pose2 e = geometry::Between(estimate.front(), estimate[i]);
    const Pose2 t = geometry::Between(truth.front(), truth[i]);
    worst = std::max(worst, (e.translation() - t.translation()).norm());
  }
  return worst;
}

// Mission 0 of the two-session tests: the ring mapped from Simulate(42), and its keyframe
// scans. Mapped once for the whole test binary.
struct FirstMission {
  Simulation sim;
  std::unique_ptr<LaserSlam> slam;
  std::map<pose_graph::NodeId, sensor::LaserScan> scans;
};
const FirstMission& MappedFirstMission() {
  static const FirstMission mission = [] {
    FirstMission m;
    m.sim = Simulate(42);
    m.slam = std::make_unique<LaserSlam>(LaserSlamOptions{}, 0);
    for (const auto& scan : m.sim.scans) {
      if (!m.slam->AddScan(scan).accepted) throw std::runtime_error("mission 0 refused a scan");
    }
    m.slam->Finish();
    for (const auto& [id, keyframe] : m.slam->keyframes()) m.scans[id] = keyframe.scan;
    return m;
  }();
  return mission;
}

// The largest translation error of a later session's trajectory against its truth `second`, in
// the first mission's frame (the first mission's first true pose is the origin).
double WorstErrorInFirstFrame(const LaserSlam& session, const Simulation& first, const Simulation& second) {
  double worst = 0.0;
  const auto trajectory = session.Trajectory();
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Pose2 truth = geometry::Between(first.truth.front(), second.truth[i]);
    worst = std::max(worst, (trajectory[i].second.translation() - truth.translation()).norm());
  }
  return worst;
}

TEST(LaserSlam, ClosesTheLoopAndFollowsTheTruth) {
  const Simulation sim = Simulate();
  LaserSlam slam(LaserSlamOptions{});
  for (const auto& scan : sim.scans) ASSERT_TRUE(slam.AddScan(scan).accepted);
  slam.Finish();
  std::vector<Pose2> estimate;
  for (const auto& [stamp, pose] : slam.Trajectory()) estimate.push_back(pose);
  ASSERT_EQ(estimate.size(), sim.truth.size());
  const double odometry_error = MaxError(sim.odometry, sim.truth);
  const double slam_error = MaxError(estimate, sim.truth);
  EXPECT_GT(odometry_error, 2.0);  // the odometry alone is far off after two laps
  EXPECT_LT(slam_error, 0.08) << "odometry error " << odometry_error;
  EXPECT_GT(slam.stats().loop_closures, 5u);
  EXPECT_GT(slam.graph().NumLoopClosures(), 5u);
  EXPECT_EQ(slam.stats().keyframes, slam.graph().nodes().size());
  // map → odom takes the last odometry, metres off, to the true last pose (within the SLAM error).
  const Pose2 last = geometry::Compose(slam.MapToOdom(), sim.odometry.back());
  // (Both compared in the frame of their first pose, as MaxError does.)
  const Pose2 true_last = geometry::Between(sim.truth.front(), sim.truth.back());
  const Pose2 odometry_last = geometry::Between(sim.odometry.front(), sim.odometry.back());
  EXPECT_GT((odometry_last.translation() - true_last.translation()).norm(), 0.5);
  EXPECT_LT((geometry::Between(estimate.front(), last).translation() - true_last.translation()).norm(), 0.08);
}

// Loop windows wide enough (3.5 m, 0.3 rad) to hold the office's 3 m pillar period: matches one
// period off score about as well as the true one. The uniqueness test refuses some
// (loop_matches_ambiguous); those that pass and disagree with the graph are dropped after
// optimizing (loop_outlier_chi2). Without that check, the wrong closures bend the map by half a
// metre (measured: 0.57 m against 0.06 m).
TEST(LaserSlam, WrongLoopClosuresInARepeatingCorridorAreRefusedOrDropped) {
  const Simulation sim = Simulate();
  const auto run = [&](double outlier_chi2, LaserSlamStats* stats) {
    LaserSlamOptions options;
    options.loop_min_window_linear = 3.5;
    options.loop_min_window_angular = 0.3;
    options.loop_outlier_chi2 = outlier_chi2;
    LaserSlam slam(options);
    for (const auto& scan : sim.scans) EXPECT_TRUE(slam.AddScan(scan).accepted);
    slam.Finish();
    *stats = slam.stats();
    std::vector<Pose2> estimate;
    for (const auto& [stamp, pose] : slam.Trajectory()) estimate.push_back(pose);
    return MaxError(estimate, sim.truth);
  };
  LaserSlamStats checked, unchecked;
  const double error = run(25.0, &checked);
  const double error_unchecked = run(0.0, &unchecked);
  EXPECT_GT(checked.loop_matches_ambiguous, 0u);
  EXPECT_GT(checked.loop_closures_rejected, 0u);
  EXPECT_EQ(unchecked.loop_closures_rejected, 0u);
  EXPECT_LT(error, 0.08);
  EXPECT_GT(error_unchecked, 3.0 * error) << "the wrong closures should show without the χ² check";
}

// Releasing the loop-closure matchers mid-run frees them all; the search then builds the ones it
// needs again, and the run ends exactly as one that kept them (a submap's field is drawn from
// points fixed when it closed).
TEST(LaserSlam, ReleasedMatchersAreRebuiltAndTheRunIsUnchanged) {
  const Simulation sim = Simulate();
  LaserSlam kept(LaserSlamOptions{}), released(LaserSlamOptions{});
  const size_t half = sim.scans.size() / 2;
  size_t built_before_release = 0;
  for (size_t i = 0; i < sim.scans.size(); ++i) {
    ASSERT_TRUE(kept.AddScan(sim.scans[i]).accepted);
    ASSERT_TRUE(released.AddScan(sim.scans[i]).accepted);
    if (i + 1 == half) {
      ASSERT_GT(released.NumCachedMatchers(), 0u) << "the first lap should have tried loop closures";
      built_before_release = released.stats().matchers_built;
      released.ReleaseMatchers();
      EXPECT_EQ(released.NumCachedMatchers(), 0u);
    }
  }
  kept.Finish();
  released.Finish();
  EXPECT_GT(released.stats().matchers_built, kept.stats().matchers_built) << "some were built again";
  EXPECT_GT(released.stats().matchers_built, built_before_release);
  EXPECT_EQ(released.stats().loop_closures, kept.stats().loop_closures);
  ASSERT_EQ(released.graph().nodes().size(), kept.graph().nodes().size());
  for (const auto& [id, node] : kept.graph().nodes()) {
    EXPECT_EQ(released.graph().node(id).pose.vector(), node.pose.vector()) << id;
  }
}

// The solves during a run stop early (running_function_tolerance); Finish() still ends at the
// optimum of the tight tolerance: solving its graph again moves no node.
TEST(LaserSlam, TheFinalOptimizationReachesTheOptimumTheRunningOnesStopShortOf) {
  const Simulation sim = Simulate();
  const auto largest_move = [](const pose_graph::PoseGraph& graph, const pose_graph::OptimizerOptions& optimizer) {
    pose_graph::PoseGraph solved = graph;
    pose_graph::Optimize(optimizer, &solved);
    double largest = 0.0;
    for (const auto& [id, node] : graph.nodes()) {
      largest = std::max(largest, (solved.node(id).pose.translation() - node.pose.translation()).norm());
    }
    return largest;
  };
  for (const bool final_optimization : {false, true}) {
    LaserSlamOptions options;
    options.running_function_tolerance = 0.5;  // one step or so per running solve
    options.optimize_every_loops = 1;
    options.final_optimization = final_optimization;
    LaserSlam slam(options);
    for (const auto& scan : sim.scans) ASSERT_TRUE(slam.AddScan(scan).accepted);
    slam.Finish();
    ASSERT_GT(slam.stats().optimizations, 2u);
    const double moved = largest_move(slam.graph(), options.optimizer);
    if (final_optimization) {
      EXPECT_LT(moved, 1e-4) << "the final optimization stopped short of the optimum";
    } else {
      EXPECT_GT(moved, 1e-3) << "the running solves were not loose: the test shows nothing";
    }
  }
}

// A second mission on the map of the first (lifelong use): it starts 0.5 m and 5° off the first
// mission's start, relocalizes against the loaded submaps, and then follows the truth in the
// first mission's frame; without relocalization it stays a separate, offset component.
TEST(LaserSlam, ASecondSessionRelocalizesAgainstTheFirst) {
  const FirstMission& m0 = MappedFirstMission();
  const Simulation& first = m0.sim;
  const LaserSlam& mission0 = *m0.slam;
  const auto& scans = m0.scans;

  const Simulation second = Simulate(7);  // the same route, other odometry noise
  const Pose2 start_guess(0.4, -0.3, 0.08);
  for (bool relocalize : {true, false}) {
    LaserSlamOptions options;
    options.relocalization = relocalize;
    LaserSlam mission1(options, 1);
    mission1.LoadPrior(mission0.graph(), scans, start_guess);
    EXPECT_FALSE(mission1.ConnectedToPrior());
    for (const auto& scan : second.scans) ASSERT_TRUE(mission1.AddScan(scan).accepted);
    mission1.Finish();
    EXPECT_EQ(mission1.ConnectedToPrior(), relocalize);
    // The prior's nodes are all there, the new ones come after them, in session 1.
    EXPECT_GT(mission1.graph().nodes().size(), mission0.graph().nodes().size());
    EXPECT_EQ(mission1.graph().nodes().rbegin()->second.session, 1);
    ASSERT_EQ(mission1.Trajectory().size(), second.truth.size());
    const double worst = WorstErrorInFirstFrame(mission1, first, second);
    if (relocalize) {
      EXPECT_LT(worst, 0.1) << "relocalized, yet off the first mission's map";
    } else {
      EXPECT_GT(worst, 0.3) << "without relocalization the session keeps the start guess's offset";
    }
  }
  LaserSlam started(LaserSlamOptions{}, 0);  // a prior comes before the first scan, or not at all
  ASSERT_TRUE(started.AddScan(first.scans.front()).accepted);
  EXPECT_THROW(started.LoadPrior(mission0.graph(), scans, Pose2()), std::logic_error);
}

// freeze_prior: once the second session is tied in, its optimizations move only its own nodes;
// every node of the loaded map keeps its pose exactly. Without it the same closures bend the map.
TEST(LaserSlam, AFrozenPriorKeepsEveryLoadedPoseWhileTheSessionLocalizesAgainstIt) {
  const FirstMission& m0 = MappedFirstMission();
  const LaserSlam& mission0 = *m0.slam;

  const Simulation second = Simulate(7);
  for (bool freeze : {true, false}) {
    LaserSlamOptions options;
    options.freeze_prior = freeze;
    LaserSlam mission1(options, 1);
    mission1.LoadPrior(mission0.graph(), m0.scans, Pose2(0.4, -0.3, 0.08));
    for (const auto& scan : second.scans) ASSERT_TRUE(mission1.AddScan(scan).accepted);
    mission1.Finish();
    ASSERT_TRUE(mission1.ConnectedToPrior());
    ASSERT_GT(mission1.stats().loop_closures, 10u);
    double moved = 0.0;
    for (const auto& [id, node] : mission0.graph().nodes()) {
      const pose_graph::Node& now = mission1.graph().node(id);
      moved = std::max(moved, (now.pose.translation() - node.pose.translation()).norm() +
                                  std::abs(geometry::NormalizeAngle(now.pose.theta - node.pose.theta)));
      EXPECT_EQ(now.fixed, node.fixed) << "the store's gauge flags are its own";
    }
    EXPECT_LT(WorstErrorInFirstFrame(mission1, m0.sim, second), 0.1)
        << (freeze ? "frozen" : "free") << " prior: the session is off the map";
    if (freeze) {
      EXPECT_EQ(moved, 0.0) << "a frozen prior moved";
    } else {
      EXPECT_GT(moved, 1e-4) << "the closures of a second session should bend a free prior a little";
    }
  }
}

// A mission on a stored map whose every scan is refused (a wrong TF, a dead laser) maps nothing,
// and its optimizations, the final one included, leave the loaded map as it was saved, even where
// the stored graph is not at its optimum (here an edge 0.3 m at odds with the rest).
TEST(LaserSlam, AMissionThatMapsNothingLeavesTheStoredMapAsItWas) {
  const FirstMission& m0 = MappedFirstMission();
  pose_graph::PoseGraph prior = m0.slam->graph();
  const auto first = prior.nodes().begin(), tenth = std::next(first, 10);
  pose_graph::Edge odd;
  odd.from = first->first;
  odd.to = tenth->first;
  odd.measurement = geometry::Compose(geometry::Between(first->second.pose, tenth->second.pose), Pose2(0.3, 0.0, 0.0));
  odd.information = Eigen::Matrix3d::Identity() * 1e4;
  prior.AddEdge(odd);
  LaserSlam mission(LaserSlamOptions{}, 1);
  mission.LoadPrior(prior, m0.scans, Pose2());
  sensor::LaserScan refused = m0.sim.scans.front();
  refused.has_odometry = false;
  EXPECT_FALSE(mission.AddScan(refused).accepted);
  mission.Optimize();
  mission.Finish();
  double moved = 0.0;
  for (const auto& [id, node] : prior.nodes()) {
    moved = std::max(moved, (mission.graph().node(id).pose.translation() - node.pose.translation()).norm());
  }
  EXPECT_EQ(moved, 0.0) << "the stored map moved in a mission that mapped nothing";
  // The same graph optimized on its own does move: the test would see a change.
  pose_graph::PoseGraph optimized = prior;
  pose_graph::Optimize(LaserSlamOptions{}.optimizer, &optimized);
  EXPECT_GT((optimized.node(tenth->first).pose.translation() - tenth->second.pose.translation()).norm(), 0.01);
}

// Missions on a reduced store (store/snapshot_reduction.h): each mission relocalizes against the
// one-node-per-place graph the last one left, follows the truth without bending that map, and
// leaves a graph no larger than a few nodes beyond the first mission's places (55 of 429 here,
// the same after every mission).
TEST(LaserSlam, MissionsOnAReducedMapRelocalizeAndTheGraphStaysBounded) {
  store::MapSnapshot snapshot;
  std::vector<size_t> sizes;
  for (int32_t session = 0; session < 3; ++session) {
    const Simulation run = Simulate(42 + static_cast<unsigned>(session));
    LaserSlam mission(LaserSlamOptions{}, session);
    // The first mission defines the frame; later ones start off the dock.
    mission.LoadPrior(snapshot.graph, snapshot.scans, session == 0 ? Pose2() : Pose2(0.3, -0.2, 0.05));
    for (const auto& scan : run.scans) ASSERT_TRUE(mission.AddScan(scan).accepted);
    mission.Finish();
    if (session > 0) {
      // (Session 0 has no prior: ConnectedToPrior() is true by definition there.)
      EXPECT_TRUE(mission.ConnectedToPrior()) << "session " << session;
      const auto& edges = mission.graph().edges();
      EXPECT_TRUE(std::any_of(edges.begin(), edges.end(), [&](const pose_graph::Edge& e) {
        return e.type == pose_graph::EdgeType::kLoopClosure &&
               (mission.graph().node(e.from).session != session) != (mission.graph().node(e.to).session != session);
      })) << "no loop closure between session " << session << " and the earlier ones";
      double worst = 0.0;
      const auto trajectory = mission.Trajectory();
      for (size_t i = 0; i < trajectory.size(); ++i) {
        const Pose2 truth = geometry::Between(run.truth.front(), run.truth[i]);  // the first mission's frame
        worst = std::max(worst, (trajectory[i].second.translation() - truth.translation()).norm());
      }
      double prior_worst = 0.0;
      for (const auto& [id, node] : mission.graph().nodes()) {
        if (node.session == session) continue;
        const size_t i = static_cast<size_t>(std::lround((node.stamp - 100.0) / 0.1));
        const Pose2 truth = geometry::Between(run.truth.front(), run.truth[i]);
        prior_worst = std::max(prior_worst, (node.pose.translation() - truth.translation()).norm());
      }
      EXPECT_LT(worst, 0.1) << "session " << session << " is off the reduced map";
      EXPECT_LT(prior_worst, 0.1) << "session " << session << " bent the reduced map";
    }
    snapshot.graph = mission.graph();
    snapshot.scans.clear();
    for (const auto& [id, keyframe] : mission.keyframes()) snapshot.scans.emplace(id, keyframe.scan);
    const size_t full = snapshot.graph.nodes().size();
    store::ReduceSnapshot({}, &snapshot);
    EXPECT_LT(snapshot.graph.nodes().size(), full);
    EXPECT_EQ(snapshot.scans.size(), snapshot.graph.nodes().size());
    sizes.push_back(snapshot.graph.nodes().size());
  }
  // The same ring each time: later missions add few places (other headings at the corners).
  EXPECT_LE(sizes[2], sizes[0] + sizes[0] / 5);
  EXPECT_LE(sizes[2], sizes[1] + 5);
}

// An earlier mission that never relocalized is an island at the same place; a new mission must
// tie to the first mission's map (its gauge), not to the island.
TEST(LaserSlam, ANewSessionTiesToTheMapNotToAnIsland) {
  const Simulation run = Simulate(42);
  const size_t half = run.scans.size() / 2;  // one lap
  const std::vector<sensor::LaserScan> lap(run.scans.begin(), run.scans.begin() + static_cast<long>(half));
  LaserSlam mission0(LaserSlamOptions{}, 0);
  for (const auto& scan : lap) mission0.AddScan(scan);
  mission0.Finish();
  std::map<pose_graph::NodeId, sensor::LaserScan> scans;
  for (const auto& [id, keyframe] : mission0.keyframes()) scans[id] = keyframe.scan;
  LaserSlamOptions no_reloc;
  no_reloc.relocalization = false;
  // Started 1 m behind the dock, where the new mission will think it starts too: the island's
  // submaps are the nearest to it, the map's lie 1 m further.
  LaserSlam island(no_reloc, 1);
  island.LoadPrior(mission0.graph(), scans, Pose2(-1.0, 0.0, 0.0));
  for (const auto& scan : lap) island.AddScan(scan);
  island.Finish();
  ASSERT_FALSE(island.ConnectedToPrior());
  for (const auto& [id, keyframe] : island.keyframes()) scans[id] = keyframe.scan;
  const pose_graph::NodeId island_first = static_cast<pose_graph::NodeId>(mission0.graph().nodes().size());
  const pose_graph::NodeId new_first = static_cast<pose_graph::NodeId>(island.graph().nodes().size());

  LaserSlamOptions one_candidate;
  one_candidate.reloc_max_candidates = 1;  // only the nearest submap is tried: it must be the map's
  LaserSlam mission2(one_candidate, 2);
  mission2.LoadPrior(island.graph(), scans, Pose2(-1.0, 0.0, 0.0));
  for (const auto& scan : lap) mission2.AddScan(scan);
  mission2.Finish();
  ASSERT_TRUE(mission2.ConnectedToPrior());
  size_t to_map = 0, to_island = 0;
  for (const auto& e : mission2.graph().edges()) {
    if (e.type != pose_graph::EdgeType::kLoopClosure || (e.from >= new_first) == (e.to >= new_first)) continue;
    const pose_graph::NodeId old_end = e.from >= new_first ? e.to : e.from;
    (old_end < island_first ? to_map : to_island) += 1;
  }
  EXPECT_GT(to_map, 0u);
  EXPECT_EQ(to_island, 0u) << "the new mission closed loops with the island";

  // With merge_islands, once tied to the map the mission also ties the island, which moves onto
  // the map (it started 1 m off) and gives up its gauge; the map's gauge holds both.
  one_candidate.merge_islands = true;
  LaserSlam mission3(one_candidate, 2);
  mission3.LoadPrior(island.graph(), scans, Pose2(-1.0, 0.0, 0.0));
  for (const auto& scan : lap) mission3.AddScan(scan);
  mission3.Finish();
  ASSERT_TRUE(mission3.ConnectedToPrior());
  const auto tied = pose_graph::ComponentOf(mission3.graph(), 0);
  EXPECT_TRUE(tied.count(island_first)) << "the island was not merged";
  EXPECT_FALSE(mission3.graph().node(island_first).fixed);
  EXPECT_TRUE(mission3.graph().node(0).fixed);
  double island_before = 0.0, island_after = 0.0;
  for (pose_graph::NodeId id = island_first; id < new_first; ++id) {
    const size_t i = static_cast<size_t>(std::lround((island.graph().node(id).stamp - 100.0) / 0.1));
    const Pose2 truth = geometry::Between(run.truth.front(), run.truth[i]);
    island_before = std::max(island_before, (island.graph().node(id).pose.translation() - truth.translation()).norm());
    island_after = std::max(island_after, (mission3.graph().node(id).pose.translation() - truth.translation()).norm());
  }
  EXPECT_GT(island_before, 0.5);
  EXPECT_LT(island_after, 0.15) << "the merged island is not on the map";
}

// A store of two buildings (lifelong_missions puts each log 2 km from the others): the first
// mission maps building A, the second building B (nothing of A near it: its own component, a
// younger gauge). A third mission in B must tie to B's map, the oldest one near it — not give
// up because the store's oldest gauge lies in A.
TEST(LaserSlam, AMissionInASecondBuildingTiesToThatBuildingsMap) {
  const Simulation run = Simulate(42);
  const size_t half = run.scans.size() / 2;  // one lap
  const std::vector<sensor::LaserScan> lap(run.scans.begin(), run.scans.begin() + static_cast<long>(half));
  std::map<pose_graph::NodeId, sensor::LaserScan> scans;
  auto keep_scans = [&](const LaserSlam& slam) {
    for (const auto& [id, keyframe] : slam.keyframes()) scans[id] = keyframe.scan;
  };
  LaserSlam building_a(LaserSlamOptions{}, 0);
  for (const auto& scan : lap) building_a.AddScan(scan);
  building_a.Finish();
  keep_scans(building_a);
  const Pose2 dock_b(2000.0, 0.0, 0.0);
  LaserSlam building_b(LaserSlamOptions{}, 1);
  building_b.LoadPrior(building_a.graph(), scans, dock_b);
  for (const auto& scan : lap) building_b.AddScan(scan);
  building_b.Finish();
  ASSERT_FALSE(building_b.ConnectedToPrior());  // nothing of A within reach: B's first map
  keep_scans(building_b);
  LaserSlam again_b(LaserSlamOptions{}, 2);
  again_b.LoadPrior(building_b.graph(), scans, geometry::Compose(dock_b, Pose2(0.3, -0.2, 0.05)));
  for (const auto& scan : lap) again_b.AddScan(scan);
  again_b.Finish();
  EXPECT_TRUE(again_b.ConnectedToPrior());
  double worst = 0.0;
  const auto trajectory = again_b.Trajectory();
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const Pose2 truth = geometry::Compose(dock_b, geometry::Between(run.truth.front(), run.truth[i]));
    worst = std::max(worst, (trajectory[i].second.translation() - truth.translation()).norm());
  }
  EXPECT_LT(worst, 0.1) << "not on building B's map";
}

// A mission's result depends on its scans and the map it ties to, not on the node ids the store
// happens to hold: the same lap without relocalization on two stores whose ids differ by one
// (loop queries run on every 2nd keyframe) gives the same trajectory to the last bit. (With the
// queries scheduled by id, the second run closed other loops and ended elsewhere.)
TEST(LaserSlam, AMissionDoesNotDependOnTheStoresNodeIds) {
  const Simulation run = Simulate(42);
  LaserSlam mission0(LaserSlamOptions{}, 0);
  for (const auto& scan : run.scans) mission0.AddScan(scan);
  mission0.Finish();
  std::map<pose_graph::NodeId, sensor::LaserScan> scans;
  for (const auto& [id, keyframe] : mission0.keyframes()) scans[id] = keyframe.scan;
  pose_graph::PoseGraph shifted = mission0.graph();
  pose_graph::Node extra;  // a lone node of an old session: one more id, nothing else
  extra.id = shifted.nodes().rbegin()->first + 1;
  extra.pose = Pose2(500.0, 0.0, 0.0);
  extra.fixed = true;
  shifted.AddNode(extra);

  LaserSlamOptions options;
  options.relocalization = false;
  ASSERT_EQ(options.loop_query_every, 2);
  const Simulation second = Simulate(7);
  std::vector<std::vector<std::pair<double, Pose2>>> trajectories;
  for (const pose_graph::PoseGraph* prior : std::vector<const pose_graph::PoseGraph*>{&mission0.graph(), &shifted}) {
    LaserSlam island(options, 1);
    island.LoadPrior(*prior, scans, Pose2());
    for (const auto& scan : second.scans) island.AddScan(scan);
    island.Finish();
    EXPECT_GT(island.stats().loop_closures, 5u);
    trajectories.push_back(island.Trajectory());
  }
  ASSERT_EQ(trajectories[0].size(), trajectories[1].size());
  double worst = 0.0;
  for (size_t i = 0; i < trajectories[0].size(); ++i) {
    const Pose2 d = geometry::Between(trajectories[0][i].second, trajectories[1][i].second);
    worst = std::max({worst, d.translation().norm(), std::abs(d.theta)});
  }
  EXPECT_EQ(worst, 0.0);
}

// The simulation with an odometry glitch (0.2 m, 0.5 rad) before scan 60, on the first straight
// 6 m in: the odometry from there on is the old one with the slip inserted.
Simulation SimulateWithGlitch() {
  Simulation sim = Simulate(42);
  const size_t glitch = 60;
  const Pose2 slip(0.0, 0.2, 0.5);
  for (size_t i = glitch; i < sim.scans.size(); ++i) {
    const Pose2 since = geometry::Between(sim.odometry[glitch - 1], sim.odometry[i]);
    sim.scans[i].odometry = geometry::Compose(geometry::Compose(sim.odometry[glitch - 1], slip), since);
  }
  return sim;
}

// An odometry glitch between two scans (here 0.5 rad and 0.2 m; a mission on the ACES log met
// one of 0.25 rad) is more than the local window and than the Ceres refinement recovers alone.
// Searched again in the wider recovery window, the match keeps the heading; without that search
// the glitch stays in it, and no loop closure is there to undo it.
TEST(LaserSlam, ALocalMatchRecoversFromAnOdometryGlitch) {
  const Simulation sim = SimulateWithGlitch();
  const size_t end = 150;  // well before the loop closes
  auto heading_error = [&](const LaserSlamOptions& options) {
    LaserSlam slam(options);
    for (size_t i = 0; i < end; ++i) slam.AddScan(sim.scans[i]);
    const auto trajectory = slam.Trajectory();
    EXPECT_EQ(trajectory.size(), end);
    double worst = 0.0;
    for (size_t i = 0; i < trajectory.size(); ++i) {
      worst = std::max(worst, std::abs(geometry::NormalizeAngle(trajectory[i].second.theta - sim.truth[i].theta)));
    }
    return std::make_pair(worst, slam.stats().local_match_failures);
  };
  LaserSlamOptions options;
  options.loop_closure = false;
  options.local_recovery_window_angular = 0.6;
  const auto [recovered, failures] = heading_error(options);
  EXPECT_LT(recovered, 0.03);
  EXPECT_EQ(failures, 0u);
  options.local_recovery_window_angular = options.local_window_angular;  // no wider: no second search
  options.local_recovery_window_linear = options.local_window_linear;
  const auto [kept, failures_without] = heading_error(options);
  EXPECT_GT(kept, 0.2);
  EXPECT_GE(failures_without, 1u);
}

// The edge into a keyframe is a scan-match edge exactly when every scan since the previous
// keyframe matched, the keyframe's own scan included; else it is an odometry edge. The glitch
// (no recovery search) makes unmatched scans, one of which turns more than keyframe_angle and so
// makes a keyframe itself.
TEST(LaserSlam, AKeyframeEdgeIsAScanMatchOnlyIfEveryScanIntoItMatched) {
  const Simulation sim = SimulateWithGlitch();
  LaserSlamOptions options;
  options.loop_closure = false;
  options.local_recovery_window_angular = options.local_window_angular;
  options.local_recovery_window_linear = options.local_window_linear;
  LaserSlam slam(options);
  bool all_matched = true;
  size_t unmatched_keyframes = 0, scan_match_edges = 0, odometry_edges = 0;
  for (size_t i = 0; i < 150; ++i) {
    const AddScanResult result = slam.AddScan(sim.scans[i]);
    ASSERT_TRUE(result.accepted);
    all_matched = all_matched && result.matched;
    if (!result.keyframe) continue;
    if (i == 0) {  // the first keyframe: no edge into it
      all_matched = true;
      continue;
    }
    unmatched_keyframes += !result.matched;
    const pose_graph::NodeId id = slam.graph().nodes().rbegin()->first;
    const pose_graph::Edge& edge = slam.graph().edges().back();
    ASSERT_EQ(edge.to, id) << "scan " << i;
    EXPECT_EQ(edge.type, all_matched ? pose_graph::EdgeType::kScanMatch : pose_graph::EdgeType::kOdometry) << "scan " << i;
    (edge.type == pose_graph::EdgeType::kScanMatch ? scan_match_edges : odometry_edges) += 1;
    all_matched = true;
  }
  EXPECT_GE(unmatched_keyframes, 1u) << "the glitch should make a keyframe of an unmatched scan";
  EXPECT_GE(odometry_edges, 1u);
  EXPECT_GE(scan_match_edges, 10u);
}

TEST(LaserSlam, RefusesBadInputWithAReason) {
  const Simulation sim = Simulate();
  LaserSlam slam(LaserSlamOptions{});
  ASSERT_TRUE(slam.AddScan(sim.scans[0]).accepted);
  sensor::LaserScan empty = sim.scans[1];
  empty.ranges.clear();
  const AddScanResult empty_result = slam.AddScan(empty);
  EXPECT_FALSE(empty_result.accepted);
  EXPECT_NE(empty_result.reason.find("empty"), std::string::npos) << empty_result.reason;
  sensor::LaserScan nan = sim.scans[1];
  for (float& r : nan.ranges) r = std::numeric_limits<float>::quiet_NaN();
  const AddScanResult nan_result = slam.AddScan(nan);
  EXPECT_FALSE(nan_result.accepted);
  EXPECT_FALSE(nan_result.reason.empty());
  sensor::LaserScan no_odometry = sim.scans[1];
  no_odometry.has_odometry = false;
  const AddScanResult no_odometry_result = slam.AddScan(no_odometry);
  EXPECT_FALSE(no_odometry_result.accepted);
  EXPECT_NE(no_odometry_result.reason.find("odometry"), std::string::npos) << no_odometry_result.reason;
  // A pose that is not finite, of the odometry or of the laser on the robot: refused, and the
  // run goes on (one NaN prediction would carry into every later pose).
  sensor::LaserScan nan_odometry = sim.scans[1];
  nan_odometry.odometry.x = std::numeric_limits<double>::quiet_NaN();
  const AddScanResult nan_odometry_result = slam.AddScan(nan_odometry);
  EXPECT_FALSE(nan_odometry_result.accepted);
  EXPECT_NE(nan_odometry_result.reason.find("odometry pose not finite"), std::string::npos) << nan_odometry_result.reason;
  sensor::LaserScan inf_mount = sim.scans[1];
  inf_mount.sensor_pose.theta = std::numeric_limits<double>::infinity();
  const AddScanResult inf_mount_result = slam.AddScan(inf_mount);
  EXPECT_FALSE(inf_mount_result.accepted);
  EXPECT_NE(inf_mount_result.reason.find("laser pose"), std::string::npos) << inf_mount_result.reason;
  // 5 s back, and odometry 2 m from the last scan's (a bag played again from its start).
  sensor::LaserScan backwards = sim.scans[1];
  backwards.stamp = sim.scans[0].stamp - 5.0;
  backwards.odometry = geometry::Compose(sim.scans[0].odometry, Pose2(2.0, 0.0, 0.0));
  const AddScanResult back_result = slam.AddScan(backwards);
  EXPECT_FALSE(back_result.accepted);
  EXPECT_NE(back_result.reason.find("backwards"), std::string::npos);
  EXPECT_NE(back_result.reason.find("odometry moved 2.0"), std::string::npos) << back_result.reason;
  // Some ranges NaN or Inf among good ones: accepted, the bad beams ignored.
  sensor::LaserScan partly = sim.scans[1];
  for (size_t i = 0; i < partly.ranges.size(); i += 3) partly.ranges[i] = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 1; i < partly.ranges.size(); i += 5) partly.ranges[i] = -std::numeric_limits<float>::infinity();
  EXPECT_TRUE(slam.AddScan(partly).accepted);
  EXPECT_TRUE(slam.Trajectory().back().second.translation().allFinite());
  EXPECT_EQ(slam.stats().skipped, 6u);
  EXPECT_EQ(slam.Trajectory().size(), 2u);
  // A log's own step back (the Intel log has 631, up to 0.9 s) is within max_time_jitter (1 s) of
  // the newest stamp and taken; 1.5 s back is not.
  ASSERT_DOUBLE_EQ(LaserSlamOptions().max_time_jitter, 1.0);
  sensor::LaserScan jitter = sim.scans[2];
  jitter.stamp = partly.stamp - 0.9;
  EXPECT_TRUE(slam.AddScan(jitter).accepted);
  sensor::LaserScan too_far = sim.scans[3];
  too_far.stamp = partly.stamp - 1.5;
  too_far.odometry = geometry::Compose(sim.scans[2].odometry, Pose2(0.0, 0.0, 0.5));  // beyond 0.35 rad
  const AddScanResult far_result = slam.AddScan(too_far);
  EXPECT_FALSE(far_result.accepted);
  EXPECT_NE(far_result.reason.find("backwards"), std::string::npos) << far_result.reason;
  EXPECT_EQ(slam.stats().skipped, 7u);
  EXPECT_EQ(slam.Trajectory().size(), 3u);
}

// The clock steps back 100 s mid-run (an NTP step on a robot) while odometry goes on: every scan
// is taken and the run is the one without the step, pose for pose; the step is reported once. A
// stamp further back than max_time_jitter from the new clock is then judged from it.
TEST(LaserSlam, AClockThatStepsBackWhileOdometryGoesOnLeavesTheRunAsItWas) {
  const Simulation sim = Simulate();
  const size_t step = 120, end = 250;
  LaserSlam plain(LaserSlamOptions{}), stepped(LaserSlamOptions{});
  size_t reported = 0;
  for (size_t i = 0; i < end; ++i) {
    ASSERT_TRUE(plain.AddScan(sim.scans[i]).accepted) << "scan " << i;
    sensor::LaserScan scan = sim.scans[i];
    if (i >= step) scan.stamp -= 100.0;
    const AddScanResult result = stepped.AddScan(scan);
    ASSERT_TRUE(result.accepted) << "scan " << i << ": " << result.reason;
    if (result.clock_stepped_back > 0.0) {
      ++reported;
      EXPECT_EQ(i, step);
      EXPECT_NEAR(result.clock_stepped_back, 100.0 - 0.1, 1e-6);
    }
  }
  EXPECT_EQ(reported, 1u);
  EXPECT_EQ(stepped.stats().clock_steps_back, 1u);
  ASSERT_EQ(stepped.graph().nodes().size(), plain.graph().nodes().size());
  ASSERT_GT(plain.graph().nodes().size(), 20u);
  for (const auto& [id, node] : plain.graph().nodes()) {
    const Pose2& other = stepped.graph().node(id).pose;
    EXPECT_NEAR(other.x, node.pose.x, 1e-9) << "node " << id;
    EXPECT_NEAR(other.y, node.pose.y, 1e-9) << "node " << id;
    EXPECT_NEAR(other.theta, node.pose.theta, 1e-9) << "node " << id;
  }
  // The old clock is now 100 s ahead: a scan stamped there and then one 1.5 s before it, with a
  // jump in odometry, is refused against the newest stamp, the old clock's.
  sensor::LaserScan ahead = sim.scans[end];
  ASSERT_TRUE(stepped.AddScan(ahead).accepted);
  sensor::LaserScan behind = sim.scans[end + 1];
  behind.stamp = ahead.stamp - 1.5;
  behind.odometry = geometry::Compose(ahead.odometry, Pose2(1.0, 0.0, 0.0));
  EXPECT_FALSE(stepped.AddScan(behind).accepted);
  // Under simulated time (slam_graph_node with /use_sim_time) the same step is a bag played
  // again: refused, and the time reference stays.
  LaserSlamOptions simulated;
  simulated.take_clock_steps = false;
  LaserSlam replay(simulated);
  for (size_t i = 0; i < step; ++i) ASSERT_TRUE(replay.AddScan(sim.scans[i]).accepted);
  sensor::LaserScan again = sim.scans[step];
  again.stamp -= 100.0;
  const AddScanResult refused = replay.AddScan(again);
  EXPECT_FALSE(refused.accepted);
  EXPECT_NE(refused.reason.find("a bag played again"), std::string::npos) << refused.reason;
  EXPECT_EQ(replay.stats().clock_steps_back, 0u);
  EXPECT_TRUE(replay.AddScan(sim.scans[step]).accepted);
  // A step-back scan with too few returns is skipped and moves no time reference.
  LaserSlam sparse(LaserSlamOptions{});
  for (size_t i = 0; i < step; ++i) ASSERT_TRUE(sparse.AddScan(sim.scans[i]).accepted);
  sensor::LaserScan few = sim.scans[step];
  few.stamp -= 100.0;
  few.ranges.assign(few.ranges.size(), std::numeric_limits<float>::quiet_NaN());
  few.ranges[0] = 2.0f;
  const AddScanResult skipped = sparse.AddScan(few);
  EXPECT_FALSE(skipped.accepted);
  EXPECT_NE(skipped.reason.find("valid returns"), std::string::npos) << skipped.reason;
  EXPECT_EQ(skipped.clock_stepped_back, 0.0);
  EXPECT_EQ(sparse.stats().clock_steps_back, 0u);
  sensor::LaserScan on_old_clock = sim.scans[step + 1];
  on_old_clock.stamp = sim.scans[step - 1].stamp - 0.5;  // within the jitter of the old clock
  EXPECT_TRUE(sparse.AddScan(on_old_clock).accepted);
}

}  // namespace
}  // namespace slam
}  // namespace lifelong_mapping
