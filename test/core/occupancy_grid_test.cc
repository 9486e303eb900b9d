// Ray casting into the log-odds grid: exact free and occupied cells for beams of known geometry,
// no-return beams, and the image orientation map_server expects.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "lifelong_mapping/grid/occupancy_grid.h"
#include "synthetic_world.h"
#include "temp_dir.h"

namespace lifelong_mapping {
namespace grid {
namespace {

using testing_data::SingleBeam;

TEST(OccupancyGrid, BeamAlongXMarksExactCells) {
  OccupancyGrid grid(Eigen::Vector2d(0, 0), 0.1, 100, 100);
  RayCastOptions options;
  grid.InsertScan(geometry::Pose2(5.05, 5.05, 0.0), SingleBeam(2.0f), options);
  // Start cell (50, 50) up to the hit cell (70, 50): 20 free cells, then one occupied.
  for (int c = 50; c < 70; ++c) EXPECT_EQ(grid.State(c, 50, options), CellState::kUnknown) << c;  // one miss is not enough
  grid.InsertScan(geometry::Pose2(5.05, 5.05, 0.0), SingleBeam(2.0f), options);
  for (int c = 50; c < 70; ++c) EXPECT_EQ(grid.State(c, 50, options), CellState::kFree) << c;
  EXPECT_EQ(grid.State(70, 50, options), CellState::kOccupied);
  EXPECT_EQ(grid.State(71, 50, options), CellState::kUnknown);
  EXPECT_EQ(grid.State(60, 51, options), CellState::kUnknown);
  EXPECT_EQ(grid.CountCells(CellState::kFree, options), 20u);
  EXPECT_EQ(grid.CountCells(CellState::kOccupied, options), 1u);
}

TEST(OccupancyGrid, NoReturnClearsUpToTheLimitOnly) {
  OccupancyGrid grid(Eigen::Vector2d(0, 0), 0.1, 100, 100);
  RayCastOptions options;
  options.no_return_free_range = 1.0;
  for (int i = 0; i < 2; ++i) {
    grid.InsertScan(geometry::Pose2(5.05, 5.05, M_PI / 2), SingleBeam(std::numeric_limits<float>::infinity()), options);
  }
  EXPECT_EQ(grid.CountCells(CellState::kOccupied, options), 0u);
  EXPECT_EQ(grid.CountCells(CellState::kFree, options), 10u);  // rows 50..59 of column 50
  EXPECT_EQ(grid.State(50, 59, options), CellState::kFree);
  EXPECT_EQ(grid.State(50, 60, options), CellState::kUnknown);
  options.no_return_free_range = 0.0;
  OccupancyGrid untouched(Eigen::Vector2d(0, 0), 0.1, 100, 100);
  untouched.InsertScan(geometry::Pose2(5.05, 5.05, 0), SingleBeam(std::numeric_limits<float>::infinity()), options);
  EXPECT_EQ(untouched.CountCells(CellState::kUnknown, options), 100u * 100u);
}

TEST(OccupancyGrid, SyntheticRoomWallsAreOccupiedAndInsideIsFree) {
  testing_data::SyntheticWorld world;
  world.AddBox(0.0, 0.0, 4.0, 3.0);
  OccupancyGrid grid(Eigen::Vector2d(-1, -1), 0.05, 120, 100);
  RayCastOptions options;
  for (int k = 0; k < 3; ++k) {
    const geometry::Pose2 pose(2.0, 1.5, 0.3 * k);
    grid.InsertScan(pose, world.Scan(pose, 720, 2 * M_PI - 0.01, 10.0), options);
  }
  // Every occupied cell touches a wall; the room's interior (0.2 m from the walls) is all free.
  for (int r = 0; r < grid.height(); ++r) {
    for (int c = 0; c < grid.width(); ++c) {
      const double x = -1 + (c + 0.5) * 0.05, y = -1 + (r + 0.5) * 0.05;
      const double wall_distance = std::min({std::abs(x), std::abs(x - 4.0), std::abs(y), std::abs(y - 3.0)});
      if (grid.State(c, r, options) == CellState::kOccupied) {
        EXPECT_LT(wall_distance, 0.051) << x << "," << y;
      }
      const bool inside = x > 0.2 && x < 3.8 && y > 0.2 && y < 2.8;
      if (inside) {
        EXPECT_EQ(grid.State(c, r, options), CellState::kFree) << x << "," << y;
      }
      if (x < -0.1 || y < -0.1) {
        EXPECT_EQ(grid.State(c, r, options), CellState::kUnknown);
      }
    }
  }
  EXPECT_GT(grid.CountCells(CellState::kOccupied, options), 200u);
}

TEST(OccupancyGrid, WritesMapServerFilesWithTheTopRowFirst) {
  OccupancyGrid grid(Eigen::Vector2d(-2.0, -1.0), 0.1, 40, 20);
  RayCastOptions options;
  for (int i = 0; i < 2; ++i) grid.InsertScan(geometry::Pose2(-1.95, 0.85, 0.0), SingleBeam(1.0f), options);  // top row
  const std::string dir = testing_files::TempSubdir("grid");
  const auto files = WriteMapFiles(dir + "/map", grid, options);
  ASSERT_EQ(files.size(), 3u);
  const cv::Mat image = cv::imread(dir + "/map.pgm", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(image.rows, 20);
  EXPECT_EQ(image.at<uint8_t>(1, 10), 0);    // occupied, in image row 1 = grid row 18
  EXPECT_EQ(image.at<uint8_t>(1, 5), 254);   // free
  EXPECT_EQ(image.at<uint8_t>(18, 10), 205); // unknown at the bottom
  std::ifstream yaml(dir + "/map.yaml");
  const std::string text((std::istreambuf_iterator<char>(yaml)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("image: map.pgm"), std::string::npos);
  EXPECT_NE(text.find("origin: [-2, -1, 0.0]"), std::string::npos);
  EXPECT_THROW(WriteMapFiles("/nonexistent_dir/map", grid, options), std::runtime_error);
}

}  // namespace
}  // namespace grid
}  // namespace lifelong_mapping
