# Sourced by every script: Debian's python3 (with the ROS modules) before pyenv's, and the workspace.
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export PYTHON_EXECUTABLE=/usr/bin/python3
LM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export LM_ROOT
export LM_WS="${LM_WS:-$LM_ROOT/ws}"
export LM_OUT="${LM_OUT:-$LM_ROOT/out}"
export ROS_HOME="${ROS_HOME:-$LM_WS/ros_home}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$ROS_HOME/log}"
lm_source_ws() {
  if [ -f "$LM_WS/devel/setup.bash" ]; then
    # shellcheck disable=SC1091
    set +u; source "$LM_WS/devel/setup.bash"; set -u
  fi
}
