# Parameters of local_maps_node (local_maps::AdaptiveLocalMapsOptions and the node's own), loaded
# into its private namespace by launch/local_maps.launch. Units: metres, radians, seconds; log-odds.

# --- adaptive local maps (seed 000 Sec. III-B) ---
sigma_min: 0.05            # tr(Sigma) (m^2 + rad^2) between a scan's node and an anchor below which the anchor is "nearby"
min_coverage: 0.9          # share of the scan's returns a nearby local map must contain to take the scan
rebuild_min_shift: 0.025   # a map this run cast into is cast again from its scans (a loaded map: on its cells as loaded) once one moved this far (m; a turn counts at max_range) relative to its anchor; 0: never
local_map_size: 50.0       # side of each square local map, centred on its anchor node (more than 2 x max_range: a scan from near the centre fits; an even number of cells of local_map_resolution)
local_map_resolution: 0.05 # cell size of the local maps

# --- ray casting into a local map (Eq. 4) and the cell states (Eq. 1) ---
max_range: 20.0            # returns farther than this are treated as no return
no_return_free_range: 5.0  # beams without a return clear this far (0: not at all)
hit_log_odds: 0.85         # added at a return
miss_log_odds: -0.4        # added along a beam
min_log_odds: -4.0         # clamps
max_log_odds: 4.0          # (a cell's log-odds stay within [min_log_odds, max_log_odds])
occupied_threshold: 0.5    # log-odds above: occupied
free_threshold: -0.3       # log-odds below: free (one miss, as OctoMap's defaults: p_miss 0.4 against 0.5)

# --- the node ---
graph_node: slam_graph_node  # the SLAM node whose graph is followed (its ~graph_updates; ~get_graph after a gap)
optimize_service: slam_graph_node/optimize  # asked to optimize before ~save_store saves the graph; "": never
final_graph_wait: 10.0     # s (wall time) to wait at SIGINT for slam_graph_node's final graph before saving; a SIGTERM after it (roslaunch's, at 15 s) ends the wait
render_resolution: 0.05    # cell size of /map
newest_evidence: false     # c of Eq. 5 for /map and pruning: false, a cell is occupied if any local map holds it occupied; true, the maps whose evidence there is newest (last session cast through it) decide it, so a wall later missions see as free space is free (local_maps/renderer.h)
publish_period: 1.0        # s (wall time); /map is re-rendered at most this often, when the graph or the maps changed
scan_buffer: 2000          # scans kept while waiting for the graph node made from them
max_time_jitter: 1.0       # s: a scan stamped up to this before the newest buffered is a log's own step back, taken in its place; further back, a restart (keep equal to slam.yaml's)
uncertainty_color_max: 0.5 # tr(Sigma) drawn fully red in ~local_map_bounds (green: certain relative to the robot)
map_frame: map             # frame of /map and of the graph's poses
base_frame: base_link      # robot frame; scans are turned into it through TF
tf_wait: 0.2               # s to wait for a scan's odometry and laser transforms
session: -1                # session of the local maps this run creates; -1: the one after the store's (0 without a store)
store: ""                  # the map store (SQLite file) to load at start and save with ~save_store and on shutdown; "": none
save_on_shutdown: true     # with a store: save it when the node shuts down
autosave_period: 300.0     # s (wall time); with a store and save_on_shutdown, also save it this often while the maps or the graph change (the graph as last received), so that a crash loses at most this much; 0: never
store_place_radius: 1.0    # before a save the graph keeps one node per place: none kept closer than this (m) ... (0: keep all)
store_place_heading: 0.7853981634 # ... and this (rad); anchors of local maps always stay (pose_graph/graph_reduction.h)

# --- pruning at the end of a mission (seed 000 Algorithm 1; also on demand: pruning_node ~prune) ---
prune_at_end: false        # prune when the node shuts down, before the store is saved
prune_epsilon_q_pct: 0.0   # epsilon_q as a share (%) of the render's occupied cells (0, as in seed 000 Sec. IV: none lost)
prune_gain: 1.0            # p(s) for s > 1 (Eq. 9)
prune_penalty: -10.0       # p(1)
prune_lambda: 0.0          # weight of u (Eq. 10)
prune_sort_by_cost: true   # false: the naive order
prune_unreachable_uncertainty: 100.0  # u(l) of a local map no landmark reaches (Eq. 7)
