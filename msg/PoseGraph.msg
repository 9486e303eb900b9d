# The SLAM pose graph (as optimized so far), published whole by slam_graph_node at every keyframe
# while something subscribes to ~graph, and at shutdown. Followers of a long session take
# ~graph_updates instead (PoseGraphUpdate.msg), whose size does not grow with the graph.
std_msgs/Header header
PoseGraphNode[] nodes
PoseGraphEdge[] edges
# true: the session's last graph, optimized once more, published by slam_graph_node as it shuts
# down (after the scans it had queued); local_maps_node waits for it before saving the store.
bool is_final
