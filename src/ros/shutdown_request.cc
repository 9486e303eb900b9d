#include "lifelong_mapping_ros/shutdown_request.h"

#include <ros/ros.h>

#include <signal.h>

#include <csignal>

namespace lifelong_mapping {
namespace ros_conversions {
namespace {

volatile std::sig_atomic_t requests = 0;

void OnSignal(int signal) {
  if (signal == SIGINT && requests > 0) {  // asked twice: stop now, as roscpp would have
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
    return;
  }
  requests = requests + 1;
}

}  // namespace

void InstallShutdownRequest() {
  // Each signal blocked while the other's handler counts, so that no count is lost between them.
  struct sigaction action = {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool ShutdownRequested() { return requests > 0; }

bool StopWaitingRequested() { return requests > 1; }

bool WaitForShutdownRequest() {
  while (ros::ok() && !ShutdownRequested()) ros::WallDuration(0.05).sleep();
  return ShutdownRequested() && ros::ok();
}

}  // namespace ros_conversions
}  // namespace lifelong_mapping
