#!/bin/bash
# Builds the package in a catkin workspace inside the checkout ($LM_WS, ignored by git).
# The workspace's src/lifelong_mapping is a folder of links to the checkout's top-level entries
# (not one link to the checkout itself, which holds the workspace: roslaunch follows links while
# it searches a package and would loop forever).
set -euo pipefail
source "$(dirname "$0")/env.sh"
PKG="$LM_WS/src/lifelong_mapping"
[ -L "$PKG" ] && rm "$PKG"
mkdir -p "$PKG"
for entry in "$LM_ROOT"/* "$LM_ROOT"/.ci; do
  name=$(basename "$entry")
  case "$name" in ws|ws_*|out) continue ;; esac
  [ -e "$PKG/$name" ] || ln -s "$entry" "$PKG/$name"
done
# Drop links whose target is gone.
find "$PKG" -maxdepth 1 -xtype l -delete
cd "$LM_WS"
catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON \
  -j"${LM_JOBS:-2}" "$@"
