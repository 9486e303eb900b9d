# One node of the SLAM pose graph (a keyframe pose in the map frame).
int64 id
int32 session
time stamp
geometry_msgs/Pose2D pose
