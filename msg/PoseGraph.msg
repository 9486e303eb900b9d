# The optimized SLAM pose graph, published after every optimization.
std_msgs/Header header
PoseGraphNode[] nodes
PoseGraphEdge[] edges
