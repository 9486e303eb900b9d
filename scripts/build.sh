#!/bin/bash
# Builds the package in a catkin workspace inside the checkout ($LM_WS, ignored by git).
set -euo pipefail
source "$(dirname "$0")/env.sh"
mkdir -p "$LM_WS/src"
if [ ! -e "$LM_WS/src/lifelong_mapping" ]; then ln -s "$LM_ROOT" "$LM_WS/src/lifelong_mapping"; fi
cd "$LM_WS"
catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON \
  -j"${LM_JOBS:-2}" "$@"
