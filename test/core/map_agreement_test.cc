// The map-quality measure: a local map anchored at the identity renders cell for cell like one
// grid of the same scans (100 %), and a misplaced anchor shows as disagreement.
#include <gtest/gtest.h>

#include "lifelong_mapping/evaluation/map_agreement.h"
#include "lifelong_mapping/local_maps/adaptive_local_maps.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace evaluation {
namespace {

TEST(MapAgreement, ExactForAnAlignedMapAndLowerForAMisplacedOne) {
  testing_data::SyntheticWorld world;
  world.AddBox(-4.013, -3.021, 5.017, 3.012);  // walls off the cell edges
  world.AddBox(0.512, 0.509, 1.013, 1.518);
  local_maps::LocalMapOptions options;
  options.size = 16.0;
  local_maps::LocalMap map(0, 0, 0, 0.0, options);
  std::vector<sensor::LaserScan> scans;
  std::vector<std::pair<geometry::Pose2, const sensor::LaserScan*>> placed_scans;
  for (int k = 0; k < 5; ++k) scans.push_back(world.Scan(geometry::Pose2(-1.987 + 0.7 * k, -0.983, 0.2 * k), 361, 2 * M_PI - 0.02, 10.0));
  for (int k = 0; k < 5; ++k) {
    const geometry::Pose2 pose(-1.987 + 0.7 * k, -0.983, 0.2 * k);  // off the cell edges too
    map.Integrate(scans[k], pose);
    placed_scans.emplace_back(pose, &scans[k]);
  }
  const grid::OccupancyGrid reference = grid::BuildGrid(placed_scans, 0.05, options.ray);
  const MapAgreement exact = CompareWithReference({{&map, geometry::Pose2()}}, reference, options.ray);
  EXPECT_GT(exact.known, 10000u);
  EXPECT_EQ(exact.agree_known, exact.known);
  EXPECT_DOUBLE_EQ(exact.PercentKnown(), 100.0);
  EXPECT_EQ(exact.counts[2][2], reference.CountCells(grid::CellState::kOccupied, options.ray));
  // The anchor 0.2 m and 0.15 m off: walls land on other cells.
  const MapAgreement shifted = CompareWithReference({{&map, geometry::Pose2(0.2, 0.15, 0.0)}}, reference, options.ray);
  EXPECT_LT(shifted.PercentKnown(), 99.0);
  EXPECT_LT(shifted.counts[2][2], exact.counts[2][2] / 4);
  EXPECT_LT(shifted.PercentAll(), 100.0);
  EXPECT_GT(shifted.PercentAll(), shifted.PercentKnown());
}

TEST(MapAgreement, AnAdaptiveLocalMapOnARotatedAnchorRendersWithoutResampling) {
  // The anchor node stands at an arbitrary pose; the map's grid is laid axis-aligned on the render
  // lattice when it is created, so its render equals one grid of the same scans.
  testing_data::SyntheticWorld world;
  world.AddBox(-4.013, -3.021, 5.017, 3.012);
  world.AddBox(0.512, 0.509, 1.013, 1.518);
  pose_graph::PoseGraph graph;
  pose_graph::Node node;
  node.id = 0;
  node.pose = geometry::Pose2(-1.234, -0.871, 0.7);
  graph.AddNode(node);
  local_maps::AdaptiveLocalMapsOptions options;
  options.map.size = 16.0;
  options.sigma_min = 1.0;
  options.min_coverage = 0.0;
  local_maps::AdaptiveLocalMaps maps(options);
  std::vector<sensor::LaserScan> scans;
  std::vector<std::pair<geometry::Pose2, const sensor::LaserScan*>> placed_scans;
  const std::vector<geometry::Pose2> robots = {{-1.234, -0.871, 0.7}, {0.61, 0.23, 2.1}, {2.7, -1.9, -0.4}};
  for (const auto& robot : robots) scans.push_back(world.Scan(robot, 361, 2 * M_PI - 0.02, 10.0));
  for (size_t k = 0; k < robots.size(); ++k) {
    maps.Integrate(graph, 0, geometry::Between(node.pose, robots[k]), scans[k], 0.0, 0);
    placed_scans.emplace_back(robots[k], &scans[k]);
  }
  ASSERT_EQ(maps.maps().size(), 1u);
  const grid::OccupancyGrid reference = grid::BuildGrid(placed_scans, 0.05, options.map.ray);
  const MapAgreement agreement = CompareWithReference(maps.Placed(graph), reference, options.map.ray);
  EXPECT_GT(agreement.known, 10000u);
  EXPECT_GT(agreement.PercentKnown(), 99.9);
  // The same map laid in the anchor's own (rotated) frame would be resampled: walls break up.
  local_maps::LocalMap rotated(1, 0, 0, 0.0, options.map);
  for (size_t k = 0; k < robots.size(); ++k) rotated.Integrate(scans[k], geometry::Between(node.pose, robots[k]));
  const MapAgreement resampled = CompareWithReference({{&rotated, node.pose}}, reference, options.map.ray);
  EXPECT_LT(resampled.PercentKnown(), agreement.PercentKnown() - 1.0);
}

}  // namespace
}  // namespace evaluation
}  // namespace lifelong_mapping
