#include "lifelong_mapping/store/map_store.h"

#include <sqlite3.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

namespace lifelong_mapping {
namespace store {
namespace {

constexpr int32_t kApplicationId = 0x4C4D4150;  // "LMAP"

// An SQLite call that failed, with SQLite's (primary) result code: what the refusal then says
// depends on it (a locked store is not a damaged one).
class SqliteError : public StoreError {
 public:
  SqliteError(const std::string& what, int code) : StoreError(what), code_(code & 0xff) {}
  int code() const { return code_; }

 private:
  int code_;
};

// An open database; closes on destruction.
class Database {
 public:
  Database(const std::string& path, bool create) : path_(path) {
    const int flags = create ? (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) : SQLITE_OPEN_READONLY;
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      db_ = nullptr;
      throw StoreError("map store " + path + ": cannot open: " + why);
    }
    sqlite3_busy_timeout(db_, 5000);
  }
  ~Database() { sqlite3_close(db_); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void Exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string why = error ? error : sqlite3_errmsg(db_);
      sqlite3_free(error);
      throw SqliteError("map store " + path_ + ": " + why, sqlite3_errcode(db_));
    }
  }
  sqlite3* get() { return db_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

// A prepared statement with typed binding and reading.
class Statement {
 public:
  Statement(Database& db, const std::string& sql) : db_(db) {
    if (const int rc = sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &stmt_, nullptr); rc != SQLITE_OK) {
      throw SqliteError("map store " + db.path() + ": " + sqlite3_errmsg(db.get()), rc);
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, int64_t v) { return Check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& Bind(int i, double v) { return Check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& Bind(int i, const std::vector<uint8_t>& v) {
    return Check(sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  // Runs an insert / update to completion and resets for the next bindings.
  void Run() {
    if (const int rc = sqlite3_step(stmt_); rc != SQLITE_DONE) {
      throw SqliteError("map store " + db_.path() + ": " + sqlite3_errmsg(db_.get()), rc);
    }
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  // Next row of a query; false at the end.
  bool Next() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw SqliteError("map store " + db_.path() + ": " + sqlite3_errmsg(db_.get()), rc);
  }
  int64_t Int(int c) { return sqlite3_column_int64(stmt_, c); }
  double Real(int c) { return sqlite3_column_double(stmt_, c); }
  std::string Text(int c) {  // every byte, a NUL inside too
    const auto* p = sqlite3_column_text(stmt_, c);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(sqlite3_column_bytes(stmt_, c))) : "";
  }
  std::vector<uint8_t> Blob(int c) {
    const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, c));
    return p ? std::vector<uint8_t>(p, p + sqlite3_column_bytes(stmt_, c)) : std::vector<uint8_t>();
  }

 private:
  Statement& Check(int rc) {
    if (rc != SQLITE_OK) throw SqliteError("map store " + db_.path() + ": " + sqlite3_errmsg(db_.get()), rc);
    return *this;
  }
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

int64_t PragmaInt(Database& db, const std::string& pragma) {
  Statement s(db, "PRAGMA " + pragma);
  return s.Next() ? s.Int(0) : 0;
}

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS sessions (id INTEGER PRIMARY KEY, started REAL, ended REAL, note TEXT, crc INTEGER);
CREATE TABLE IF NOT EXISTS nodes (id INTEGER PRIMARY KEY, session INTEGER, stamp REAL, x REAL, y REAL, theta REAL,
                                  fixed INTEGER, crc INTEGER);
CREATE TABLE IF NOT EXISTS edges (position INTEGER PRIMARY KEY, from_id INTEGER, to_id INTEGER, x REAL, y REAL,
                                  theta REAL, information BLOB, type INTEGER, crc INTEGER);
CREATE TABLE IF NOT EXISTS scans (node_id INTEGER PRIMARY KEY, data BLOB, crc INTEGER);
CREATE TABLE IF NOT EXISTS local_maps (id INTEGER PRIMARY KEY, anchor INTEGER, session INTEGER, version INTEGER,
                                       data BLOB, crc INTEGER);
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value INTEGER);
)sql";
// Schema 2 added `meta`, whose row 'generation' counts the saves; a schema 1 store (no `meta`) is
// read as generation 0. Schema 3 added the `crc` column of every table but meta (RowCrc). An
// older store is read without checksums and becomes schema 3 at its next save.
constexpr const char* kMetaLayout = "meta(key TEXT, value INTEGER)";
constexpr const char* kCrcColumn = ", crc INTEGER";
constexpr const char* kDropDataTables =
    "DROP TABLE IF EXISTS sessions; DROP TABLE IF EXISTS nodes; DROP TABLE IF EXISTS edges; "
    "DROP TABLE IF EXISTS scans; DROP TABLE IF EXISTS local_maps;";

// The CRC-32 (zlib) of a row's values in the order of its columns, each as a load reads it back:
// whole numbers and reals as their 8 bytes, text and blobs as their length and bytes. A real is
// taken as SQLite returns it: -0.0 comes back as +0.0 (SQLite keeps an integral real as an
// integer) and NaN as 0.0 (SQLite keeps it as NULL), so both are hashed so. Schema 3 keeps it
// in the row's `crc` column and a load computes it again, so that a value changed on disk — a
// flipped bit inside a real or a blob, which SQLite's integrity check does not look at — is found
// and its row named, instead of loading as a wrong pose or scan.
class RowCrc {
 public:
  RowCrc& Add(int64_t v) { return Bytes(&v, sizeof v); }
  RowCrc& Add(double v) {
    const double read_back = v == 0.0 || std::isnan(v) ? 0.0 : v;
    return Bytes(&read_back, sizeof read_back);
  }
  RowCrc& Add(const std::string& v) {
    Add(static_cast<int64_t>(v.size()));
    return Bytes(v.data(), v.size());
  }
  RowCrc& Add(const std::vector<uint8_t>& v) {
    Add(static_cast<int64_t>(v.size()));
    return Bytes(v.data(), v.size());
  }
  int64_t value() const { return static_cast<int64_t>(crc_); }

 private:
  RowCrc& Bytes(const void* p, size_t n) {
    crc_ = crc32_z(crc_, static_cast<const Bytef*>(p), n);
    return *this;
  }
  uLong crc_ = crc32_z(0L, Z_NULL, 0);
};

// One row of an INSERT of schema 3: each value bound in column order and added to the row's
// RowCrc, which Run() binds last (the crc column) before it runs the statement.
class CheckedRow {
 public:
  explicit CheckedRow(Statement& s) : s_(s) {}
  template <typename T>
  CheckedRow& Put(const T& value) {
    s_.Bind(++column_, value);
    crc_.Add(value);
    return *this;
  }
  void Run() { s_.Bind(++column_, crc_.value()).Run(); }

 private:
  Statement& s_;
  int column_ = 0;
  RowCrc crc_;
};

// What a failed SQLite call on an existing file says about it, for the refusal's message.
std::string Diagnosis(int code, const std::string& path) {
  switch (code) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return " (another process holds the store: a save in progress, or a stuck one; try again; left untouched)";
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_FULL:
      return " (the file or its folder cannot be read or written; left as it is)";
    case SQLITE_NOTADB:
    case SQLITE_CORRUPT: {
      std::error_code error;
      const bool journal = std::filesystem::exists(path + "-journal", error);
      return std::string(" (not a lifelong_mapping map store, or damaged; left untouched") +
             (journal ? "; a journal " + path + "-journal lies beside it: of a save that was interrupted, or of another "
                        "file copied over this one since" : "") + ")";
    }
    default:
      return " (left untouched)";
  }
}

// "table(column type, ...)" for every table of `db`, sorted by table: what a store's layout is
// compared by.
std::vector<std::string> TableLayouts(Database& db) {
  std::vector<std::string> layouts;
  // SQLite's own tables (sqlite_stat1 after an ANALYZE, ...) are not the schema's.
  Statement tables(db, "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite\\_%' ESCAPE '\\' "
                       "ORDER BY name");
  while (tables.Next()) {
    const std::string table = tables.Text(0);
    std::string layout = table + "(";
    Statement columns(db, "PRAGMA table_info(\"" + table + "\")");
    for (bool first = true; columns.Next(); first = false) layout += (first ? "" : ", ") + columns.Text(1) + " " + columns.Text(2);
    layouts.push_back(layout + ")");
  }
  return layouts;
}

// Refuses (throws) unless the open file is an intact store of our schema; `empty_ok` accepts a
// file without any table yet (a new store). Reading the first page is also where SQLite reports
// "file is not a database" and rolls back a save that was interrupted.
// Returns the file's schema version (0 for an empty file).
int64_t Validate(Database& db, bool empty_ok) {
  int64_t application_id = 0, schema = 0, tables = 0;
  try {
    application_id = PragmaInt(db, "application_id");
    schema = PragmaInt(db, "user_version");
    Statement count(db, "SELECT count(*) FROM sqlite_master");
    tables = count.Next() ? count.Int(0) : 0;
  } catch (const SqliteError& e) {
    throw StoreError(std::string(e.what()) + Diagnosis(e.code(), db.path()));
  }
  if (tables == 0 && application_id == 0 && schema == 0) {
    if (empty_ok) return 0;
    throw StoreError("map store " + db.path() + ": the file is empty (no map saved yet)");
  }
  if (application_id != kApplicationId) {
    throw StoreError("map store " + db.path() + ": an SQLite database of another application (application_id " +
                     std::to_string(application_id) + "); refused, left untouched");
  }
  if (schema > kSchemaVersion) {
    throw StoreError("map store " + db.path() + ": schema version " + std::to_string(schema) +
                     " is newer than this build's " + std::to_string(kSchemaVersion) + "; refused");
  }
  if (schema < 1) throw StoreError("map store " + db.path() + ": no schema version; refused, left untouched");
  // The tables and columns this build reads and writes, exactly (a table dropped or altered by
  // hand would otherwise fail later, in the middle of a load, as "no such column").
  static const std::vector<std::string> expected_v3 = [] {
    Database reference(":memory:", true);
    reference.Exec(kSchema);
    return TableLayouts(reference);
  }();
  static const std::vector<std::string> expected_v2 = [] {  // without the crc columns
    std::vector<std::string> layouts = expected_v3;
    for (std::string& layout : layouts) {
      const size_t at = layout.find(kCrcColumn);
      if (at != std::string::npos) layout.erase(at, std::strlen(kCrcColumn));
    }
    return layouts;
  }();
  static const std::vector<std::string> expected_v1 = [] {
    std::vector<std::string> layouts = expected_v2;
    layouts.erase(std::remove(layouts.begin(), layouts.end(), kMetaLayout), layouts.end());
    return layouts;
  }();
  const std::vector<std::string>& expected = schema == 1 ? expected_v1 : schema == 2 ? expected_v2 : expected_v3;
  const std::vector<std::string> layouts = TableLayouts(db);
  if (layouts != expected) {
    const auto absent = [](const std::vector<std::string>& from, const std::vector<std::string>& in) {
      std::string list;
      for (const std::string& layout : from) {
        if (std::find(in.begin(), in.end(), layout) == in.end()) list += (list.empty() ? "" : "; ") + layout;
      }
      return list;
    };
    const std::string missing = absent(expected, layouts), extra = absent(layouts, expected);
    throw StoreError("map store " + db.path() + ": its tables are not this schema's (" +
                     (missing.empty() ? "" : "missing or altered: " + missing) + (missing.empty() || extra.empty() ? "" : "; ") +
                     (extra.empty() ? "" : "not this schema's: " + extra) + "); refused, left untouched");
  }
  Statement check(db, "PRAGMA quick_check");
  const std::string verdict = check.Next() ? check.Text(0) : "no answer";
  if (verdict != "ok") {
    throw StoreError("map store " + db.path() + ": damaged (SQLite integrity check: " + verdict + "); refused, left untouched");
  }
  return schema;
}

// The saves counted in a validated store of schema `schema` (0 before schema 2, or empty).
int64_t Generation(Database& db, int64_t schema) {
  if (schema < 2) return 0;
  Statement s(db, "SELECT value FROM meta WHERE key = 'generation'");
  return s.Next() ? s.Int(0) : 0;
}

template <typename T>
void Put(std::vector<uint8_t>* out, const T& v) {
  const auto* p = reinterpret_cast<const uint8_t*>(&v);
  out->insert(out->end(), p, p + sizeof(T));
}
template <typename T>
T Take(const std::vector<uint8_t>& in, size_t* offset, const std::string& what) {
  if (*offset + sizeof(T) > in.size()) throw StoreError("map store: truncated " + what);
  T v;
  std::memcpy(&v, in.data() + *offset, sizeof(T));
  *offset += sizeof(T);
  return v;
}

std::vector<uint8_t> EncodeScan(const sensor::LaserScan& scan) {
  std::vector<uint8_t> out;
  Put(&out, scan.stamp);
  Put(&out, scan.angle_min);
  Put(&out, scan.angle_increment);
  Put(&out, scan.range_min);
  Put(&out, scan.range_max);
  for (double v : {scan.sensor_pose.x, scan.sensor_pose.y, scan.sensor_pose.theta}) Put(&out, v);
  Put(&out, static_cast<uint8_t>(scan.has_odometry));
  for (double v : {scan.odometry.x, scan.odometry.y, scan.odometry.theta}) Put(&out, v);
  Put(&out, static_cast<uint32_t>(scan.ranges.size()));
  for (float r : scan.ranges) Put(&out, r);
  return out;
}

sensor::LaserScan DecodeScan(const std::vector<uint8_t>& in) {
  sensor::LaserScan scan;
  size_t o = 0;
  const std::string what = "scan";
  scan.stamp = Take<double>(in, &o, what);
  scan.angle_min = Take<float>(in, &o, what);
  scan.angle_increment = Take<float>(in, &o, what);
  scan.range_min = Take<float>(in, &o, what);
  scan.range_max = Take<float>(in, &o, what);
  scan.sensor_pose.x = Take<double>(in, &o, what);
  scan.sensor_pose.y = Take<double>(in, &o, what);
  scan.sensor_pose.theta = Take<double>(in, &o, what);
  scan.has_odometry = Take<uint8_t>(in, &o, what) != 0;
  scan.odometry.x = Take<double>(in, &o, what);
  scan.odometry.y = Take<double>(in, &o, what);
  scan.odometry.theta = Take<double>(in, &o, what);
  const auto n = Take<uint32_t>(in, &o, what);
  if (in.size() - o != n * sizeof(float)) throw StoreError("map store: scan with a wrong number of ranges");
  scan.ranges.resize(n);
  std::memcpy(scan.ranges.data(), in.data() + o, n * sizeof(float));
  return scan;
}

std::vector<uint8_t> EncodeMatrix(const Eigen::Matrix3d& m) {
  std::vector<uint8_t> out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Put(&out, m(r, c));
  return out;
}

Eigen::Matrix3d DecodeMatrix(const std::vector<uint8_t>& in) {
  if (in.size() != 9 * sizeof(double)) throw StoreError("map store: an edge's information matrix is damaged");
  Eigen::Matrix3d m;
  size_t o = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = Take<double>(in, &o, "matrix");
  return m;
}

// A stored whole number that must fit an int32 (a session id): else the store is damaged.
// `what` names the value, and is only called for the message.
template <typename What>
int32_t Int32(const std::string& path, const What& what, int64_t value) {
  if (value < std::numeric_limits<int32_t>::min() || value > std::numeric_limits<int32_t>::max()) {
    throw StoreError("map store " + path + ": " + what() + " is " + std::to_string(value) +
                     ", beyond a 32-bit session number (damaged; left untouched)");
  }
  return static_cast<int32_t>(value);
}

}  // namespace

void RequireWritable(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path folder = fs::absolute(path, error).parent_path();
  if (error || !fs::is_directory(folder, error)) {
    throw StoreError("map store " + path + ": its folder " + folder.string() + " does not exist");
  }
  // SQLite writes its journal beside the file, so the folder must be writable too (access(2)
  // also sees a read-only file system, which root's permissions do not lift).
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    throw StoreError("map store " + path + ": the folder " + folder.string() + " cannot be written (" +
                     std::strerror(errno) + "); the mission could not be saved");
  }
  if (fs::exists(path, error) && ::access(path.c_str(), R_OK | W_OK) != 0) {
    throw StoreError("map store " + path + ": the file cannot be written (" + std::strerror(errno) +
                     "); the mission could not be saved");
  }
}

bool StoreExists(const std::string& path) {
  if (!std::filesystem::exists(path)) return false;
  // A file of no bytes (`touch map.db`) is a new store, as SQLite itself treats it.
  if (std::filesystem::is_regular_file(path) && std::filesystem::file_size(path) == 0) return false;
  // Read-write: after a save was killed, SQLite must be able to roll its hot journal back (a
  // read-only open reports the file as unreadable).
  Database db(path, true);
  Validate(db, true);
  Statement count(db, "SELECT count(*) FROM sqlite_master");
  return count.Next() && count.Int(0) > 0;  // no table yet: nothing saved
}

MapSnapshot LoadStore(const std::string& path, const local_maps::LocalMapOptions& options) {
  if (!std::filesystem::exists(path)) throw StoreError("map store " + path + ": no such file");
  // Read-write so that SQLite can roll back a save that was interrupted (a hot journal).
  Database db(path, true);
  const int64_t schema = Validate(db, false);
  MapSnapshot out;
  db.Exec("BEGIN");
  out.generation = Generation(db, schema);
  // Schema 3's rows carry their checksum (RowCrc) as the last column read.
  const bool checked = schema >= 3;
  const std::string crc = checked ? ", crc" : "";
  const auto check = [&](Statement& s, int column, const RowCrc& row, const std::string& what) {
    if (checked && s.Int(column) != row.value()) {
      throw StoreError("map store " + path + ": " + what + " does not match its checksum (a value changed on disk; "
                       "damaged, left untouched)");
    }
  };
  {
    Statement s(db, "SELECT id, started, ended, note" + crc + " FROM sessions ORDER BY id");
    while (s.Next()) {
      check(s, 4, RowCrc().Add(s.Int(0)).Add(s.Real(1)).Add(s.Real(2)).Add(s.Text(3)),
            "the row of session " + std::to_string(s.Int(0)));
      out.sessions.push_back({Int32(path, [] { return std::string("session id"); }, s.Int(0)), s.Real(1), s.Real(2), s.Text(3)});
    }
  }
  {
    Statement s(db, "SELECT id, session, stamp, x, y, theta, fixed" + crc + " FROM nodes ORDER BY id");
    while (s.Next()) {
      check(s, 7, RowCrc().Add(s.Int(0)).Add(s.Int(1)).Add(s.Real(2)).Add(s.Real(3)).Add(s.Real(4)).Add(s.Real(5)).Add(s.Int(6)),
            "the row of node " + std::to_string(s.Int(0)));
      pose_graph::Node node;
      node.id = s.Int(0);
      node.session = Int32(path, [&] { return "session of node " + std::to_string(node.id); }, s.Int(1));
      node.stamp = s.Real(2);
      node.pose = geometry::Pose2(s.Real(3), s.Real(4), s.Real(5));
      node.fixed = s.Int(6) != 0;
      out.graph.RestoreNode(node);
    }
  }
  {
    Statement s(db, "SELECT from_id, to_id, x, y, theta, information, type" + crc + ", position FROM edges ORDER BY position");
    while (s.Next()) {
      const int p = checked ? 8 : 7;  // the position column
      check(s, 7, RowCrc().Add(s.Int(p)).Add(s.Int(0)).Add(s.Int(1)).Add(s.Real(2)).Add(s.Real(3)).Add(s.Real(4))
                      .Add(s.Blob(5)).Add(s.Int(6)),
            "the row of edge " + std::to_string(s.Int(0)) + " -> " + std::to_string(s.Int(1)));
      pose_graph::Edge edge;
      edge.from = s.Int(0);
      edge.to = s.Int(1);
      edge.measurement = geometry::Pose2(s.Real(2), s.Real(3), s.Real(4));
      edge.information = DecodeMatrix(s.Blob(5));
      const int64_t type = s.Int(6);
      if (type < 0 || type > static_cast<int64_t>(pose_graph::EdgeType::kReducedLoop)) {
        throw StoreError("map store " + path + ": edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                         " has the unknown type " + std::to_string(type) + " (damaged; left untouched)");
      }
      edge.type = static_cast<pose_graph::EdgeType>(type);
      try {
        out.graph.AddEdge(edge);
      } catch (const std::exception& e) {
        throw StoreError("map store " + path + ": an edge is inconsistent with the nodes: " + e.what());
      }
    }
  }
  {
    Statement s(db, "SELECT node_id, data" + crc + " FROM scans ORDER BY node_id");
    while (s.Next()) {
      const pose_graph::NodeId id = s.Int(0);
      check(s, 2, RowCrc().Add(s.Int(0)).Add(s.Blob(1)), "the scan of node " + std::to_string(id));
      if (!out.graph.HasNode(id)) {
        throw StoreError("map store " + path + ": the scan of node " + std::to_string(id) +
                         " has no node in the graph (damaged; left untouched)");
      }
      try {
        out.scans.emplace(id, DecodeScan(s.Blob(1)));
      } catch (const std::exception& e) {
        throw StoreError("map store " + path + ": the scan of node " + std::to_string(id) + ": " + e.what());
      }
    }
  }
  {
    Statement s(db, "SELECT id, data" + crc + ", anchor, session, version FROM local_maps ORDER BY id");
    while (s.Next()) {
      const int a = checked ? 3 : 2;  // the anchor, session and version columns
      check(s, 2, RowCrc().Add(s.Int(0)).Add(s.Int(a)).Add(s.Int(a + 1)).Add(s.Int(a + 2)).Add(s.Blob(1)),
            "the row of local map " + std::to_string(s.Int(0)));
      try {
        out.local_maps.push_back(local_maps::LocalMap::Deserialize(s.Blob(1), options, true));  // packed
      } catch (const std::exception& e) {
        throw StoreError("map store " + path + ": " + e.what());
      }
      if (out.local_maps.back().id() != s.Int(0)) {
        throw StoreError("map store " + path + ": the row of local map " + std::to_string(s.Int(0)) + " holds local map " +
                         std::to_string(out.local_maps.back().id()) + " (damaged; left untouched)");
      }
      if (!out.graph.HasNode(out.local_maps.back().anchor())) {
        throw StoreError("map store " + path + ": local map " + std::to_string(out.local_maps.back().id()) +
                         " is anchored to node " + std::to_string(out.local_maps.back().anchor()) +
                         ", which the graph does not hold (damaged; left untouched)");
      }
    }
  }
  db.Exec("COMMIT");
  return out;
}

int64_t SaveStore(const std::string& path, const MapSnapshot& snapshot) {
  Database db(path, true);
  Validate(db, true);  // before the pragmas below, which would write to a foreign file
  db.Exec("PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;");
  try {
    db.Exec("BEGIN IMMEDIATE");
  } catch (const SqliteError& e) {
    throw StoreError(std::string(e.what()) + Diagnosis(e.code(), path));
  }
  int64_t generation = 0;
  try {
    // Again under the write lock, and the saves since `snapshot` was loaded: another process
    // (a second mission on this store) may have saved in between.
    const int64_t schema = Validate(db, true);
    const int64_t current = Generation(db, schema);
    if (snapshot.generation == MapSnapshot::kNotLoaded && schema > 0) {
      throw StoreError("map store " + path + ": already holds a map that this one was not loaded from; refused, it "
                       "would be overwritten (left untouched)");
    }
    if (snapshot.generation != MapSnapshot::kNotLoaded && current < snapshot.generation) {
      throw StoreError("map store " + path + ": holds an older map (generation " + std::to_string(current) +
                       ") than the one this map was loaded from (" + std::to_string(snapshot.generation) +
                       "): replaced or restored meanwhile; refused (left untouched)");
    }
    if (snapshot.generation != MapSnapshot::kNotLoaded && current != snapshot.generation) {
      throw StoreError("map store " + path + ": saved " + std::to_string(current - snapshot.generation) +
                       " time(s) by another process since this map was loaded (generation " +
                       std::to_string(snapshot.generation) + ", the file's " + std::to_string(current) +
                       "); refused, so as not to overwrite that save (left untouched)");
    }
    generation = current + 1;
    db.Exec("PRAGMA application_id=" + std::to_string(kApplicationId) + "; PRAGMA user_version=" +
            std::to_string(kSchemaVersion) + ";");
    if (schema > 0 && schema < 3) db.Exec(kDropDataTables);  // upgraded: the tables gain their crc columns
    db.Exec(kSchema);
    db.Exec("DELETE FROM sessions; DELETE FROM nodes; DELETE FROM edges; DELETE FROM scans; DELETE FROM local_maps; "
            "DELETE FROM meta;");
    Statement(db, "INSERT INTO meta VALUES ('generation', ?)").Bind(1, generation).Run();
    {
      Statement s(db, "INSERT INTO sessions VALUES (?, ?, ?, ?, ?)");
      for (const SessionRecord& r : snapshot.sessions) {
        CheckedRow(s).Put(static_cast<int64_t>(r.id)).Put(r.started).Put(r.ended).Put(r.note).Run();
      }
    }
    {
      Statement s(db, "INSERT INTO nodes VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
      for (const auto& [id, n] : snapshot.graph.nodes()) {
        CheckedRow(s).Put(static_cast<int64_t>(id)).Put(static_cast<int64_t>(n.session)).Put(n.stamp)
            .Put(n.pose.x).Put(n.pose.y).Put(n.pose.theta).Put(static_cast<int64_t>(n.fixed)).Run();
      }
    }
    {
      Statement s(db, "INSERT INTO edges VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
      int64_t position = 0;
      for (const pose_graph::Edge& e : snapshot.graph.edges()) {
        CheckedRow(s).Put(position++).Put(static_cast<int64_t>(e.from)).Put(static_cast<int64_t>(e.to))
            .Put(e.measurement.x).Put(e.measurement.y).Put(e.measurement.theta).Put(EncodeMatrix(e.information))
            .Put(static_cast<int64_t>(e.type)).Run();
      }
    }
    {
      Statement s(db, "INSERT INTO scans VALUES (?, ?, ?)");
      for (const auto& [id, scan] : snapshot.scans) CheckedRow(s).Put(static_cast<int64_t>(id)).Put(EncodeScan(scan)).Run();
    }
    {
      Statement s(db, "INSERT INTO local_maps VALUES (?, ?, ?, ?, ?, ?)");
      for (const local_maps::LocalMap& m : snapshot.local_maps) {
        CheckedRow(s).Put(static_cast<int64_t>(m.id())).Put(static_cast<int64_t>(m.anchor()))
            .Put(static_cast<int64_t>(m.session())).Put(static_cast<int64_t>(m.version())).Put(m.Serialize()).Run();
      }
    }
    db.Exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
  return generation;
}

int32_t NextSession(const MapSnapshot& snapshot) {
  int32_t next = 0;
  for (const SessionRecord& r : snapshot.sessions) next = std::max(next, r.id + 1);
  for (const auto& [id, node] : snapshot.graph.nodes()) next = std::max(next, node.session + 1);
  return next;
}

void RequireNewSession(const MapSnapshot& snapshot, int32_t session, const std::string& path) {
  if (SessionTaken(snapshot, session)) {
    throw std::invalid_argument("~session " + std::to_string(session) + " is already in the store " + path +
                                "; leave ~session at -1 for the next one");
  }
}

bool SessionTaken(const MapSnapshot& snapshot, int32_t session) {
  for (const SessionRecord& r : snapshot.sessions) {
    if (r.id == session) return true;
  }
  for (const auto& [id, node] : snapshot.graph.nodes()) {
    if (node.session == session) return true;
  }
  return false;
}

size_t StoreBytes(const std::string& path) {
  size_t bytes = 0;
  for (const std::string& p : {path, path + "-journal", path + "-wal"}) {
    std::error_code error;
    const auto size = std::filesystem::file_size(p, error);
    if (!error) bytes += static_cast<size_t>(size);
  }
  return bytes;
}

}  // namespace store
}  // namespace lifelong_mapping
