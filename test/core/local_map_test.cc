// LocalMap: ray casting in the anchor's frame gives exact cells, one byte per cell of the part its
// scans reached, versions, and a lossless compressed round trip that refuses damaged bytes and
// reads the previous format; packed maps that read, cast and save like unpacked ones.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "lifelong_mapping/local_maps/local_map.h"
#include "synthetic_world.h"

namespace lifelong_mapping {
namespace local_maps {
namespace {

using testing_data::SingleBeam;

LocalMapOptions TenMetres() {
  LocalMapOptions options;
  options.size = 10.0;
  options.resolution = 0.1;
  return options;
}

TEST(LocalMap, RayCastingInTheAnchorFrameMarksExactCells) {
  LocalMap map(3, 42, 1, 100.0, TenMetres());
  ASSERT_EQ(map.width(), 100);
  EXPECT_DOUBLE_EQ(map.origin().x(), -5.0);
  EXPECT_EQ(map.version(), 0u);
  // The robot 0.05 m off the anchor (a cell centre), a beam of 2 m along +x: cells 50..69 of row
  // 50 are crossed, cell 70 is hit.
  for (int i = 0; i < 2; ++i) map.Integrate(SingleBeam(2.0f), geometry::Pose2(0.05, 0.05, 0.0));
  EXPECT_EQ(map.version(), 2u);
  for (int c = 50; c < 70; ++c) EXPECT_EQ(map.State(c, 50), grid::CellState::kFree) << c;
  EXPECT_EQ(map.State(70, 50), grid::CellState::kOccupied);
  EXPECT_EQ(map.CountCells(grid::CellState::kFree), 20u);
  EXPECT_EQ(map.CountCells(grid::CellState::kOccupied), 1u);
  // Twice the hit: 2 · 0.85 = 1.7 log-odds = 34 units; twice the miss: −0.8 = −16 units.
  EXPECT_EQ(map.Units(70, 50), 34);
  EXPECT_EQ(map.Units(60, 50), -16);
  EXPECT_TRUE(map.Covers({4.9, -4.9}));
  EXPECT_FALSE(map.Covers({5.01, 0.0}));
  EXPECT_LE(map.MemoryBytes(), static_cast<size_t>(map.width() * map.height()));
}

// The renderer samples a map only inside known_bounds(): here the cells written, exactly, after
// ray casting and after a round trip through the store's bytes (no written cell is back at 0
// units); empty for a map never written.
TEST(LocalMap, KnownBoundsHoldExactlyTheCellsWritten) {
  LocalMap map(1, 1, 0, 0.0, TenMetres());
  EXPECT_TRUE(map.known_bounds().empty());
  map.Integrate(SingleBeam(2.0f), geometry::Pose2(0.05, 0.05, 0.0));  // cells 50..70 of row 50
  EXPECT_EQ(map.known_bounds(), cv::Rect(50, 50, 21, 1));
  map.Integrate(SingleBeam(1.0f), geometry::Pose2(-1.05, -2.05, M_PI / 2));  // column 39, rows 29..39
  EXPECT_EQ(map.known_bounds(), cv::Rect(39, 29, 32, 22));
  std::vector<cv::Point> written;  // (cv::boundingRect of a mask is off in OpenCV 4.6: opencv#24217)
  cv::findNonZero(map.FullCells() != 0, written);
  EXPECT_EQ(map.known_bounds(), cv::boundingRect(written));
  const LocalMap restored = LocalMap::Deserialize(map.Serialize(), TenMetres());
  EXPECT_EQ(restored.known_bounds(), map.known_bounds());
  EXPECT_TRUE(LocalMap::Deserialize(LocalMap(2, 2, 0, 0.0, TenMetres()).Serialize(), TenMetres()).known_bounds().empty());
}

// Copy() owns its cells (casting into the original leaves it as it was), and ResetCells takes an
// earlier state back — cells, known rectangle — with a version past both; another map's cells
// are refused.
TEST(LocalMap, CopiesOwnTheirCellsAndResetToAnEarlierState) {
  LocalMap map(1, 1, 0, 0.0, TenMetres());
  map.Integrate(SingleBeam(2.0f), geometry::Pose2(0.05, 0.05, 0.0));
  const LocalMap earlier = map.Copy();
  const cv::Mat earlier_cells = earlier.FullCells();
  const cv::Rect held = map.stored_bounds();
  map.Integrate(SingleBeam(1.0f), geometry::Pose2(0.05, 0.05, M_PI / 2));  // column 50, rows 50..60
  ASSERT_EQ(map.stored_bounds(), held);  // written in place: a shared Mat would show it in `earlier`
  EXPECT_EQ(cv::countNonZero(earlier.FullCells() != earlier_cells), 0);
  EXPECT_GT(cv::countNonZero(map.FullCells() != earlier_cells), 5);
  map.Integrate(SingleBeam(1.0f), geometry::Pose2(-1.05, -2.05, M_PI / 2));  // rows 29..39: grows the cells
  map.ResetCells(earlier);
  EXPECT_EQ(cv::countNonZero(map.FullCells() != earlier_cells), 0);
  EXPECT_EQ(map.known_bounds(), earlier.known_bounds());
  EXPECT_EQ(map.version(), 4u);  // past its own 3
  map.Integrate(SingleBeam(2.0f), geometry::Pose2(0.05, 0.05, 0.0));
  EXPECT_EQ(cv::countNonZero(earlier.FullCells() != earlier_cells), 0);  // the reset shares nothing either
  EXPECT_THROW(map.ResetCells(LocalMap(2, 1, 0, 0.0, TenMetres())), std::invalid_argument);
}

TEST(LocalMap, ClampsLikeTheOptionsSay) {
  LocalMap map(1, 0, 0, 0.0, TenMetres());
  for (int i = 0; i < 50; ++i) map.Integrate(SingleBeam(1.0f), geometry::Pose2(0.05, 0.05, 0.0));
  EXPECT_EQ(map.Units(60, 50), 80);   // max_log_odds 4.0
  EXPECT_EQ(map.Units(55, 50), -80);  // min_log_odds −4.0
}

// A room mapped into a 50 m map from four poses.
LocalMap RoomMap() {
  testing_data::SyntheticWorld world;
  world.AddBox(-3.0, -2.0, 3.5, 2.5);
  LocalMap map(7, 120, 2, 1234.5, LocalMapOptions{});
  for (int k = 0; k < 4; ++k) {
    const geometry::Pose2 robot(0.3 * k, -0.2 * k, 0.4 * k);
    map.Integrate(world.Scan(robot, 361, 2 * M_PI - 0.02, 10.0), robot);
  }
  return map;
}

TEST(LocalMap, SerializedBytesRoundTripEveryCellAndRefuseDamage) {
  const LocalMap map = RoomMap();
  const std::vector<uint8_t> bytes = map.Serialize();
  EXPECT_LT(bytes.size(), static_cast<size_t>(map.width() * map.height()) / 4);  // well below a byte per cell
  const LocalMap back = LocalMap::Deserialize(bytes, LocalMapOptions{});
  EXPECT_EQ(back.id(), 7);
  EXPECT_EQ(back.anchor(), 120);
  EXPECT_EQ(back.session(), 2);
  EXPECT_DOUBLE_EQ(back.created_stamp(), 1234.5);
  EXPECT_EQ(back.version(), map.version());
  ASSERT_EQ(back.width(), map.width());
  EXPECT_EQ(cv::countNonZero(back.FullCells() != map.FullCells()), 0);
  EXPECT_GT(back.CountCells(grid::CellState::kOccupied), 300u);

  std::vector<uint8_t> truncated(bytes.begin(), bytes.begin() + 20);
  EXPECT_THROW(LocalMap::Deserialize(truncated, LocalMapOptions{}), std::runtime_error);
  std::vector<uint8_t> foreign = bytes;
  foreign[0] = 'X';
  EXPECT_THROW(LocalMap::Deserialize(foreign, LocalMapOptions{}), std::runtime_error);
  std::vector<uint8_t> damaged(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
  EXPECT_THROW(LocalMap::Deserialize(damaged, LocalMapOptions{}), std::runtime_error);
}

// A 50 m map holds only the blocks its scans reached: a room's scans from its middle need a small
// part of the grid; scans from farther off grow it, and no cell already written changes.
TEST(LocalMap, HoldsOnlyTheCellsItsScansReached) {
  testing_data::SyntheticWorld world;
  world.AddBox(-4.0, -3.0, 4.0, 3.0);
  LocalMapOptions options;
  options.size = 50.0;
  options.resolution = 0.05;
  LocalMap map(1, 1, 0, 0.0, options);
  EXPECT_EQ(map.MemoryBytes(), 0u);
  const geometry::Pose2 centre(0.2, 0.1, 0.3);
  map.Integrate(world.Scan(centre, 361, 2 * M_PI - 0.02, 10.0), centre);
  const size_t all = static_cast<size_t>(map.width()) * map.height();
  EXPECT_LT(map.MemoryBytes(), all / 20) << "an 8 x 6 m room should not need a twentieth of a 50 m map";
  EXPECT_TRUE((map.stored_bounds() & map.known_bounds()) == map.known_bounds());
  const cv::Mat before = map.FullCells();
  const size_t occupied = map.CountCells(grid::CellState::kOccupied), free = map.CountCells(grid::CellState::kFree);
  EXPECT_EQ(occupied + free + map.CountCells(grid::CellState::kUnknown), all);
  EXPECT_GT(occupied, 300u);
  // A scan of another room 12 m away, made from there.
  testing_data::SyntheticWorld other;
  other.AddBox(10.0, -2.0, 14.0, 2.0);
  const geometry::Pose2 far(12.0, 0.0, 0.0);
  map.Integrate(other.Scan(far, 361, 2 * M_PI - 0.02, 10.0), far);
  EXPECT_TRUE((map.stored_bounds() & map.known_bounds()) == map.known_bounds());
  EXPECT_GT(map.State(map.width() / 2 + 280, map.height() / 2), grid::CellState::kFree)  // the far room's wall at x = 14
      << "the far wall was not stored";
  const cv::Mat after = map.FullCells();
  cv::Mat first_room = cv::Mat::zeros(after.size(), CV_8U);
  first_room(cv::Rect(map.width() / 2 - 90, map.height() / 2 - 70, 170, 140)).setTo(255);  // x < 4.5 m: the far scan stops at x = 10
  EXPECT_EQ(cv::countNonZero((before != after) & first_room), 0) << "growing the cells held changed written cells";
  EXPECT_LT(map.MemoryBytes(), all / 4);
}

// Local map bytes written by hand: format 2 (before the known rectangle) holds the whole grid
// `units` (CV_8S), format 3 the cells `units` of `rect` only; the header is `header`'s.
std::vector<uint8_t> MapBytes(const LocalMap& header, uint8_t format, const cv::Mat& units, const cv::Rect& rect = {},
                              const std::vector<int>& png_params = {}, const cv::Mat& sessions = {}) {
  std::vector<uint8_t> bytes = {'L', 'M', 'L', 'M', format};
  auto put = [&](const auto& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(v));
  };
  put(header.id()), put(header.anchor()), put(header.session()), put(header.created_stamp()), put(header.version());
  put(header.resolution()), put(0.0), put(0.0), put(0.0);
  put(static_cast<int32_t>(header.width())), put(static_cast<int32_t>(header.height()));
  if (format >= 3) {
    for (int v : {rect.x, rect.y, rect.width, rect.height}) put(static_cast<int32_t>(v));
  }
  cv::Mat shifted;
  units.convertTo(shifted, CV_8U, 1.0, 127.0);
  std::vector<uint8_t> png;
  EXPECT_TRUE(cv::imencode(".png", shifted, png, png_params));
  if (format >= 4) put(static_cast<uint32_t>(png.size()));  // then the sessions' PNG after the cells'
  bytes.insert(bytes.end(), png.begin(), png.end());
  if (format >= 4) {
    std::vector<uint8_t> sessions_png;
    EXPECT_TRUE(cv::imencode(".png", sessions, sessions_png, png_params));
    bytes.insert(bytes.end(), sessions_png.begin(), sessions_png.end());
  }
  return bytes;
}

// With cell sessions every cell records the session of the last scan cast through it: a second
// session's scan over part of the map changes those cells' session only, and the sessions survive
// the store's bytes (format 4), packed or not; a map loaded from format 3 reads its own session at
// every known cell. Without them (the default) a map holds and writes its log-odds alone
// (format 3, as before sessions), reads its own session at every known cell, and drops the
// sessions of format-4 bytes.
TEST(LocalMap, CellsRecordTheSessionOfTheirLastScan) {
  testing_data::SyntheticWorld world;
  world.AddBox(-4.0, -3.0, 4.0, 3.0);
  LocalMapOptions with = TenMetres();
  with.cell_sessions = true;
  LocalMap map(2, 4, 3, 0.0, with);
  const geometry::Pose2 left(-2.0, 0.0, 0.0), right(2.5, 0.5, 0.0);
  map.Integrate(world.Scan(left, 361, 2 * M_PI - 0.02, 2.0), left);  // the map's own session, 3
  const cv::Mat first = map.FullCells().clone();
  map.Integrate(world.Scan(right, 361, 2 * M_PI - 0.02, 2.0), right, 7);
  const cv::Mat second = map.FullCells();
  size_t sevens = 0, threes = 0;
  for (int r = 0; r < map.height(); ++r) {
    for (int c = 0; c < map.width(); ++c) {
      const int session = map.CellSession(c, r);
      if (second.at<int8_t>(r, c) != first.at<int8_t>(r, c)) {
        EXPECT_EQ(session, 7) << c << ", " << r;
      } else if (first.at<int8_t>(r, c) != 0 && session == 3) {
        ++threes;
      }
      sevens += session == 7;
      if (second.at<int8_t>(r, c) == 0 && first.at<int8_t>(r, c) == 0) {
        EXPECT_EQ(session, 0);
      }
    }
  }
  EXPECT_GT(sevens, 100u);
  EXPECT_GT(threes, 100u) << "the left part, out of the second scan's 2 m, keeps session 3";
  const std::vector<uint8_t> bytes = map.Serialize();
  EXPECT_EQ(bytes[4], 4);
  for (bool packed : {false, true}) {
    const LocalMap back = LocalMap::Deserialize(bytes, with, packed);
    EXPECT_EQ(cv::countNonZero(back.KnownSessions() != map.KnownSessions()), 0) << packed;
    EXPECT_EQ(cv::countNonZero(back.FullCells() != map.FullCells()), 0) << packed;
    EXPECT_EQ(back.Serialize(), bytes) << packed;
  }
  // Format-4 bytes of a wider rectangle (zero units around the known cells), as an older writer
  // could leave: the known cells and their sessions load, encoded again.
  const cv::Rect known = map.known_bounds();
  const cv::Rect wide = cv::Rect(known.x - 3, known.y - 2, known.width + 6, known.height + 5) &
                        cv::Rect(0, 0, map.width(), map.height());
  ASSERT_NE(wide, known);
  cv::Mat wide_units(wide.size(), CV_8S, cv::Scalar(0)), wide_sessions(wide.size(), CV_16U, cv::Scalar(0));
  map.KnownCells().copyTo(wide_units(known - wide.tl()));
  map.KnownSessions().copyTo(wide_sessions(known - wide.tl()));
  for (bool packed : {false, true}) {
    const LocalMap back = LocalMap::Deserialize(MapBytes(map, 4, wide_units, wide, {}, wide_sessions), with, packed);
    EXPECT_EQ(back.known_bounds(), known);
    EXPECT_EQ(cv::countNonZero(back.KnownSessions() != map.KnownSessions()), 0) << packed;
    EXPECT_EQ(cv::countNonZero(back.FullCells() != map.FullCells()), 0) << packed;
  }
  // Damaged sessions (the bytes cut short) are refused.
  EXPECT_THROW(LocalMap::Deserialize(std::vector<uint8_t>(bytes.begin(), bytes.end() - 20), with), std::runtime_error);
  const auto own_session_at_known_cells = [](const LocalMap& m, int session) {
    const cv::Mat sessions = m.KnownSessions(), known = m.KnownCells();
    EXPECT_EQ(cv::countNonZero((sessions != session) & (known != 0)), 0);
    EXPECT_EQ(cv::countNonZero((sessions != 0) & (known == 0)), 0);
  };
  own_session_at_known_cells(LocalMap::Deserialize(MapBytes(map, 3, map.KnownCells(), map.known_bounds()), with), 3);
  // Without cell sessions: the same cells, format 3, the map's own session.
  for (bool packed : {false, true}) {
    const LocalMap plain = LocalMap::Deserialize(bytes, TenMetres(), packed);
    EXPECT_EQ(cv::countNonZero(plain.FullCells() != map.FullCells()), 0) << packed;
    own_session_at_known_cells(plain, 3);
    const std::vector<uint8_t> plain_bytes = plain.Serialize();
    EXPECT_EQ(plain_bytes[4], 3);
    EXPECT_LT(plain_bytes.size(), bytes.size());
  }
  LocalMap plain(2, 4, 3, 0.0, TenMetres());
  plain.Integrate(world.Scan(left, 361, 2 * M_PI - 0.02, 2.0), left, 7);
  EXPECT_EQ(plain.MemoryBytes(), static_cast<size_t>(plain.stored_bounds().area())) << "one byte a cell";
  own_session_at_known_cells(plain, 3);
}

// Stores written before the known-rectangle format (2) hold the whole grid: they still load, and
// give the same cells as the map they were written from.
TEST(LocalMap, ReadsTheWholeGridFormat) {
  LocalMap map(5, 9, 1, 10.0, TenMetres());
  map.Integrate(SingleBeam(2.0f), geometry::Pose2(0.05, 0.05, 0.0));
  const LocalMap back = LocalMap::Deserialize(MapBytes(map, 2, map.FullCells()), TenMetres());
  EXPECT_EQ(back.id(), 5);
  EXPECT_EQ(back.known_bounds(), map.known_bounds());
  EXPECT_EQ(cv::countNonZero(back.FullCells() != map.FullCells()), 0);
  EXPECT_LE(back.MemoryBytes(), map.MemoryBytes());
}

// A known rectangle of 2 x 3 cells whose mask OpenCV 4.6's cv::boundingRect measures one column
// wide (opencv#24217; found by review): loading keeps every cell, and the known rectangle holds
// them all.
TEST(LocalMap, LoadingKeepsCellsThatOpenCvsBoundingRectMisses) {
  const LocalMap header(6, 9, 1, 10.0, TenMetres());
  const cv::Mat block = (cv::Mat_<int8_t>(3, 2) << -80, 0, -8, -80, -72, 0);
  const LocalMap back = LocalMap::Deserialize(MapBytes(header, 3, block, cv::Rect(30, 40, 2, 3)), TenMetres());
  EXPECT_EQ(back.known_bounds(), cv::Rect(30, 40, 2, 3));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 2; ++c) EXPECT_EQ(back.Units(30 + c, 40 + r), block.at<int8_t>(r, c)) << r << ", " << c;
}

// A packed map holds its cells in a part of the memory and gives them back exactly: the same
// counts, cells, known rectangle and store bytes, the same version; single cells are refused
// until it is unpacked.
TEST(LocalMap, APackedMapKeepsEveryCellInAFractionOfTheMemory) {
  LocalMap map = RoomMap();
  const cv::Mat cells = map.FullCells();
  const std::vector<uint8_t> bytes = map.Serialize();
  const size_t occupied = map.CountCells(grid::CellState::kOccupied), free = map.CountCells(grid::CellState::kFree);
  const size_t unpacked_bytes = map.MemoryBytes();
  const uint64_t version = map.version();
  const cv::Rect known = map.known_bounds();
  map.Pack();
  ASSERT_TRUE(map.packed());
  EXPECT_LT(map.MemoryBytes(), unpacked_bytes / 3);  // a quarter here; a real store's maps, an eighteenth
  EXPECT_TRUE(map.stored_bounds().empty());
  EXPECT_EQ(map.version(), version);
  EXPECT_EQ(map.known_bounds(), known);
  EXPECT_EQ(map.CountCells(grid::CellState::kOccupied), occupied);
  EXPECT_EQ(map.CountCells(grid::CellState::kFree), free);
  EXPECT_EQ(cv::countNonZero(map.FullCells() != cells), 0);
  EXPECT_EQ(cv::countNonZero(map.KnownCells() != cells(known)), 0);
  EXPECT_EQ(map.Serialize(), bytes);
  EXPECT_THROW(map.Units(known.x, known.y), std::logic_error);
  EXPECT_THROW(map.State(known.x, known.y), std::logic_error);
  map.Pack();  // again: nothing changes
  EXPECT_EQ(map.Serialize(), bytes);
  map.Unpack();
  EXPECT_FALSE(map.packed());
  EXPECT_GE(map.MemoryBytes(), static_cast<size_t>(known.area()));  // the cells again, in whole blocks
  EXPECT_EQ(cv::countNonZero(map.FullCells() != cells), 0);
  EXPECT_EQ(map.Units(known.x + known.width / 2, known.y + known.height / 2),
            cells.at<int8_t>(known.y + known.height / 2, known.x + known.width / 2));
  EXPECT_EQ(map.version(), version);
  // A map never written holds nothing either way.
  LocalMap empty(1, 1, 0, 0.0, TenMetres());
  empty.Pack();
  EXPECT_FALSE(empty.packed());
  EXPECT_EQ(empty.MemoryBytes(), 0u);
  EXPECT_EQ(empty.Units(3, 4), 0);
}

// Casting into a packed map unpacks it and gives the cells of the same cast into the unpacked
// map; a copy of the packed map (what AdaptiveLocalMaps keeps of a restored map) stays as it was,
// and resetting to it takes its cells back packed.
TEST(LocalMap, CastingIntoAPackedMapIsCastingIntoTheMap) {
  LocalMap plain = RoomMap();
  LocalMap packed = plain.Copy();
  packed.Pack();
  const LocalMap as_loaded = packed.Copy();
  ASSERT_TRUE(as_loaded.packed());
  const cv::Mat loaded_cells = as_loaded.FullCells();
  testing_data::SyntheticWorld world;
  world.AddBox(-1.0, -4.0, 6.0, 1.0);
  const geometry::Pose2 robot(1.5, -1.0, 0.2);
  const sensor::LaserScan scan = world.Scan(robot, 361, 2 * M_PI - 0.02, 10.0);
  plain.Integrate(scan, robot);
  packed.Integrate(scan, robot);
  EXPECT_FALSE(packed.packed());
  EXPECT_EQ(packed.version(), plain.version());
  EXPECT_EQ(packed.known_bounds(), plain.known_bounds());
  EXPECT_EQ(cv::countNonZero(packed.FullCells() != plain.FullCells()), 0);
  EXPECT_GT(cv::countNonZero(packed.FullCells() != loaded_cells), 100);
  EXPECT_EQ(cv::countNonZero(as_loaded.FullCells() != loaded_cells), 0);
  packed.ResetCells(as_loaded);
  EXPECT_TRUE(packed.packed());
  EXPECT_EQ(cv::countNonZero(packed.FullCells() != loaded_cells), 0);
  EXPECT_GT(packed.version(), plain.version());
}

// The store loads maps packed: the same cells and bytes as an unpacked load, the bytes given kept
// (no second encoding) when they hold exactly the known cells, and damage refused just the same.
TEST(LocalMap, DeserializingPackedChecksTheCellsAndKeepsTheBytes) {
  const LocalMap map = RoomMap();
  const std::vector<uint8_t> bytes = map.Serialize();
  const LocalMap unpacked = LocalMap::Deserialize(bytes, LocalMapOptions{});
  const LocalMap packed = LocalMap::Deserialize(bytes, LocalMapOptions{}, true);
  ASSERT_TRUE(packed.packed());
  EXPECT_FALSE(unpacked.packed());
  EXPECT_EQ(packed.Serialize(), bytes);
  EXPECT_EQ(packed.known_bounds(), unpacked.known_bounds());
  EXPECT_EQ(cv::countNonZero(packed.FullCells() != unpacked.FullCells()), 0);
  EXPECT_LT(packed.MemoryBytes(), bytes.size());
  // The whole-grid format: the known cells are encoded again, and the same.
  const LocalMap old = LocalMap::Deserialize(MapBytes(map, 2, map.FullCells()), LocalMapOptions{}, true);
  ASSERT_TRUE(old.packed());
  EXPECT_EQ(old.known_bounds(), map.known_bounds());
  EXPECT_EQ(cv::countNonZero(old.FullCells() != map.FullCells()), 0);
  std::vector<uint8_t> damaged(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
  EXPECT_THROW(LocalMap::Deserialize(damaged, LocalMapOptions{}, true), std::runtime_error);
}

// An unpacked map keeps the bytes it was loaded from until a scan changes its cells: saving it
// (or packing it again) writes those bytes, not a second encoding. The bytes here are PNG without
// compression, which Serialize's own encoding never gives, so only kept bytes can match them.
TEST(LocalMap, AMapSavesTheBytesItWasLoadedFromUntilItsCellsChange) {
  const LocalMap room = RoomMap();
  const std::vector<uint8_t> loaded = MapBytes(room, 3, room.KnownCells(), room.known_bounds(), {cv::IMWRITE_PNG_COMPRESSION, 0});
  ASSERT_NE(loaded, room.Serialize());
  const LocalMap as_loaded = LocalMap::Deserialize(loaded, LocalMapOptions{}, true);
  LocalMap map = as_loaded.Copy();
  map.Unpack();
  ASSERT_FALSE(map.packed());
  EXPECT_EQ(map.Serialize(), loaded);
  EXPECT_GT(map.MemoryBytes(), static_cast<size_t>(room.known_bounds().area()));  // the cells and the bytes
  map.Pack();
  EXPECT_EQ(map.Serialize(), loaded);
  map.Unpack();
  // A scan changes the cells: the bytes go, and the map is encoded again, cell for cell.
  testing_data::SyntheticWorld world;
  world.AddBox(-1.0, -4.0, 6.0, 1.0);
  const geometry::Pose2 robot(1.5, -1.0, 0.2);
  map.Integrate(world.Scan(robot, 361, 2 * M_PI - 0.02, 10.0), robot);
  const size_t cells_only = map.MemoryBytes();
  const std::vector<uint8_t> changed = map.Serialize();
  EXPECT_NE(changed, loaded);
  EXPECT_EQ(cv::countNonZero(LocalMap::Deserialize(changed, LocalMapOptions{}).FullCells() != map.FullCells()), 0);
  EXPECT_EQ(map.MemoryBytes(), cells_only);  // saving keeps nothing
  // Back to the cells as loaded (a rebuild's start): their bytes come back with them, under the
  // bumped version.
  map.ResetCells(as_loaded);
  const std::vector<uint8_t> reset = MapBytes(map, 3, room.KnownCells(), room.known_bounds(), {cv::IMWRITE_PNG_COMPRESSION, 0});
  EXPECT_EQ(map.Serialize(), reset);
  map.Unpack();
  EXPECT_EQ(map.Serialize(), reset);
  // Cleared, the map holds nothing to keep.
  map.Clear();
  EXPECT_EQ(map.MemoryBytes(), 0u);
  EXPECT_TRUE(map.known_bounds().empty());
}

}  // namespace
}  // namespace local_maps
}  // namespace lifelong_mapping
