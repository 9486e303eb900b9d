# One node of the SLAM pose graph (a keyframe pose in the map frame).
int64 id
int32 session
time stamp
geometry_msgs/Pose2D pose
# Held constant by the optimizer (the gauge of its part of the graph).
bool fixed
