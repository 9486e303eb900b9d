# A change of the SLAM pose graph, published by slam_graph_node on ~graph_updates at every keyframe
# (and after ~optimize, ~get_graph and at shutdown): O(change) per keyframe where ~graph is
# O(graph). Applied in order, the updates keep a replica equal to the node's graph
# (pose_graph/graph_delta.h); a subscriber that finds a gap (revision not one past its own, or
# another origin) fetches the whole graph from slam_graph_node's ~get_graph.
std_msgs/Header header
# The publisher's run (its start, wall-clock ns): revisions count within one run.
uint64 origin
# 1, 2, ...: this update applies to the graph of revision - 1, unless full.
uint64 revision
# true: nodes and edges are the whole graph (the first update, or after loop closures were
# rejected and their edges removed); moved is then empty.
bool full
# Nodes added since the last update, in the order the graph added them.
PoseGraphNode[] nodes
# Edges added since the last update, in order.
PoseGraphEdge[] edges
# Nodes sent before whose pose or fixed flag changed (an optimization).
PoseGraphNode[] moved
# true: the session's last update, after the final optimization (see PoseGraph.msg).
bool is_final
