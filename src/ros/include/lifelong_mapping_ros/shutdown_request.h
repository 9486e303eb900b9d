// Stopping a node that still has work to do when it is told to stop (Ctrl-C, or roslaunch's SIGINT
// at the end of a mission) while it can still talk to the others: roscpp's own SIGINT handler
// shuts ROS down at once, so a node that must publish or receive one more message first (the
// final graph, the store saved from it) installs this handler instead, after
// ros::init(..., ros::init_options::NoSigintHandler), and calls ros::shutdown() itself.
#ifndef LIFELONG_MAPPING_ROS_SHUTDOWN_REQUEST_H_
#define LIFELONG_MAPPING_ROS_SHUTDOWN_REQUEST_H_

namespace lifelong_mapping {
namespace ros_conversions {

// SIGINT and SIGTERM then only set a flag (a second SIGINT still ends the process at once).
void InstallShutdownRequest();
// Whether a SIGINT or SIGTERM came.
bool ShutdownRequested();
// Whether a second one came after it: a SIGTERM after the SIGINT is roslaunch's escalation (15 s
// after its SIGINT, with a SIGKILL 2 s later), so whatever the node still waits for is given up
// and what it must save is saved now.
bool StopWaitingRequested();
// Returns once a SIGINT or SIGTERM came (true) or ROS shut down by itself, e.g. rosnode kill
// (false: nothing more can be sent or received).
bool WaitForShutdownRequest();

}  // namespace ros_conversions
}  // namespace lifelong_mapping

#endif  // LIFELONG_MAPPING_ROS_SHUTDOWN_REQUEST_H_
