# The SLAM pose graph (as optimized so far), published by slam_graph_node at every keyframe.
std_msgs/Header header
PoseGraphNode[] nodes
PoseGraphEdge[] edges
# true: the session's last graph, optimized once more, published by slam_graph_node as it shuts
# down (after the scans it had queued); local_maps_node waits for it before saving the store.
bool is_final
