// The map store: a round trip keeps every node, edge, scan, local-map cell and session; a save
// killed (kill -9) at random moments in a forked child leaves the previous or the new map, never a
// broken one; foreign, damaged and newer files are refused and left byte for byte as they were.
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include "lifelong_mapping/store/map_store.h"
#include "synthetic_world.h"
#include "temp_dir.h"

namespace lifelong_mapping {
namespace store {
namespace {

std::string TempPath(const std::string& name) {
  const std::string path = testing_files::TempFile("store_" + name);
  for (const std::string& p : {path, path + "-journal"}) std::filesystem::remove(p);
  return path;
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A snapshot of `nodes` keyframes along a corridor with their scans, a loop closure, and local maps.
MapSnapshot MakeSnapshot(int nodes, int32_t session) {
  testing_data::SyntheticWorld world = testing_data::OfficeFloor();
  MapSnapshot s;
  local_maps::LocalMapOptions options;
  options.size = 8.0;
  for (int i = 0; i < nodes; ++i) {
    pose_graph::Node node;
    node.id = i;
    node.session = session;
    node.stamp = 100.0 + i;
    node.pose = geometry::Pose2(-8.0 + 0.3 * i, 0.1 * std::sin(i), 0.05 * i);
    s.graph.AddNode(node);
    s.scans[i] = world.Scan(node.pose, 181, M_PI, 8.0);
    s.scans[i].stamp = node.stamp;
    // Every stored field away from its default, so that a field the store drops shows.
    s.scans[i].sensor_pose = geometry::Pose2(0.12, -0.03, 0.02);
    s.scans[i].has_odometry = (i % 3) != 0;
    s.scans[i].odometry = geometry::Pose2(1.5 + 0.29 * i, -0.4 + 0.01 * i, 0.3 - 0.049 * i);
    if (i > 0) {
      pose_graph::Edge edge;
      edge.from = i - 1;
      edge.to = i;
      edge.measurement = geometry::Between(s.graph.node(i - 1).pose, node.pose);
      edge.information << 400 + i, 1, 0.5, 1, 300, 0.25, 0.5, 0.25, 900;
      s.graph.AddEdge(edge);
    }
  }
  pose_graph::Edge loop;
  loop.from = 0;
  loop.to = nodes - 1;
  loop.measurement = geometry::Between(s.graph.node(0).pose, s.graph.node(nodes - 1).pose);
  loop.type = pose_graph::EdgeType::kLoopClosure;
  s.graph.AddEdge(loop);
  for (int k = 0; k < nodes; k += 5) {
    s.local_maps.emplace_back(k, k, session, 100.0 + k, options, geometry::Pose2(0.01, -0.02, -0.05 * k));
    for (int j = k; j < std::min(nodes, k + 5); ++j) {
      s.local_maps.back().Integrate(s.scans[j], geometry::Between(s.graph.node(k).pose, s.graph.node(j).pose));
    }
  }
  s.sessions.push_back({session, 1000.0, 2000.0, "mission " + std::to_string(session)});
  return s;
}

void ExpectSame(const MapSnapshot& a, const MapSnapshot& b) {
  ASSERT_EQ(a.graph.nodes().size(), b.graph.nodes().size());
  for (const auto& [id, n] : a.graph.nodes()) {
    ASSERT_TRUE(b.graph.HasNode(id)) << "node " << id;
    const auto& m = b.graph.node(id);
    EXPECT_EQ(n.session, m.session);
    EXPECT_EQ(n.stamp, m.stamp);
    EXPECT_EQ(n.pose.vector(), m.pose.vector()) << "node " << id;
    EXPECT_EQ(n.fixed, m.fixed);
  }
  ASSERT_EQ(a.graph.edges().size(), b.graph.edges().size());
  for (size_t i = 0; i < a.graph.edges().size(); ++i) {
    const auto& e = a.graph.edges()[i];
    const auto& f = b.graph.edges()[i];
    EXPECT_EQ(e.from, f.from);
    EXPECT_EQ(e.to, f.to);
    EXPECT_EQ(e.type, f.type);
    EXPECT_EQ(e.measurement.vector(), f.measurement.vector()) << "edge " << i;
    EXPECT_EQ(e.information, f.information);
  }
  ASSERT_EQ(a.scans.size(), b.scans.size());
  for (const auto& [id, scan] : a.scans) {
    ASSERT_TRUE(b.scans.count(id)) << "scan of node " << id;
    const sensor::LaserScan& other = b.scans.at(id);
    EXPECT_EQ(scan.ranges, other.ranges);
    EXPECT_EQ(scan.stamp, other.stamp);
    EXPECT_EQ(scan.angle_min, other.angle_min);
    EXPECT_EQ(scan.angle_increment, other.angle_increment);
    EXPECT_EQ(scan.range_min, other.range_min);
    EXPECT_EQ(scan.range_max, other.range_max);
    EXPECT_EQ(scan.sensor_pose.vector(), other.sensor_pose.vector());
    EXPECT_EQ(scan.has_odometry, other.has_odometry);
    EXPECT_EQ(scan.odometry.vector(), other.odometry.vector());
  }
  ASSERT_EQ(a.local_maps.size(), b.local_maps.size());
  for (size_t i = 0; i < a.local_maps.size(); ++i) {
    const auto& m = a.local_maps[i];
    const auto& n = b.local_maps[i];
    EXPECT_EQ(m.id(), n.id());
    EXPECT_EQ(m.anchor(), n.anchor());
    EXPECT_EQ(m.session(), n.session());
    EXPECT_EQ(m.created_stamp(), n.created_stamp());
    EXPECT_EQ(m.version(), n.version());
    EXPECT_EQ(m.frame_in_anchor().vector(), n.frame_in_anchor().vector());
    EXPECT_EQ(cv::countNonZero(m.FullCells() != n.FullCells()), 0) << "local map " << m.id() << " lost cells";
  }
  ASSERT_EQ(a.sessions.size(), b.sessions.size());
  for (size_t i = 0; i < a.sessions.size(); ++i) {
    EXPECT_EQ(a.sessions[i].id, b.sessions[i].id);
    EXPECT_EQ(a.sessions[i].started, b.sessions[i].started);
    EXPECT_EQ(a.sessions[i].ended, b.sessions[i].ended);
    EXPECT_EQ(a.sessions[i].note, b.sessions[i].note);
  }
}

// `call` must throw StoreError, its message holding `expected` (`if_taken` says what went wrong
// otherwise); returns the message.
template <typename Call>
std::string ExpectStoreError(Call call, const std::string& if_taken, const std::string& expected) {
  try {
    call();
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    return e.what();
  }
  ADD_FAILURE() << if_taken;
  return "";
}

void Exec(const std::string& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

// What a save of schema 2 left: the tables without their crc columns.
constexpr const char* kToSchemaTwo =
    "ALTER TABLE sessions DROP COLUMN crc; ALTER TABLE nodes DROP COLUMN crc; ALTER TABLE edges DROP COLUMN crc; "
    "ALTER TABLE scans DROP COLUMN crc; ALTER TABLE local_maps DROP COLUMN crc; PRAGMA user_version=2;";

int UserVersion(const std::string& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* version = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &version, nullptr), SQLITE_OK);
  const int value = sqlite3_step(version) == SQLITE_ROW ? sqlite3_column_int(version, 0) : -1;
  sqlite3_finalize(version);
  sqlite3_close(db);
  return value;
}

// Flips bit 0 of byte `offset` of the blob in `column` of the row `where` selects, as a fault of
// the disk would (the row's other values and the file's structure stay intact).
void FlipBlobBit(const std::string& path, const std::string& table, const std::string& column, const std::string& where,
                 size_t offset) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* read = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, ("SELECT " + column + " FROM " + table + " WHERE " + where).c_str(), -1, &read, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(read), SQLITE_ROW);
  const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(read, 0));
  std::vector<uint8_t> blob(p, p + sqlite3_column_bytes(read, 0));
  sqlite3_finalize(read);
  ASSERT_LT(offset, blob.size());
  blob[offset] ^= 1;
  sqlite3_stmt* write = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, ("UPDATE " + table + " SET " + column + " = ? WHERE " + where).c_str(), -1, &write, nullptr), SQLITE_OK);
  sqlite3_bind_blob(write, 1, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(write), SQLITE_DONE);
  sqlite3_finalize(write);
  sqlite3_close(db);
}

TEST(MapStore, RoundTripKeepsEveryCellAndEveryEdge) {
  const std::string path = TempPath("round_trip.db");
  EXPECT_FALSE(StoreExists(path));
  const MapSnapshot saved = MakeSnapshot(40, 3);
  EXPECT_EQ(SaveStore(path, saved), 1);
  EXPECT_TRUE(StoreExists(path));
  EXPECT_EQ(LoadStore(path, {}).generation, 1);
  MapSnapshot with_empty = saved;  // and a map never written, which has nothing to pack
  with_empty.local_maps.emplace_back(1000, 3, 3, 0.0, with_empty.local_maps.front().options());
  with_empty.generation = 1;  // each save below is of the map the one before it left
  EXPECT_EQ(SaveStore(path, with_empty), 2);
  const MapSnapshot back = LoadStore(path, {});
  EXPECT_EQ(back.generation, 2);
  ExpectSame(with_empty, back);
  EXPECT_FALSE(back.local_maps.back().packed());
  // The maps come back packed (until a scan is cast into one), with the bytes they were saved as.
  for (size_t i = 0; i < back.local_maps.size(); ++i) {
    EXPECT_EQ(back.local_maps[i].packed(), !with_empty.local_maps[i].known_bounds().empty()) << i;
    EXPECT_EQ(back.local_maps[i].Serialize(), with_empty.local_maps[i].Serialize()) << i;
  }
  // A merged island's released gauge stays released: the flags come back as saved, the first
  // node's included (PoseGraph::AddNode would fix it again).
  MapSnapshot merged = MakeSnapshot(20, 3);
  merged.graph.mutable_node(0).fixed = false;
  merged.graph.mutable_node(7).fixed = true;
  merged.generation = 2;
  SaveStore(path, merged);
  const MapSnapshot loaded = LoadStore(path, {});
  EXPECT_FALSE(loaded.graph.node(0).fixed);
  EXPECT_TRUE(loaded.graph.node(7).fixed);
  ExpectSame(merged, loaded);
  // A second save replaces the content (it does not append).
  MapSnapshot smaller = MakeSnapshot(12, 4);
  smaller.generation = 3;
  SaveStore(path, smaller);
  ExpectSame(smaller, LoadStore(path, {}));
  EXPECT_GT(StoreBytes(path), 0u);
}

TEST(MapStore, ASessionIsTakenByItsNodesOrByTheSessionLog) {
  MapSnapshot snapshot = MakeSnapshot(10, 3);
  snapshot.sessions.push_back({5, 3000.0, 3100.0, "a mission whose nodes a reduction dropped"});
  EXPECT_TRUE(SessionTaken(snapshot, 3));
  EXPECT_TRUE(SessionTaken(snapshot, 5));
  EXPECT_FALSE(SessionTaken(snapshot, 4));
  EXPECT_EQ(NextSession(snapshot), 6);
  EXPECT_FALSE(SessionTaken(MapSnapshot(), 0));
  EXPECT_THROW(RequireNewSession(snapshot, 5, "map.db"), std::invalid_argument);
  EXPECT_NO_THROW(RequireNewSession(snapshot, 4, "map.db"));
}

TEST(MapStore, ASaveKilledAtAnyMomentLeavesThePreviousOrTheNewMap) {
  const std::string path = TempPath("killed.db");
  const MapSnapshot a = MakeSnapshot(120, 1), b = MakeSnapshot(60, 2);
  // How long a save takes on this machine: each kill comes within that time after the child's
  // 0th to 3rd completed save, so that it lands mostly inside the next save (and both versions are
  // seen) on a slow machine as on a fast one.
  MapSnapshot again = a;
  again.generation = SaveStore(path, a);
  const auto start = std::chrono::steady_clock::now();
  SaveStore(path, again);
  const long save_us = std::max<long>(
      1000, std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start).count());
  std::mt19937 rng(7);
  std::uniform_int_distribution<long> delay_us(0, save_us);
  int saw_a = 0, saw_b = 0, interrupted = 0;
  for (int trial = 0; trial < 12; ++trial) {
    int saved[2];  // the child writes a byte after each save it completed
    ASSERT_EQ(pipe(saved), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(saved[0]);
      try {  // until killed, each save of the map the one before left (the kill may have left either)
        int64_t generation = LoadStore(path, {}).generation;
        for (int i = 0;; ++i) {
          MapSnapshot next = i % 2 == 0 ? b : a;
          next.generation = generation;
          generation = SaveStore(path, next);
          if (write(saved[1], "s", 1) != 1) break;
        }
      } catch (...) {  // never back into the test runner: the parent sees the pipe close
      }
      _exit(1);
    }
    close(saved[1]);
    for (int done = 0; done < trial % 4; ++done) {
      char byte = 0;
      ASSERT_EQ(read(saved[0], &byte, 1), 1) << "trial " << trial << ": the saving child stopped by itself";
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    close(saved[0]);
    ASSERT_TRUE(WIFSIGNALED(status)) << "trial " << trial << ": the saving child ended by itself";
    interrupted += std::filesystem::exists(path + "-journal");  // killed inside a transaction
    MapSnapshot loaded;
    ASSERT_NO_THROW(ASSERT_TRUE(StoreExists(path))) << "trial " << trial << ": the store is refused after the kill";
    ASSERT_NO_THROW(loaded = LoadStore(path, {})) << "trial " << trial;
    ASSERT_TRUE(loaded.graph.nodes().size() == 120 || loaded.graph.nodes().size() == 60) << loaded.graph.nodes().size();
    if (loaded.graph.nodes().size() == 120) {
      ExpectSame(a, loaded);
      ++saw_a;
    } else {
      ExpectSame(b, loaded);
      ++saw_b;
    }
  }
  // The child saves without pause, so most kills land inside a save (a hot journal is left), and
  // both versions are seen.
  EXPECT_GT(interrupted, 3) << "the kills did not interrupt saves; the test proves nothing";
  EXPECT_GT(saw_a, 0);
  EXPECT_GT(saw_b, 0);
  std::printf("[          ] 12 kills (a save: %ld us): %d inside a save, loaded the 120-node map %d times, the 60-node map %d times\n",
              save_us, interrupted, saw_a, saw_b);
}

TEST(MapStore, ForeignDamagedAndNewerFilesAreRefusedAndLeftUntouched) {
  const MapSnapshot snapshot = MakeSnapshot(10, 0);
  // Not SQLite at all.
  const std::string text = TempPath("notes.txt");
  std::ofstream(text) << "shopping list: milk, eggs, a laser scanner\n";
  const std::string text_before = Bytes(text);
  EXPECT_THROW(LoadStore(text, {}), StoreError);
  ExpectStoreError([&] { SaveStore(text, snapshot); }, "saved over a text file", "not a");
  EXPECT_EQ(Bytes(text), text_before);
  // Another application's SQLite database.
  const std::string other = TempPath("other.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE contacts (name TEXT); INSERT INTO contacts VALUES ('Ada');", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  const std::string other_before = Bytes(other);
  ExpectStoreError([&] { SaveStore(other, snapshot); }, "saved over another application's database",
                   "another application");
  EXPECT_EQ(Bytes(other), other_before);
  // A store with a newer schema.
  const std::string newer = TempPath("newer.db");
  SaveStore(newer, snapshot);
  ASSERT_EQ(sqlite3_open(newer.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, ("PRAGMA user_version=" + std::to_string(kSchemaVersion + 1)).c_str(), nullptr, nullptr, nullptr);
  sqlite3_close(db);
  ExpectStoreError([&] { LoadStore(newer, {}); }, "loaded a newer schema", "newer");
  // A damaged store: bytes overwritten in the middle.
  const std::string damaged = TempPath("damaged.db");
  SaveStore(damaged, MakeSnapshot(80, 0));
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(damaged) / 2));
    const std::string garbage(8192, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const std::string damaged_before = Bytes(damaged);
  EXPECT_THROW(LoadStore(damaged, {}), StoreError);
  EXPECT_THROW(SaveStore(damaged, snapshot), StoreError);
  EXPECT_EQ(Bytes(damaged), damaged_before);
  EXPECT_THROW(LoadStore(TempPath("missing.db"), {}), StoreError);
  // A file of no bytes (`touch map.db`) is a new store: nothing saved in it, a save fills it.
  const std::string touched = TempPath("touched.db");
  std::ofstream{touched};
  ASSERT_TRUE(std::filesystem::exists(touched));
  EXPECT_FALSE(StoreExists(touched));
  SaveStore(touched, snapshot);
  EXPECT_TRUE(StoreExists(touched));
  ExpectSame(snapshot, LoadStore(touched, {}));
  // A store that lost a node another row names: refused with what is missing, left as it was.
  const auto expect_refused = [](const std::string& store, const std::string& sql, const std::string& message) {
    sqlite3* handle = nullptr;
    ASSERT_EQ(sqlite3_open(store.c_str(), &handle), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(handle, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(handle);
    sqlite3_close(handle);
    const std::string before = Bytes(store);
    ExpectStoreError([&] { LoadStore(store, {}); }, std::string("loaded a store after: ") + sql, message);
    EXPECT_EQ(Bytes(store), before);
  };
  const std::string lost = TempPath("lost_node.db");
  SaveStore(lost, MakeSnapshot(20, 0));  // local maps anchored at nodes 0, 5, 10, 15
  expect_refused(lost, "DELETE FROM nodes WHERE id = 5; DELETE FROM edges WHERE from_id = 5 OR to_id = 5;",
                 "the scan of node 5 has no node");
  expect_refused(lost, "DELETE FROM scans WHERE node_id = 5;", "anchored to node 5");
  // Values no save writes: an unknown edge type, a session beyond 32 bits, a local map under another's row.
  const std::vector<std::pair<std::string, std::string>> odd_values = {
      {"UPDATE edges SET type = 99 WHERE position = 3;", "unknown type 99"},
      {"UPDATE nodes SET session = 4294967296 WHERE id = 2;", "session of node 2 is 4294967296, beyond a 32-bit"},
      {"UPDATE sessions SET id = -4294967296;", "session id is -4294967296, beyond a 32-bit"},
      {"UPDATE local_maps SET id = 77 WHERE id = 5;", "the row of local map 77 holds local map 5"},
      // Blobs SQLite holds intact but no save wrote: cut short, or their end overwritten.
      {"UPDATE local_maps SET data = substr(data, 1, length(data) / 2) WHERE id = 5;", "local map 5: corrupt cell data"},
      {"UPDATE local_maps SET data = substr(data, 1, length(data) - 24) || randomblob(24) WHERE id = 10;",
       "local map 10: corrupt cell data"},
      {"UPDATE scans SET data = substr(data, 1, length(data) - 6) WHERE node_id = 7;", "the scan of node 7"},
      {"UPDATE edges SET information = substr(information, 1, 40) WHERE position = 2;", "information matrix is damaged"}};
  // Schema 3 finds each by the row's checksum; a store of schema 2, which has none, by the check
  // of the value itself.
  for (size_t i = 0; i < odd_values.size(); ++i) {
    const std::string odd = TempPath("odd_values_" + std::to_string(i) + ".db");
    SaveStore(odd, MakeSnapshot(20, 0));
    expect_refused(odd, odd_values[i].first, "does not match its checksum");
    const std::string odd_v2 = TempPath("odd_values_v2_" + std::to_string(i) + ".db");
    SaveStore(odd_v2, MakeSnapshot(20, 0));
    Exec(odd_v2, kToSchemaTwo);
    expect_refused(odd_v2, odd_values[i].first, odd_values[i].second);
  }
  // SQLite's own tables (ANALYZE writes sqlite_stat1) are not a foreign layout.
  const std::string analyzed = TempPath("analyzed.db");
  SaveStore(analyzed, snapshot);
  {
    sqlite3* handle = nullptr;
    ASSERT_EQ(sqlite3_open(analyzed.c_str(), &handle), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(handle, "CREATE INDEX by_session ON nodes(session); ANALYZE;", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(handle);
  }
  const MapSnapshot analyzed_back = LoadStore(analyzed, {});
  ExpectSame(snapshot, analyzed_back);
  // Saved over again with the index there: the same content back, one generation on.
  const int64_t generation = SaveStore(analyzed, analyzed_back);
  EXPECT_EQ(generation, analyzed_back.generation + 1);
  const MapSnapshot saved_again = LoadStore(analyzed, {});
  ExpectSame(snapshot, saved_again);
  EXPECT_EQ(saved_again.generation, generation);
  // A table altered or dropped by hand: refused before anything is read, saying which.
  const std::string altered = TempPath("altered.db");
  SaveStore(altered, snapshot);
  expect_refused(altered, "ALTER TABLE local_maps RENAME COLUMN session TO mission;", "missing or altered: local_maps(");
  const std::string dropped = TempPath("dropped.db");
  SaveStore(dropped, snapshot);
  expect_refused(dropped, "DROP TABLE scans;", "missing or altered: scans(node_id INTEGER, data BLOB, crc INTEGER)");
  const std::string dropped_before = Bytes(dropped);
  EXPECT_THROW(SaveStore(dropped, snapshot), StoreError) << "saved over a store of another layout";
  EXPECT_EQ(Bytes(dropped), dropped_before);
}

// Two missions loaded from one store: the first to save wins, the second is refused (not saved
// over the first's mission), and saves once it has loaded the store again. A map that was not
// loaded from the store is refused too.
TEST(MapStore, TwoMissionsOnOneStoreDoNotSaveOverEachOther) {
  const std::string path = TempPath("two_missions.db");
  SaveStore(path, MakeSnapshot(30, 0));
  MapSnapshot a = LoadStore(path, {}), b = LoadStore(path, {});
  a.sessions.push_back({1, 10.0, 20.0, "mission a"});
  b.sessions.push_back({1, 10.0, 20.0, "mission b"});
  EXPECT_EQ(SaveStore(path, a), 2);
  const std::string after_a = Bytes(path);
  ExpectStoreError([&] { SaveStore(path, b); }, "b saved over a's mission",
                   "by another process since this map was loaded");
  EXPECT_EQ(Bytes(path), after_a);
  EXPECT_EQ(LoadStore(path, {}).sessions.back().note, "mission a");
  ExpectStoreError([&] { SaveStore(path, MakeSnapshot(5, 0)); }, "a map not loaded from the store saved over it",
                   "was not loaded from");
  // A map loaded from a later generation than the file holds (the file restored from a backup
  // meanwhile) is refused too.
  MapSnapshot ahead = LoadStore(path, {});
  ahead.generation += 5;
  ExpectStoreError([&] { SaveStore(path, ahead); }, "saved over a store older than the one loaded",
                   "holds an older map");
  MapSnapshot b_again = LoadStore(path, {});
  b_again.sessions.push_back({2, 30.0, 40.0, "mission b"});
  EXPECT_EQ(SaveStore(path, b_again), 3);
  const MapSnapshot both = LoadStore(path, {});
  ASSERT_EQ(both.sessions.size(), a.sessions.size() + 1);
  EXPECT_EQ(both.sessions[both.sessions.size() - 2].note, "mission a");
  EXPECT_EQ(both.sessions.back().note, "mission b");
}

// A value changed inside a row — which SQLite's integrity check does not see — is found by the
// row's checksum (schema 3): the load is refused, naming the row, and the file is left as it is.
// Every table but meta, reals, whole numbers, text and blobs; a change of 1e-12 m in a real.
TEST(MapStore, AValueChangedOnDiskIsRefusedNamingItsRow) {
  const std::string saved = TempPath("checksums.db");
  const MapSnapshot snapshot = MakeSnapshot(20, 2);
  SaveStore(saved, snapshot);
  ExpectSame(snapshot, LoadStore(saved, {}));
  struct Fault {
    std::function<void(const std::string&)> inflict;
    std::string named;
  };
  const std::vector<Fault> faults = {
      {[](const std::string& f) { Exec(f, "UPDATE nodes SET x = x + 1e-12 WHERE id = 7"); }, "the row of node 7 "},
      {[](const std::string& f) { Exec(f, "UPDATE nodes SET fixed = 1 WHERE id = 3"); }, "the row of node 3 "},
      {[](const std::string& f) { Exec(f, "UPDATE edges SET theta = -theta WHERE position = 4"); }, "the row of edge 4 -> 5 "},
      {[](const std::string& f) { FlipBlobBit(f, "edges", "information", "position = 9", 17); }, "the row of edge 9 -> 10 "},
      {[](const std::string& f) { FlipBlobBit(f, "scans", "data", "node_id = 11", 200); }, "the scan of node 11 "},
      {[](const std::string& f) { Exec(f, "UPDATE sessions SET note = 'mission 3' WHERE id = 2"); }, "the row of session 2 "},
      {[](const std::string& f) { Exec(f, "UPDATE local_maps SET anchor = 6 WHERE id = 5"); }, "the row of local map 5 "},
  };
  for (const Fault& fault : faults) {
    const std::string path = TempPath("checksums_fault.db");
    std::filesystem::copy_file(saved, path, std::filesystem::copy_options::overwrite_existing);
    fault.inflict(path);
    const std::string damaged = Bytes(path);
    const std::string message =
        ExpectStoreError([&] { LoadStore(path, {}); }, "loaded a store whose " + fault.named + "was changed", fault.named);
    EXPECT_NE(message.find("checksum"), std::string::npos) << message;
    EXPECT_EQ(Bytes(path), damaged) << "the damaged store was written to";
  }
}

// Reals SQLite does not keep as they were given: -0.0 (kept as the integer 0, read back as +0.0)
// and NaN (kept as NULL, read back as 0.0). Their rows still match their checksums, and they load
// as before the checksums did; a note with a NUL byte inside loads whole.
TEST(MapStore, NegativeZeroAndNanLoadAsSqliteKeepsThem) {
  const std::string path = TempPath("odd_reals.db");
  MapSnapshot snapshot = MakeSnapshot(6, 0);
  snapshot.graph.mutable_node(2).pose = geometry::Pose2(-0.0, 1.0, -0.0);  // Inverse(Pose2()) gives such zeros
  snapshot.graph.mutable_node(3).stamp = std::nan("");
  snapshot.sessions[0].note = std::string("mission\0zero", 12);
  SaveStore(path, snapshot);
  const MapSnapshot back = LoadStore(path, {});
  EXPECT_EQ(back.graph.node(2).pose.x, 0.0);
  EXPECT_FALSE(std::signbit(back.graph.node(2).pose.x)) << "SQLite returns +0.0";
  EXPECT_EQ(back.graph.node(3).stamp, 0.0) << "SQLite returns NULL, read as 0.0";
  EXPECT_EQ(back.sessions[0].note, snapshot.sessions[0].note);
  EXPECT_EQ(back.graph.node(4).pose.x, snapshot.graph.node(4).pose.x);
}

// A store of schema 2 (before the checksums) loads unchecked and its next save makes it schema 3.
TEST(MapStore, ASchemaTwoStoreLoadsAndIsUpgradedAtItsNextSave) {
  const std::string path = TempPath("schema2.db");
  const MapSnapshot snapshot = MakeSnapshot(15, 1);
  SaveStore(path, snapshot);
  Exec(path, kToSchemaTwo);
  ASSERT_EQ(UserVersion(path), 2);
  MapSnapshot old = LoadStore(path, {});
  ExpectSame(snapshot, old);
  EXPECT_EQ(old.generation, 1);
  EXPECT_EQ(SaveStore(path, old), 2);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  ExpectSame(snapshot, LoadStore(path, {}));
  Exec(path, "UPDATE nodes SET y = y + 1e-12 WHERE id = 2");  // checked again once upgraded
  ExpectStoreError([&] { LoadStore(path, {}); }, "an upgraded store is not checked", "the row of node 2 ");
}

// A store of schema 1 (before the save count) loads, as generation 0, and its next save makes
// it schema 3. An SQLite file without tables but with a user_version of its own is foreign.
TEST(MapStore, ASchemaOneStoreLoadsAndIsUpgradedAtItsNextSave) {
  const std::string path = TempPath("schema1.db");
  const MapSnapshot snapshot = MakeSnapshot(25, 1);
  SaveStore(path, snapshot);
  const auto exec = Exec;
  exec(path, kToSchemaTwo);
  exec(path, "DROP TABLE meta; PRAGMA user_version=1;");  // what a schema 1 save left
  const std::string v1 = Bytes(path);
  EXPECT_THROW(SaveStore(path, MakeSnapshot(5, 0)), StoreError) << "a map not loaded from it saved over a schema 1 store";
  EXPECT_EQ(Bytes(path), v1);
  MapSnapshot old = LoadStore(path, {});
  EXPECT_EQ(old.generation, 0);
  ExpectSame(snapshot, old);
  EXPECT_EQ(SaveStore(path, old), 1);
  EXPECT_EQ(UserVersion(path), kSchemaVersion);
  ExpectSame(snapshot, LoadStore(path, {}));

  const std::string foreign = TempPath("user_version_only.db");
  exec(foreign, "PRAGMA user_version=7;");
  const std::string before = Bytes(foreign);
  EXPECT_THROW(SaveStore(foreign, snapshot), StoreError);
  EXPECT_THROW(StoreExists(foreign), StoreError);
  EXPECT_EQ(Bytes(foreign), before);
}

// A store another process holds locked is refused as locked, not as damaged; a store's folder
// that does not exist is found before a mission, by RequireWritable.
TEST(MapStore, ALockedStoreIsNotCalledDamagedAndAMissingFolderIsFoundFirst) {
  const std::string path = TempPath("locked.db");
  MapSnapshot snapshot = MakeSnapshot(10, 0);
  snapshot.generation = SaveStore(path, snapshot);
  sqlite3* holder = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &holder), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(holder, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  // SaveStore waits out the 5 s busy timeout.
  const std::string locked = ExpectStoreError([&] { SaveStore(path, snapshot); },
                                              "saved while another connection held the store",
                                              "another process holds the store");
  EXPECT_EQ(locked.find("damaged"), std::string::npos) << locked;
  sqlite3_exec(holder, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(holder);
  EXPECT_NO_THROW(SaveStore(path, snapshot));
  EXPECT_NO_THROW(RequireWritable(path));
  EXPECT_NO_THROW(RequireWritable(TempPath("not_yet.db")));
  ExpectStoreError([&] { RequireWritable(TempPath("no_such_folder/map.db")); }, "a store in a missing folder passed",
                   "does not exist");
}

}  // namespace
}  // namespace store
}  // namespace lifelong_mapping
