// The map store (issue 4): one SQLite file holding what a mission leaves for the next — the pose
// graph, the keyframe scans, the local maps and a log of the sessions — under a schema version.
//
// Crash safety comes from SQLite itself: a save replaces the whole content inside one transaction
// (rollback journal, synchronous=FULL), so a kill -9 at any moment leaves either the previous or
// the new map; the next open rolls an interrupted save back. A file that is not a lifelong_mapping
// store (another SQLite database, not SQLite at all, a newer schema) or that fails SQLite's
// integrity check is refused with a message saying which, and is never written to; so is one
// with a row whose values no longer match the checksum saved with them (SQLite checks its pages'
// structure, not the values inside them: a flipped bit in a pose would load as a wrong pose). The store
// counts its saves, so that of two processes that loaded it, the second to save is refused
// rather than erasing the first one's mission.
#ifndef LIFELONG_MAPPING_STORE_MAP_STORE_H_
#define LIFELONG_MAPPING_STORE_MAP_STORE_H_

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "lifelong_mapping/local_maps/local_map.h"
#include "lifelong_mapping/pose_graph/pose_graph.h"
#include "lifelong_mapping/sensor/laser_scan.h"

namespace lifelong_mapping {
namespace store {

// 2 added the count of saves (MapSnapshot::generation), 3 a checksum in every row (a value
// changed on disk is refused, naming its row); a store of schema 1 or 2 is read, and becomes
// schema 3 at its next save.
constexpr int kSchemaVersion = 3;

class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One mission: when it ran, and a free-form note (dataset, parameters, outcome).
struct SessionRecord {
  int32_t id = 0;
  double started = 0.0;  // seconds (wall clock or log time, as the caller chooses)
  double ended = 0.0;
  std::string note;
};

struct MapSnapshot {
  pose_graph::PoseGraph graph;
  std::map<pose_graph::NodeId, sensor::LaserScan> scans;  // keyframe scans by node id
  std::vector<local_maps::LocalMap> local_maps;
  std::vector<SessionRecord> sessions;
  // How many times the store had been saved when this was loaded (0 for one of schema 1), or
  // kNotLoaded. SaveStore refuses a store saved since, by another process, and saves a map not
  // loaded from a store only where no map is saved yet.
  int64_t generation = kNotLoaded;
  static constexpr int64_t kNotLoaded = -1;
};

// Whether `path` holds a saved map: false for no file, an empty one or an SQLite file without
// tables (a new store, which SaveStore fills); throws StoreError for anything else that is not a
// valid store.
bool StoreExists(const std::string& path);

// Reads the whole store. The local maps get `options` for what their bytes do not carry (ray
// casting) and come back packed (LocalMap::Pack: each is unpacked when a scan is cast into it,
// so a mission does not hold every building's cells); every map's cells are decoded and checked
// here all the same. Throws StoreError for a missing, foreign, damaged or newer-schema file.
MapSnapshot LoadStore(const std::string& path, const local_maps::LocalMapOptions& options);

// Replaces the store's content with `snapshot` in one transaction (creates the file if missing)
// and returns the store's new generation, which a later save of the same map must carry in
// `snapshot.generation`. Throws StoreError, writing nothing, if the file is foreign or damaged,
// if it holds a map and `snapshot` was not loaded from it (kNotLoaded), or if it has been saved
// since `snapshot` was loaded (two missions on one store: the later save would lose the other's).
int64_t SaveStore(const std::string& path, const MapSnapshot& snapshot);

// Throws StoreError unless a store can be saved at `path`: its folder exists and can be written,
// and so can the file if it exists. For a process to check at its start, not after a mission.
void RequireWritable(const std::string& path);

// The session number after every one in `snapshot` (its session log and its nodes); 0 if empty.
int32_t NextSession(const MapSnapshot& snapshot);
// Whether `session` is already used in `snapshot`: by a node or by the session log (a session
// whose nodes a graph reduction dropped stays in the log, and a second record of it would make
// every save fail).
bool SessionTaken(const MapSnapshot& snapshot, int32_t session);
// Throws std::invalid_argument, naming the store at `path`, if `session` is taken.
void RequireNewSession(const MapSnapshot& snapshot, int32_t session, const std::string& path);

// The file's size on disk in bytes (0 if missing), journal included.
size_t StoreBytes(const std::string& path);

}  // namespace store
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_STORE_MAP_STORE_H_
