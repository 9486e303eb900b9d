# One adaptive local map (seed 000 Sec. III-B): a square occupancy grid in the frame of its anchor
# node of the pose graph.
int64 id
int64 anchor_id
int32 session
time created
# Bumped on every integrated scan.
uint64 version
# The anchor node's current (optimized) pose in the map frame.
geometry_msgs/Pose2D anchor_pose
# false: the anchor node is not in local_maps_node's graph (yet); anchor_pose is then meaningless
# and /map leaves the map out.
bool anchor_in_graph
# tr(Σ) of the anchor relative to the newest graph node (seed 000 Eq. 7, least-trace path); -1: no path.
float64 uncertainty
float32 resolution
uint32 width
uint32 height
# The grid's own frame in the anchor's frame (axis-aligned with the map frame when created).
geometry_msgs/Pose2D frame_in_anchor
# Corner of cell (0, 0) in the grid's frame.
geometry_msgs/Point origin
uint32 occupied_cells
uint32 free_cells
# Lossless cell data: LocalMap::Serialize() bytes (a header, the log-odds and the cells' sessions as PNG).
uint8[] data
