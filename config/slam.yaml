# Parameters of the laser SLAM core (slam::LaserSlamOptions), loaded into slam_graph_node's private
# namespace and read by tools/offline_slam --config. Units: metres, radians, seconds.

# --- scans ---
max_range: 20.0            # returns farther than this are ignored for matching and mapping
min_points: 20             # scans with fewer valid returns are skipped with a warning
max_time_jitter: 1.0       # a scan stamped more than this before the latest one is refused (bag played again), unless its odometry went on within local_recovery_window_* (a clock step: taken)

# --- keyframes: one pose-graph node every ... ---
keyframe_distance: 0.25    # ... metres travelled
keyframe_angle: 0.2        # ... or radians turned

# --- local scan matching against the last keyframes ---
resolution: 0.05           # likelihood-field cell size
field_sigma: 0.05          # spread of the likelihood field around each point
local_keyframes: 20        # keyframes that make the local submap
local_window_linear: 0.15  # correlative search window (± m) when the Ceres-only match is poor
local_window_angular: 0.1  # correlative search window (± rad)
local_good_score: 0.55     # mean likelihood above which the Ceres-only match is accepted directly
local_min_score: 0.25      # below: the match is refused and odometry is used (an odometry edge)
local_recovery_window_linear: 0.3    # a refused match is searched again in this wider window (± m) ...
local_recovery_window_angular: 0.35  # ... and (± rad) before odometry is used (no wider than local_window_*: off)
match_min_linear: 0.0      # a scan that moved less than this (m) and ...
match_min_angular: 0.0     # ... this (rad) since the last matched scan takes the odometry prediction (0: match every scan; 0.02 m made ACES worse)
ceres_translation_weight: 2.0   # prior keeping the refined pose near the prediction (translation)
ceres_rotation_weight: 2.0      # same for rotation
ceres_distance_residuals: false # true: residual = distance to the nearest point; false: 1 - likelihood (steadier in corridors)
ceres_max_iterations: 20         # Levenberg-Marquardt iterations of one scan refinement
ceres_function_tolerance: 1.0e-4    # the refinement stops when the cost changes by less than this fraction of the initial cost ...
ceres_parameter_tolerance: 1.0e-8   # ... or a step is this small relative to the distance from the initial guess
ceres_min_translation_stddev: 0.01  # floor of a match's translational standard deviation (m)
ceres_min_rotation_stddev: 0.004    # floor of a match's rotational standard deviation (rad)

# --- odometry motion model (edges when matching fails): sigma_t = a*d + b*|dtheta|, sigma_r = c*|dtheta| + e*d ---
odom_trans_per_m: 0.05          # a: m of sigma_t per m travelled
odom_trans_per_rad: 0.02        # b: m of sigma_t per rad turned
odom_rot_per_rad: 0.05          # c: rad of sigma_r per rad turned
odom_rot_per_m: 0.02            # e: rad of sigma_r per m travelled
odom_min_trans_stddev: 0.005    # floor of sigma_t (m)
odom_min_rot_stddev: 0.002      # floor of sigma_r (rad)
scan_match_covariance_scale: 1.0   # scales the covariance of sequential scan-match edges

# --- loop closure ---
loop_closure: true             # false: odometry and local matching only
submap_keyframes: 15           # keyframes per loop-closure submap (submaps overlap by half)
loop_min_keyframe_gap: 30      # a submap must end this many keyframes before the query keyframe
loop_max_trace: 200.0          # gate: only anchors with tr(Sigma(query, anchor)) below this (seed 000 Eq. 7)
loop_sigma_multiplier: 3.0     # search window = this many standard deviations of Sigma ...
loop_min_window_linear: 0.5    # ... but at least (m)
loop_max_window_linear: 4.0    # ... and at most (m)
loop_min_window_angular: 0.15  # (rad)
loop_max_window_angular: 0.6   # (rad)
loop_max_distance: 8.0         # predicted distance between query and submap anchor (m)
loop_min_score: 0.55           # branch-and-bound and refined score needed to accept a closure
loop_max_candidates: 3         # nearest submaps tried per query ...
loop_most_uncertain_first: true  # ... and as many of those with the largest tr(Sigma) (the loops of earlier passes)
loop_query_every: 2            # try loop closure at every Nth keyframe
loop_unique_min_window: 1.0    # a loop match in a window this wide (m) or wider must be unique: ...
loop_unique_separation: 1.0    # ... no pose farther than this (m) from it may score ...
loop_unique_ratio: 0.95        # ... this fraction of its score or more (a corridor seen again after a long loop; 0: no test)
branch_and_bound_depth: 6      # precomputed levels: the coarsest block is 2^(depth-1) cells
loop_covariance_scale: 1.0     # scales the covariance of loop-closure edges
loop_covariance_window_linear: 0.3    # window (± m) of the score spread that gives a closure its covariance (Olson 2009)
loop_covariance_window_angular: 0.05  # (± rad)

# --- relocalization of a new session against a loaded map (lifelong missions) ---
relocalization: true           # false: the session never ties into the loaded map (a "lighting failure")
merge_islands: false           # once tied, also tie earlier sessions here that never relocalized, when a keyframe matches them (off: docs/benchmarks.md)
freeze_prior: true             # once tied, hold the loaded map's nodes fixed: only this session moves (a localization mode; docs/design.md)
reloc_max_distance: 10.0       # prior submaps whose anchor is this close to the pose estimate are tried (m)
reloc_window_linear: 3.0       # search window (± m) ...
reloc_window_angular: 0.8      # ... and (± rad)
reloc_min_score: 0.6           # score needed (stricter than loop_min_score)
reloc_max_candidates: 3        # nearest prior submaps tried per keyframe
prior_submap_max_gap: 3.0      # a loaded map's submap never spans two keyframes farther apart than this (m): a reduced graph keeps scattered keyframes
matcher_cache_size: 40         # branch-and-bound matchers kept in memory

# --- optimization (Ceres, Huber loss on loop closures) ---
optimizer_huber_scale: 1.0     # in whitened units; 0 disables the robust loss
optimizer_max_iterations: 100  # per solve of the whole graph
loop_outlier_chi2: 25.0        # after optimizing, drop loop closures whose chi^2 (3 dof) exceeds this; 0 keeps all
optimize_every_loops: 40       # optimize after this many new loop closures
running_function_tolerance: 1.0e-4  # those solves stop when the cost changes by less than this fraction (the final one at 1e-9)
final_optimization: true       # optimize once more at the end of a run
