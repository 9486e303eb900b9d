// The map-quality measure: a local map anchored at the identity renders cell for cell like one
// grid of the same scans (100 %), and a misplaced anchor shows as disagreement.
#include <gtest/gtest.h>

#include "lifelong_mapping/evaluation/map_agreement.h"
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

}  // namespace
}  // namespace evaluation
}  // namespace lifelong_mapping
