# One relative-pose constraint: the pose of to_id in the frame of from_id, with its covariance.
uint8 ODOMETRY=0
uint8 SCAN_MATCH=1
uint8 LOOP_CLOSURE=2
uint8 PRIOR=3
# Composed by graph reduction from a chain through removed nodes, without / with a loop closure.
uint8 REDUCED_CHAIN=4
uint8 REDUCED_LOOP=5
int64 from_id
int64 to_id
geometry_msgs/Pose2D relative_pose
# Row-major 3x3 covariance of (x, y, theta).
float64[9] covariance
uint8 type
