#!/bin/bash
# Installs what lifelong_mapping needs from Debian 12's archive; idempotent (installs only what is
# missing, and runs apt-get update only when something is missing).
set -euo pipefail
source "$(dirname "$0")/env.sh"
PACKAGES=(
  build-essential cmake pkg-config bzip2 libbz2-dev bc
  catkin python3-catkin-pkg ros-base-dev ros-message-generation ros-message-runtime
  libroscpp-dev libros-rosgraph-msgs-dev libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev libnav-msgs-dev
  libvisualization-msgs-dev libtf2-dev libtf2-ros-dev libtf2-msgs-dev libtf2-geometry-msgs-dev
  librosbag-dev python3-rosbag python3-rostest librostest-dev python3-roslaunch rosbash
  python3-rosnode python3-rostopic python3-rosservice python3-rosmsg
  python3-std-msgs python3-geometry-msgs python3-nav-msgs
  libgtest-dev googletest libeigen3-dev libceres-dev libopencv-dev libsqlite3-dev zlib1g-dev liboctomap-dev
  mrpt-common mrpt-apps libmrpt-obs-dev
  libyaml-cpp-dev
  python3-numpy python3-matplotlib python3-yaml
  rviz xvfb imagemagick
)
missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install_deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" </dev/null
