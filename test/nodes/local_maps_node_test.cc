// rostest of local_maps_node on a real bag (through slam_graph_node): /map's occupied cells lie
// under the keyframe scans' returns at the graph poses; the local maps come back losslessly from
// ~get_local_maps; ~remove_local_maps changes /map to exactly the render of the maps left; bad
// requests (empty lists, unknown or repeated ids) get a clear error and change nothing.
#include <gtest/gtest.h>
#include <lifelong_mapping/GetLocalMaps.h>
#include <lifelong_mapping/PoseGraph.h>
#include <lifelong_mapping/RemoveLocalMaps.h>
#include <lifelong_mapping/RenderLocalMaps.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <vector>

#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "lifelong_mapping_ros/conversions.h"

#include "node_test.h"

namespace conv = lifelong_mapping::ros_conversions;

namespace {

using lifelong_mapping::testing_nodes::WaitFor;

struct Observed {
  std::mutex mutex;
  lifelong_mapping::PoseGraph graph;
  ros::WallTime last_graph;
  nav_msgs::OccupancyGrid map;
  std::atomic<size_t> maps{0};  // /map messages so far (also read without the mutex)
  std::map<double, sensor_msgs::LaserScan> scans;  // by stamp
};
Observed observed;

size_t OccupiedCells(const nav_msgs::OccupancyGrid& grid) {
  return static_cast<size_t>(std::count(grid.data.begin(), grid.data.end(), 100));
}

// Whether a map-frame point is within one cell of an occupied cell of the grid.
bool NearOccupied(const nav_msgs::OccupancyGrid& grid, double x, double y) {
  const int c = static_cast<int>(std::floor((x - grid.info.origin.position.x) / grid.info.resolution));
  const int r = static_cast<int>(std::floor((y - grid.info.origin.position.y) / grid.info.resolution));
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      const int cc = c + dc, rr = r + dr;
      if (cc < 0 || rr < 0 || cc >= static_cast<int>(grid.info.width) || rr >= static_cast<int>(grid.info.height)) continue;
      if (grid.data[static_cast<size_t>(rr) * grid.info.width + cc] == 100) return true;
    }
  }
  return false;
}

lifelong_mapping::GetLocalMaps::Response GetMaps(bool with_cells, std::vector<int64_t> ids = {}) {
  lifelong_mapping::GetLocalMaps srv;
  srv.request.ids = ids;
  srv.request.with_cells = with_cells;
  EXPECT_TRUE(ros::service::call("local_maps_node/get_local_maps", srv));
  return srv.response;
}

TEST(LocalMapsNode, MapsARealBagAndServesItsLocalMaps) {
  ros::NodeHandle nh;
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener listener(tf_buffer);
  ASSERT_TRUE(ros::service::waitForService("local_maps_node/get_local_maps", ros::Duration(30.0)));

  // The whole bag: at least 150 graph nodes, then no new graph for 5 s.
  ASSERT_TRUE(WaitFor([] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return observed.graph.nodes.size() >= 150 && (ros::WallTime::now() - observed.last_graph).toSec() > 5.0;
  }, 150.0)) << "the SLAM graph did not reach 150 nodes and settle";
  ASSERT_TRUE(WaitFor([] {
    std::lock_guard<std::mutex> l(observed.mutex);
    return observed.maps > 0 && OccupiedCells(observed.map) > 1000;
  }, 10.0)) << "no /map with occupied cells";
  ASSERT_TRUE(lifelong_mapping::testing_nodes::WaitUntilQuiet([] { return observed.maps.load(); }, 2.0, 60.0))
      << "/map is published again and again";  // the last graph's /map has come

  // /map lines up with the scans: returns of the keyframe scans, placed at their graph node's
  // pose and the laser's mounting, fall on (or next to) occupied cells.
  const auto mount = tf_buffer.lookupTransform("base_link", "laser", ros::Time(0), ros::Duration(5.0));
  const lifelong_mapping::geometry::Pose2 laser = conv::FromTransform(mount.transform);
  size_t returns = 0, on_obstacles = 0, keyframe_scans = 0;
  nav_msgs::OccupancyGrid map;
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    map = observed.map;
    for (const auto& node : observed.graph.nodes) {
      auto it = observed.scans.lower_bound(node.stamp.toSec() - 1e-4);
      if (it == observed.scans.end() || std::abs(it->first - node.stamp.toSec()) > 1e-4) continue;
      ++keyframe_scans;
      const auto sensor = lifelong_mapping::geometry::Compose(conv::FromPose2D(node.pose), laser);
      const sensor_msgs::LaserScan& scan = it->second;
      for (size_t i = 0; i < scan.ranges.size(); ++i) {
        const float r = scan.ranges[i];
        if (!std::isfinite(r) || r <= scan.range_min || r >= std::min(scan.range_max, 20.0f)) continue;
        const double a = scan.angle_min + i * scan.angle_increment;
        const Eigen::Vector2d p = sensor * Eigen::Vector2d(r * std::cos(a), r * std::sin(a));
        ++returns;
        on_obstacles += NearOccupied(map, p.x(), p.y());
      }
    }
  }
  ASSERT_GT(keyframe_scans, 100u);
  EXPECT_GT(static_cast<double>(on_obstacles) / returns, 0.9) << on_obstacles << " of " << returns << " returns on obstacles";

  // ~get_local_maps: metadata for all, and cells that decode to the counts the metadata gives.
  auto all = GetMaps(true);
  ASSERT_TRUE(all.success) << all.message;
  ASSERT_GE(all.local_maps.size(), 2u);
  std::vector<lifelong_mapping::local_maps::LocalMap> decoded_maps;
  for (const auto& m : all.local_maps) {
    decoded_maps.push_back(conv::FromLocalMapMsg(m, lifelong_mapping::local_maps::AdaptiveLocalMapsOptions().map));
    const auto& decoded = decoded_maps.back();
    EXPECT_EQ(decoded.id(), m.id);
    EXPECT_EQ(decoded.anchor(), m.anchor_id);
    EXPECT_EQ(decoded.version(), m.version);
    EXPECT_EQ(decoded.session(), m.session);
    EXPECT_EQ(decoded.CountCells(lifelong_mapping::grid::CellState::kOccupied), m.occupied_cells);
    EXPECT_EQ(decoded.CountCells(lifelong_mapping::grid::CellState::kFree), m.free_cells);
    EXPECT_GT(m.free_cells, m.occupied_cells) << "a map of a real run is mostly free space";
    EXPECT_NEAR(decoded.frame_in_anchor().x, m.frame_in_anchor.x, 1e-9);
    EXPECT_NEAR(decoded.frame_in_anchor().y, m.frame_in_anchor.y, 1e-9);
    EXPECT_NEAR(decoded.frame_in_anchor().theta, m.frame_in_anchor.theta, 1e-9);
    EXPECT_GE(m.uncertainty, 0.0);
    EXPECT_TRUE(m.anchor_in_graph) << "map " << m.id << ": its anchor is a node of the graph the node renders with";
  }
  // The decoded maps, rendered here at their anchors' poses, are /map: nothing lost on the wire.
  std::vector<lifelong_mapping::local_maps::PlacedLocalMap> placed;
  for (size_t i = 0; i < decoded_maps.size(); ++i) {
    placed.push_back({&decoded_maps[i], conv::FromPose2D(all.local_maps[i].anchor_pose)});
  }
  // At the node's render_resolution (written back by the node): /map's is a float32, 0.05 + 7e-10,
  // whose cells lie up to a micrometre off the node's lattice here, which flips a resampled cell.
  double render_resolution = 0.0;
  ASSERT_TRUE(ros::param::get("local_maps_node/render_resolution", render_resolution));
  EXPECT_FLOAT_EQ(static_cast<float>(render_resolution), map.info.resolution);
  const auto here = lifelong_mapping::local_maps::Render(placed, render_resolution);
  EXPECT_EQ(here.CountCells(lifelong_mapping::grid::CellState::kOccupied), OccupiedCells(map))
      << "the local maps as served do not render to /map";
  // Cell for cell, on the same lattice: /map's raster may be larger (the node's incremental
  // renderer grows its raster ahead), but every cell it holds is the fitted render's, unknown outside.
  {
    const double dc = (map.info.origin.position.x - here.origin.x()) / render_resolution;
    const double dr = (map.info.origin.position.y - here.origin.y()) / render_resolution;
    ASSERT_NEAR(dc, std::round(dc), 1e-6) << "/map is not on the render's lattice";
    ASSERT_NEAR(dr, std::round(dr), 1e-6) << "/map is not on the render's lattice";
    const int oc = static_cast<int>(std::lround(dc)), orow = static_cast<int>(std::lround(dr));
    const std::vector<int8_t> expected = here.ToOccupancyData();
    size_t differ = 0, known_here_seen = 0;
    for (int r = 0; r < static_cast<int>(map.info.height); ++r) {
      for (int c = 0; c < static_cast<int>(map.info.width); ++c) {
        const int hc = c + oc, hr = r + orow;
        const bool inside = hc >= 0 && hr >= 0 && hc < here.width() && hr < here.height();
        const int8_t want = inside ? expected[static_cast<size_t>(hr) * here.width() + hc] : int8_t{-1};
        differ += map.data[static_cast<size_t>(r) * map.info.width + c] != want;
        known_here_seen += inside && want != -1;
      }
    }
    EXPECT_EQ(differ, 0u) << "cells of /map differ from the render of the maps as served";
    EXPECT_EQ(known_here_seen, static_cast<size_t>(std::count_if(expected.begin(), expected.end(), [](int8_t v) { return v != -1; })))
        << "known cells of the render lie outside /map";
  }

  // Pick a map whose removal changes the render (~render of all but it differs from all).
  std::vector<int64_t> ids;
  for (const auto& m : all.local_maps) ids.push_back(m.id);
  lifelong_mapping::RenderLocalMaps render_all;
  render_all.request.ids = ids;
  ASSERT_TRUE(ros::service::call("local_maps_node/render", render_all));
  ASSERT_TRUE(render_all.response.success) << render_all.response.message;
  EXPECT_EQ(render_all.response.occupied_cells, OccupiedCells(map)) << "~render of all maps differs from /map";
  int64_t victim = -1;
  size_t occupied_without = 0;
  for (int64_t candidate : ids) {
    lifelong_mapping::RenderLocalMaps rest;
    for (int64_t id : ids) {
      if (id != candidate) rest.request.ids.push_back(id);
    }
    ASSERT_TRUE(ros::service::call("local_maps_node/render", rest));
    ASSERT_TRUE(rest.response.success) << rest.response.message;
    if (rest.response.occupied_cells != render_all.response.occupied_cells) {
      victim = candidate;
      occupied_without = rest.response.occupied_cells;
      break;
    }
  }
  ASSERT_GE(victim, 0) << "no local map whose removal changes the render";

  // Malformed requests: a clear error, nothing removed, /map untouched.
  const size_t maps_before = observed.maps;
  const auto expect_refused = [&](std::vector<int64_t> request_ids, const std::string& says) {
    lifelong_mapping::RemoveLocalMaps remove;
    remove.request.ids = request_ids;
    ASSERT_TRUE(ros::service::call("local_maps_node/remove_local_maps", remove));
    EXPECT_FALSE(remove.response.success);
    EXPECT_NE(remove.response.message.find(says), std::string::npos) << remove.response.message;
    EXPECT_EQ(remove.response.remaining, ids.size());
    EXPECT_TRUE(remove.response.removed.empty());
    lifelong_mapping::RenderLocalMaps render;
    render.request.ids = request_ids;
    ASSERT_TRUE(ros::service::call("local_maps_node/render", render));
    EXPECT_FALSE(render.response.success);
    EXPECT_NE(render.response.message.find(says), std::string::npos) << render.response.message;
  };
  expect_refused({}, "empty");
  expect_refused({victim, 1000000}, "unknown local map id(s): 1000000");
  expect_refused({victim, victim}, "twice");
  {
    lifelong_mapping::RemoveLocalMaps stale;  // a version the map no longer has
    stale.request.ids = {victim};
    stale.request.versions = {all.local_maps.front().version + 1000};
    for (const auto& m : all.local_maps) {
      if (m.id == victim) stale.request.versions = {m.version + 1000};
    }
    ASSERT_TRUE(ros::service::call("local_maps_node/remove_local_maps", stale));
    EXPECT_FALSE(stale.response.success);
    EXPECT_NE(stale.response.message.find("changed since"), std::string::npos) << stale.response.message;
  }
  const auto unknown_get = GetMaps(false, {-5});
  EXPECT_FALSE(unknown_get.success);
  EXPECT_NE(unknown_get.message.find("-5"), std::string::npos) << unknown_get.message;
  EXPECT_EQ(GetMaps(false).local_maps.size(), ids.size());
  ros::WallDuration(1.5).sleep();
  EXPECT_EQ(observed.maps, maps_before) << "a refused request republished /map";

  // Removing the map: /map becomes the render of the maps left, and the map is gone.
  lifelong_mapping::RemoveLocalMaps remove;
  remove.request.ids = {victim};
  ASSERT_TRUE(ros::service::call("local_maps_node/remove_local_maps", remove));
  ASSERT_TRUE(remove.response.success) << remove.response.message;
  EXPECT_EQ(remove.response.remaining, ids.size() - 1);
  ASSERT_TRUE(WaitFor([&] { return observed.maps > maps_before; }, 5.0)) << "no /map after the removal";
  {
    std::lock_guard<std::mutex> l(observed.mutex);
    EXPECT_EQ(OccupiedCells(observed.map), occupied_without);
  }
  const auto left = GetMaps(false);
  ASSERT_EQ(left.local_maps.size(), ids.size() - 1);
  for (const auto& m : left.local_maps) EXPECT_NE(m.id, victim);
}

void OnGraph(const lifelong_mapping::PoseGraph::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.graph = *msg;
  observed.last_graph = ros::WallTime::now();
}

void OnMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.map = *msg;
  ++observed.maps;
}

void OnScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  std::lock_guard<std::mutex> l(observed.mutex);
  observed.scans[msg->header.stamp.toSec()] = *msg;
}

}  // namespace

int main(int argc, char** argv) {
  return lifelong_mapping::testing_nodes::RunNodeTests(argc, argv, "local_maps_node_test", [](ros::NodeHandle& nh) {
    return std::vector<ros::Subscriber>{nh.subscribe("slam_graph_node/graph", 10, OnGraph),
                                        nh.subscribe("map", 1, OnMap),
                                        nh.subscribe("scan", 1000, OnScan)};
  });
}
