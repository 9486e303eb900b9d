# What one call of pruning_node's ~prune did, published (latched) on its ~result after every call,
# refused ones too: the request's parameters and the reply, for `rostopic echo` and rosbag record.
time stamp                 # when the call ended
float64 epsilon_q
float64 gain
float64 penalty
float64 lambda
bool sort_by_cost
bool occupied_and_free
bool dry_run
bool success
string message
int64[] pruned_ids
uint32 local_maps_before
uint32 local_maps_after
int64 q_before
int64 q_after
float64 seconds
