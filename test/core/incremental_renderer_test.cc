// The incremental render equals a full render of the current set after every kind of change, and
// redoes only the maps that changed, under both combination functions (the newest-evidence one
// recombines the changed cells instead of subtracting).
#include <gtest/gtest.h>

#include "lifelong_mapping/local_maps/incremental_renderer.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace local_maps {
namespace {

void ExpectSameAsFullRender(const IncrementalRenderer& incremental, const std::vector<PlacedLocalMap>& maps) {
  const RenderedGrid& g = incremental.grid();
  const RenderedGrid full = RenderInto(maps, g.origin, g.resolution, cv::Size(g.width(), g.height()), g.combination);
  ASSERT_EQ(cv::countNonZero(full.occupied != g.occupied), 0);
  ASSERT_EQ(cv::countNonZero(full.free != g.free), 0);
  if (g.combination == Combination::kNewest) {
    ASSERT_EQ(cv::countNonZero(full.older != g.older), 0);
    // The newest session matters only where a map contributes.
    ASSERT_EQ(cv::countNonZero((full.newest != g.newest) & ((full.occupied + full.free) > 0)), 0);
  }
  // And the raster holds every cell the maps give: a raster too small would clip the reference
  // above alike, not a render fitted to the maps.
  const RenderedGrid fitted = Render(maps, g.resolution, g.combination);
  EXPECT_EQ(g.CountCells(grid::CellState::kOccupied), fitted.CountCells(grid::CellState::kOccupied)) << "cells clipped";
  EXPECT_EQ(g.CountCells(grid::CellState::kFree), fitted.CountCells(grid::CellState::kFree)) << "cells clipped";
  const auto contributions = [](const RenderedGrid& r) {
    return cv::sum(r.occupied)[0] + cv::sum(r.free)[0] + (r.older.empty() ? 0.0 : cv::sum(r.older)[0]);
  };
  EXPECT_EQ(contributions(g), contributions(fitted)) << "map contributions clipped";
}

void MatchesAFullRenderAfterEveryChange(Combination combination) {
  testing_data::SyntheticWorld world;
  world.AddBox(-4.0, -3.0, 6.0, 3.0);
  world.AddBox(0.0, 0.0, 1.0, 1.0);
  LocalMapOptions options;
  options.size = 6.0;
  options.cell_sessions = combination == Combination::kNewest;  // what the node records under each
  std::vector<LocalMap> maps;
  std::vector<geometry::Pose2> anchors;
  for (int k = 0; k < 4; ++k) {
    anchors.emplace_back(1.2 * k - 2.0, 0.2 * k, 0.1 * k);
    maps.emplace_back(k, k, k % 2 + 1, 0.0, options);  // two sessions: ties and older evidence
    maps.back().Integrate(world.Scan(anchors.back(), 361, 2 * M_PI - 0.02, 8.0), geometry::Pose2());
  }
  auto placed = [&](std::vector<int> ids) {
    std::vector<PlacedLocalMap> out;
    for (int i : ids) out.push_back({&maps[i], anchors[i]});
    return out;
  };
  IncrementalRenderer renderer(0.05, 3.0, combination);
  auto stats = renderer.Update(placed({0, 1, 2, 3}));
  EXPECT_TRUE(stats.full);
  EXPECT_EQ(stats.rasterized, 4u);
  ExpectSameAsFullRender(renderer, placed({0, 1, 2, 3}));
  // Nothing changed: nothing redone.
  stats = renderer.Update(placed({0, 1, 2, 3}));
  EXPECT_EQ(stats.rasterized, 0u);
  EXPECT_FALSE(stats.full);
  // A loop closure moves one anchor a little.
  anchors[2] = geometry::Pose2(anchors[2].x + 0.3, anchors[2].y - 0.2, anchors[2].theta + 0.05);
  stats = renderer.Update(placed({0, 1, 2, 3}));
  EXPECT_EQ(stats.rasterized, 1u);
  EXPECT_FALSE(stats.full);
  ExpectSameAsFullRender(renderer, placed({0, 1, 2, 3}));
  // A scan updates one map (new version).
  // A scan of a later session updates one map (new version).
  maps[1].Integrate(world.Scan(geometry::Pose2(-0.5, 0.5, 1.0), 361, 2 * M_PI - 0.02, 8.0), geometry::Pose2(0.7, 0.3, 1.0), 9);
  EXPECT_EQ(renderer.Update(placed({0, 1, 2, 3})).rasterized, 1u);
  ExpectSameAsFullRender(renderer, placed({0, 1, 2, 3}));
  // Two overlapping maps change at once (a later session's scan, a moved anchor).
  maps[0].Integrate(world.Scan(geometry::Pose2(-1.5, 0.2, 0.4), 361, 2 * M_PI - 0.02, 8.0), geometry::Pose2(0.5, 0.2, 0.4), 11);
  anchors[1] = geometry::Pose2(anchors[1].x - 0.1, anchors[1].y + 0.15, anchors[1].theta - 0.03);
  EXPECT_EQ(renderer.Update(placed({0, 1, 2, 3})).rasterized, 2u);
  ExpectSameAsFullRender(renderer, placed({0, 1, 2, 3}));
  // One changes while another goes, in one update; then it comes back.
  maps[3].Integrate(world.Scan(geometry::Pose2(1.0, 0.6, 2.0), 361, 2 * M_PI - 0.02, 8.0), geometry::Pose2(-0.2, 0.0, 2.0), 12);
  stats = renderer.Update(placed({0, 1, 3}));
  EXPECT_EQ(stats.rasterized, 1u);
  EXPECT_EQ(stats.removed, 1u);
  ExpectSameAsFullRender(renderer, placed({0, 1, 3}));
  EXPECT_EQ(renderer.Update(placed({0, 1, 2, 3})).rasterized, 1u);
  ExpectSameAsFullRender(renderer, placed({0, 1, 2, 3}));
  // An optimization moves every anchor.
  for (auto& anchor : anchors) anchor = geometry::Pose2(anchor.x + 0.02, anchor.y - 0.03, anchor.theta + 0.01);
  EXPECT_EQ(renderer.Update(placed({0, 1, 2, 3})).rasterized, 4u);
  ExpectSameAsFullRender(renderer, placed({0, 1, 2, 3}));
  // Pruning removes a map.
  stats = renderer.Update(placed({0, 2, 3}));
  EXPECT_EQ(stats.removed, 1u);
  EXPECT_EQ(stats.rasterized, 0u);
  ExpectSameAsFullRender(renderer, placed({0, 2, 3}));
  // A map moving far out of the raster forces a full render.
  anchors[3] = geometry::Pose2(40.0, 0.0, 0.0);
  stats = renderer.Update(placed({0, 2, 3}));
  EXPECT_TRUE(stats.full);
  ExpectSameAsFullRender(renderer, placed({0, 2, 3}));
}

TEST(IncrementalRenderer, MatchesAFullRenderAfterEveryChange) {
  MatchesAFullRenderAfterEveryChange(Combination::kAnyOccupied);
}

TEST(IncrementalRenderer, MatchesAFullNewestEvidenceRenderAfterEveryChange) {
  MatchesAFullRenderAfterEveryChange(Combination::kNewest);
}

}  // namespace
}  // namespace local_maps
}  // namespace lifelong_mapping
