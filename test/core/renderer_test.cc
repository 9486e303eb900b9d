// Renderer (seed 000 Eq. 5-6): cells follow their anchor, subsets render alone, s(x, y) is exact,
// and a duplicate local map changes the counts but not the render.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "lifelong_mapping/local_maps/incremental_renderer.h"
#include "lifelong_mapping/local_maps/renderer.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace local_maps {
namespace {

using testing_data::SingleBeam;

LocalMap BeamMap(LocalMapId id, float range) {
  LocalMapOptions options;
  options.size = 6.0;
  options.resolution = 0.05;
  LocalMap map(id, id, 0, 0.0, options);
  for (int i = 0; i < 2; ++i) map.Integrate(SingleBeam(range), geometry::Pose2(0.025, 0.025, 0.0));
  return map;
}

// A local map of `size` metres holding one all-round scan of a box room (corners x0, y0, x1, y1),
// taken at `robot`, which is also the robot's pose in the anchor's frame.
LocalMap BoxRoomMap(const std::array<double, 4>& box, double size, const geometry::Pose2& robot) {
  testing_data::SyntheticWorld world;
  world.AddBox(box[0], box[1], box[2], box[3]);
  LocalMapOptions options;
  options.size = size;
  LocalMap map(0, 0, 0, 0.0, options);
  map.Integrate(world.Scan(robot, 361, 2 * M_PI - 0.02, 8.0), robot);
  return map;
}

// The map-frame centre of the (only) occupied cell of a render.
Eigen::Vector2d OccupiedCentre(const RenderedGrid& g) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int r = 0; r < g.height(); ++r)
    for (int c = 0; c < g.width(); ++c)
      if (g.State(c, r) == grid::CellState::kOccupied) {
        sum += g.origin + Eigen::Vector2d((c + 0.5) * g.resolution, (r + 0.5) * g.resolution);
        ++n;
      }
  EXPECT_EQ(n, 1);
  return n ? Eigen::Vector2d(sum / n) : Eigen::Vector2d(1e9, 1e9);
}

TEST(Renderer, AnAlignedMapRendersCellForCell) {
  const LocalMap map = BeamMap(1, 2.0f);
  const RenderedGrid g = RenderInto({{&map, geometry::Pose2()}}, map.origin(), 0.05, cv::Size(map.width(), map.height()));
  for (int r = 0; r < map.height(); ++r)
    for (int c = 0; c < map.width(); ++c) ASSERT_EQ(g.State(c, r), map.State(c, r)) << c << "," << r;
  EXPECT_EQ(g.CountCells(grid::CellState::kOccupied), 1u);
  EXPECT_EQ(g.CountCells(grid::CellState::kFree), map.CountCells(grid::CellState::kFree));
}

TEST(Renderer, AMapOnTheLatticeRendersItsHitInTheLatticeCellThatHoldsIt) {
  // 6.1 m at 0.05 m: 122 cells a side (ValidateOptions takes only even counts), centred on its
  // frame, so its cell edges lie on the lattice.
  LocalMapOptions options;
  options.size = 6.1;
  options.resolution = 0.05;
  LocalMap map(1, 1, 0, 0.0, options);
  ASSERT_EQ(map.width(), 122);
  for (const double o : {map.origin().x(), map.origin().y()}) {
    EXPECT_NEAR(o / 0.05, std::round(o / 0.05), 1e-9) << "grid origin " << o << " off the lattice";
  }
  for (int i = 0; i < 2; ++i) map.Integrate(SingleBeam(2.01f), geometry::Pose2(0.025, 0.025, 0.0));
  ASSERT_EQ(map.CountCells(grid::CellState::kOccupied), 1u);
  // The hit (2.035, 0.025) lies in the lattice cell [2.00, 2.05) x [0.00, 0.05), and its render
  // is that cell, cell for cell.
  const RenderedGrid g = Render({{&map, geometry::Pose2()}}, 0.05);
  EXPECT_LT((OccupiedCentre(g) - Eigen::Vector2d(2.025, 0.025)).norm(), 1e-6);
  EXPECT_EQ(g.CountCells(grid::CellState::kFree), map.CountCells(grid::CellState::kFree));
}

TEST(Renderer, CountsHoldAsManyMapsAsOneRenderTakesAndMoreAreRefused) {
  const LocalMap map = BeamMap(1, 2.0f);
  std::vector<PlacedLocalMap> copies(kMaxMapsPerRender, PlacedLocalMap{&map, geometry::Pose2()});
  const RenderedGrid g = Render(copies, 0.05);
  double most = 0.0;
  cv::minMaxLoc(g.occupied, nullptr, &most);
  EXPECT_EQ(most, static_cast<double>(kMaxMapsPerRender));  // every copy counted, none wrapped
  EXPECT_EQ(g.CountCells(grid::CellState::kOccupied), 1u);
  copies.push_back(copies.front());
  EXPECT_THROW(Render(copies, 0.05), std::length_error);
  EXPECT_THROW(RenderGroups(copies, 0.05), std::length_error);
  IncrementalRenderer incremental(0.05);
  EXPECT_THROW(incremental.Update(copies), std::length_error);
  // The limit is per render: as many maps in buildings apart, each rendered on its own, are taken.
  for (size_t i = 0; i < copies.size(); ++i) copies[i].anchor_pose = geometry::Pose2(10.0 * static_cast<double>(i), 0.0, 0.0);
  EXPECT_EQ(RenderGroups(copies, 0.05).size(), copies.size());
}

TEST(Renderer, CellsMoveWithTheirAnchor) {
  const LocalMap map = BeamMap(1, 2.0f);  // occupied cell centred at (2.025, 0.025) in the anchor frame
  const Eigen::Vector2d at_origin = OccupiedCentre(Render({{&map, geometry::Pose2()}}, 0.05));
  EXPECT_LT((at_origin - Eigen::Vector2d(2.025, 0.025)).norm(), 0.026);
  // A loop closure moves the anchor 1 m along y and turns it by 90°: the obstacle follows.
  const Eigen::Vector2d moved = OccupiedCentre(Render({{&map, geometry::Pose2(0.0, 1.0, M_PI / 2)}}, 0.05));
  EXPECT_LT((moved - Eigen::Vector2d(-0.025, 3.025)).norm(), 0.036);
}

TEST(Renderer, AMapFarFromTheOriginRendersLikeTheSameMapNearIt) {
  // 2 km is exactly 40,000 cells: the two renders must be the same cells, shifted.
  const LocalMap map = BoxRoomMap({-2.013, -2.021, 2.517, 2.012}, 6.0, geometry::Pose2(0.1, 0.2, 0.0));
  const RenderedGrid near = Render({{&map, geometry::Pose2(0.013, 0.51, 0.3)}}, 0.05);
  const RenderedGrid far = Render({{&map, geometry::Pose2(2000.013, 0.51, 0.3)}}, 0.05);
  ASSERT_EQ(near.width(), far.width());
  ASSERT_EQ(near.height(), far.height());
  EXPECT_NEAR(far.origin.x() - near.origin.x(), 2000.0, 1e-6);
  EXPECT_EQ(cv::countNonZero(near.occupied != far.occupied), 0);
  EXPECT_EQ(cv::countNonZero(near.free != far.free), 0);
  EXPECT_GT(near.CountCells(grid::CellState::kOccupied), 100u);
}

// A rotated map whose scan leaves most of it unknown (the renderer samples its known rectangle
// only): every raster cell has the state of the local cell nearest its centre, computed here
// directly in floating point (the renderer runs in fixed point: a sample exactly on a cell edge
// may round the other way, so a few cells in a thousand may differ).
TEST(Renderer, ARotatedMapRendersTheNearestLocalCellOfEveryRasterCell) {
  const LocalMap map = BoxRoomMap({-1.5, -1.2, 1.7, 1.3}, 8.0, geometry::Pose2(0.3, -0.2, 0.4));
  ASSERT_LT(map.known_bounds().area(), map.width() * map.height() / 3);
  const PlacedLocalMap placed{&map, geometry::Pose2(3.21, -1.07, 0.7)};
  const RenderedGrid g = Render({placed}, 0.05);
  const geometry::Pose2 to_grid = geometry::Inverse(GridPose(placed));
  size_t known = 0, differ = 0;
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      const Eigen::Vector2d centre = g.origin + Eigen::Vector2d((c + 0.5) * g.resolution, (r + 0.5) * g.resolution);
      const Eigen::Vector2d l = (to_grid * centre - map.origin()) / map.resolution();
      const int lc = static_cast<int>(std::floor(l.x())), lr = static_cast<int>(std::floor(l.y()));
      const bool inside = lc >= 0 && lr >= 0 && lc < map.width() && lr < map.height();
      const grid::CellState expected = inside ? map.State(lc, lr) : grid::CellState::kUnknown;
      known += expected != grid::CellState::kUnknown;
      differ += g.State(c, r) != expected;
    }
  }
  EXPECT_GT(known, 2000u);
  EXPECT_LE(differ, known / 200) << differ << " of " << known;
}

// A packed map (as the store loads it) renders cell for cell like the map unpacked.
TEST(Renderer, APackedMapRendersLikeTheMapUnpacked) {
  const LocalMap map = BoxRoomMap({-1.5, -1.2, 1.7, 1.3}, 8.0, geometry::Pose2(0.3, -0.2, 0.4));
  LocalMap packed = map.Copy();
  packed.Pack();
  ASSERT_TRUE(packed.packed());
  const geometry::Pose2 anchor(3.21, -1.07, 0.7);
  const RenderedGrid a = Render({{&map, anchor}}, 0.05), b = Render({{&packed, anchor}}, 0.05);
  ASSERT_EQ(a.origin, b.origin);
  EXPECT_GT(a.CountCells(grid::CellState::kOccupied), 100u);
  EXPECT_EQ(cv::countNonZero(a.occupied != b.occupied), 0);
  EXPECT_EQ(cv::countNonZero(a.free != b.free), 0);
  EXPECT_TRUE(packed.packed());  // read, not unpacked
}

// A render's raster covers the maps' known boxes only: it holds every cell that a raster over their
// whole grids renders, cell for cell, and nothing but unknown cells lie outside it — for rotated
// maps at anchors anywhere, where the fixed-point samples stray most.
TEST(Renderer, TheKnownBoxRasterHoldsEveryCellOfTheWholeGridRaster) {
  const LocalMap a = BoxRoomMap({-1.5, -1.2, 1.7, 1.3}, 8.0, geometry::Pose2(0.3, -0.2, 0.4));
  const LocalMap b = BoxRoomMap({-2.0, -0.8, 1.1, 2.2}, 10.0, geometry::Pose2(-0.4, 0.5, -1.1));
  for (const auto& [pa, pb] : std::vector<std::pair<geometry::Pose2, geometry::Pose2>>{
           {{3.21, -1.07, 0.7}, {1.0, 2.0, -2.3}},
           {{-1999.987, 0.513, 0.7853981}, {-1998.2, 1.1, 1.5707963}},
           {{0.025, 0.025, 0.0}, {40.0, 0.0, 3.14159}}}) {
    const std::vector<PlacedLocalMap> maps = {{&a, pa}, {&b, pb}};
    const RenderedGrid known = Render(maps, 0.05);
    Eigen::Vector2d lo, hi;
    MapsBounds(maps, &lo, &hi);
    lo = LatticeFloor(lo, 0.05);
    const cv::Size size(static_cast<int>(std::ceil((hi.x() - lo.x()) / 0.05)), static_cast<int>(std::ceil((hi.y() - lo.y()) / 0.05)));
    const RenderedGrid whole = RenderInto(maps, lo, 0.05, size);
    ASSERT_LT(known.occupied.total(), whole.occupied.total() / 2) << "the known boxes are smaller than the grids";
    EXPECT_GT(known.CountCells(grid::CellState::kOccupied), 200u);
    EXPECT_EQ(known.CountCells(grid::CellState::kOccupied), whole.CountCells(grid::CellState::kOccupied));
    EXPECT_EQ(known.CountCells(grid::CellState::kFree), whole.CountCells(grid::CellState::kFree));
    const cv::Point offset(static_cast<int>(std::lround((known.origin.x() - lo.x()) / 0.05)),
                           static_cast<int>(std::lround((known.origin.y() - lo.y()) / 0.05)));
    const cv::Rect inside(offset, cv::Size(known.width(), known.height()));
    ASSERT_EQ(inside & cv::Rect(cv::Point(), size), inside);
    EXPECT_EQ(cv::countNonZero(whole.occupied(inside) != known.occupied), 0);
    EXPECT_EQ(cv::countNonZero(whole.free(inside) != known.free), 0);
  }
  // Maps none of which was ever written render as their whole grids, all unknown.
  const LocalMap empty(5, 5, 0, 0.0, a.options());
  const RenderedGrid blank = Render({{&empty, geometry::Pose2()}}, 0.05);
  EXPECT_EQ(blank.width(), empty.width());
  EXPECT_EQ(blank.CountCells(grid::CellState::kUnknown), blank.occupied.total());
}

// Maps are grouped by their known boxes: two whose grids overlap but whose known cells lie far
// apart are rendered (and pruned) apart; a map never written goes with the maps its grid overlaps.
TEST(Renderer, MapsAreGroupedByTheirKnownCells) {
  const LocalMap room = BoxRoomMap({-1.5, -1.2, 1.7, 1.3}, 8.0, geometry::Pose2(0.3, -0.2, 0.4));
  const LocalMap empty(5, 5, 0, 0.0, room.options());
  // 6 m apart: the 8 m grids overlap by 2 m, the rooms (3.2 m wide) do not come near.
  const std::vector<PlacedLocalMap> apart = {{&room, {}}, {&room, {6.0, 0.0, 0.0}}};
  EXPECT_EQ(OverlappingGroups(apart, 0.1), std::vector<std::vector<size_t>>({{0}, {1}}));
  const std::vector<PlacedLocalMap> touching = {{&room, {}}, {&room, {3.0, 0.0, 0.0}}};
  EXPECT_EQ(OverlappingGroups(touching, 0.1), std::vector<std::vector<size_t>>({{0, 1}}));
  const std::vector<PlacedLocalMap> with_empty = {{&room, {}}, {&empty, {2.0, 0.0, 0.0}}, {&empty, {300.0, 0.0, 0.0}}};
  EXPECT_EQ(OverlappingGroups(with_empty, 0.1), std::vector<std::vector<size_t>>({{0, 1}, {2}}));
}

TEST(Renderer, SubsetRendersLikeThoseMapsAloneAndCountsAreExact) {
  testing_data::SyntheticWorld world;
  world.AddBox(-2.0, -2.0, 2.5, 2.0);
  LocalMapOptions options;
  options.size = 6.0;
  std::vector<LocalMap> maps;
  for (int k = 0; k < 3; ++k) {
    maps.emplace_back(k, k, 0, 0.0, options);
    const geometry::Pose2 robot(0.4 * k - 0.4, 0.1 * k, 0.3 * k);
    for (int i = 0; i < 2; ++i) maps.back().Integrate(world.Scan(robot, 361, 2 * M_PI - 0.02, 8.0), robot);
  }
  const std::vector<PlacedLocalMap> all = {{&maps[0], {}}, {&maps[1], {}}, {&maps[2], {}}};
  const RenderedGrid full = Render(all, 0.05);
  const cv::Size size(full.width(), full.height());
  const RenderedGrid subset = RenderInto({all[0], all[2]}, full.origin, 0.05, size);
  const RenderedGrid alone0 = RenderInto({all[0]}, full.origin, 0.05, size);
  const RenderedGrid alone2 = RenderInto({all[2]}, full.origin, 0.05, size);
  size_t overlap = 0;
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      // s(x, y) of the subset is the sum of the maps alone, and each map's contribution is 0 or 1.
      ASSERT_EQ(subset.Count(c, r), alone0.Count(c, r) + alone2.Count(c, r));
      ASSERT_LE(alone0.Count(c, r), 1);
      ASSERT_EQ(full.Count(c, r) >= subset.Count(c, r), true);
      overlap += subset.Count(c, r) == 2;
      // The combination: occupied if any is, else free if any is.
      const bool occ = alone0.State(c, r) == grid::CellState::kOccupied || alone2.State(c, r) == grid::CellState::kOccupied;
      const bool fre = alone0.State(c, r) == grid::CellState::kFree || alone2.State(c, r) == grid::CellState::kFree;
      ASSERT_EQ(subset.State(c, r), occ ? grid::CellState::kOccupied : (fre ? grid::CellState::kFree : grid::CellState::kUnknown));
    }
  }
  EXPECT_GT(overlap, 1000u);
  // An exact duplicate of a map doubles its counts but leaves the render as it was.
  const RenderedGrid doubled = RenderInto({all[0], all[0]}, full.origin, 0.05, size);
  EXPECT_EQ(doubled.CountCells(grid::CellState::kOccupied), alone0.CountCells(grid::CellState::kOccupied));
  EXPECT_EQ(doubled.CountCells(grid::CellState::kFree), alone0.CountCells(grid::CellState::kFree));
  EXPECT_EQ(Render({}, 0.05).width(), 0);
  // A raster with another origin on the lattice (7 and 3 cells further out) samples every map
  // exactly as the fitted one: the renders agree cell for cell where they overlap.
  const Eigen::Vector2d shifted = full.origin - Eigen::Vector2d(7 * 0.05, 3 * 0.05);
  const RenderedGrid wide = RenderInto(all, shifted, 0.05, cv::Size(size.width + 20, size.height + 20));
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c) {
      ASSERT_EQ(wide.occupied.at<uint16_t>(r + 3, c + 7), full.occupied.at<uint16_t>(r, c)) << c << "," << r;
      ASSERT_EQ(wide.free.at<uint16_t>(r + 3, c + 7), full.free.at<uint16_t>(r, c)) << c << "," << r;
    }
}

}  // namespace
}  // namespace local_maps
}  // namespace lifelong_mapping
