#!/bin/bash
# make demo: the full node pipeline on a real log that Debian ships (mrpt-common's SENA Telecom
# Faculty one-loop log): rawlog -> rosbag, roslaunch bag.launch (rosbag play --clock into
# slam_graph_node and local_maps_node), both nodes' ~save_map, an rviz screenshot under Xvfb, and
# a summary. Output folder: out/demo.
set -euo pipefail
source "$(dirname "$0")/env.sh"
lm_source_ws
RAWLOG="/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog"
OUT="$LM_OUT/demo"
RATE="${DEMO_RATE:-3}"
BIN="$LM_WS/devel/lib/lifelong_mapping"
[ -f "$RAWLOG" ] || { echo "demo: $RAWLOG is missing (package mrpt-common)"; exit 1; }
rm -rf "$OUT"; mkdir -p "$OUT"
echo "demo: output folder $OUT"

echo "demo: converting the MRPT rawlog into a rosbag"
"$BIN/rawlog_to_bag" "$RAWLOG" "$OUT/sena.bag" 2>&1 | tail -1

export ROS_MASTER_URI="http://localhost:${DEMO_ROS_PORT:-11412}"
export DISPLAY="${DEMO_DISPLAY:-:93}"
cleanup() {
  [ -n "${RVIZ_PID:-}" ] && kill "$RVIZ_PID" 2>/dev/null || true
  [ -n "${LAUNCH_PID:-}" ] && kill -INT "$LAUNCH_PID" 2>/dev/null && wait "$LAUNCH_PID" 2>/dev/null || true
  [ -n "${XVFB_PID:-}" ] && kill "$XVFB_PID" 2>/dev/null || true
}
trap cleanup EXIT
Xvfb "$DISPLAY" -screen 0 1280x960x24 >/dev/null 2>&1 &
XVFB_PID=$!

echo "demo: roslaunch lifelong_mapping bag.launch (rate $RATE) with rviz under Xvfb"
START=$(date +%s.%N)
roslaunch -p "${DEMO_ROS_PORT:-11412}" lifelong_mapping bag.launch bag:="$OUT/sena.bag" rate:="$RATE" rviz:=true \
  > "$OUT/roslaunch.log" 2>&1 </dev/null &
LAUNCH_PID=$!
# Wait for the player to start, then to finish.
player_running() { pgrep -f "rosbag/play .*$OUT/sena.bag" >/dev/null; }
for _ in $(seq 60); do player_running && break; sleep 1; done
player_running || { echo "demo: the bag player did not start; see $OUT/roslaunch.log"; tail -20 "$OUT/roslaunch.log"; exit 1; }
while player_running; do sleep 1; done
sleep 6   # the node drains its queue and the map timer renders once more
END=$(date +%s.%N)

echo "demo: rosservice call /slam_graph_node/optimize (the loop closures found since the last optimization)"
rosservice call /slam_graph_node/optimize > "$OUT/optimize.txt"
grep -E "^(success|message|seconds):" "$OUT/optimize.txt"
grep -q "success: True" "$OUT/optimize.txt" || { echo "demo: optimize failed"; exit 1; }
sleep 2   # local_maps_node re-renders /map from the optimized graph
echo "demo: rosservice call /slam_graph_node/save_map"
rosservice call /slam_graph_node/save_map "directory: '$OUT'" | tee "$OUT/save_map.txt"
grep -q "success: True" "$OUT/save_map.txt" || { echo "demo: save_map failed"; exit 1; }
echo "demo: rosservice call /local_maps_node/save_map (the global grid rendered from the local maps)"
rosservice call /local_maps_node/save_map "directory: '$OUT'" | tee "$OUT/save_local_maps.txt"
grep -q "success: True" "$OUT/save_local_maps.txt" || { echo "demo: local_maps_node/save_map failed"; exit 1; }
LOCAL_MAPS=$(rosservice call /local_maps_node/get_local_maps "{ids: [], with_cells: false}" | grep -c "^    id:" || true)
sleep 2
# rviz under Xvfb has been seen to die at start-up (a segfault, once in a fresh clone on a busy
# machine): then the screenshot would be a black screen. Start it again: /map, the graph and the
# path are latched, so it shows what the run made (the local-map bounds only if they were ever
# published; the bag's clock has stopped). Only the launch's rviz or ours counts.
rviz_running() {
  pgrep -P "$LAUNCH_PID" -x rviz >/dev/null || { [ -n "${RVIZ_PID:-}" ] && kill -0 "$RVIZ_PID" 2>/dev/null; }
}
if ! rviz_running; then
  echo "demo: rviz exited during the run (see $OUT/roslaunch.log); starting it again for the screenshot"
  rosrun rviz rviz -d "$(rospack find lifelong_mapping)/rviz/lifelong_mapping.rviz" > "$OUT/rviz_restart.log" 2>&1 </dev/null &
  RVIZ_PID=$!
  sleep 12
fi
if rviz_running; then
  import -window root "$OUT/rviz.png" 2>/dev/null || echo "demo: no screenshot (imagemagick import failed)"
else
  echo "demo: rviz is not running (see $OUT/roslaunch.log): no screenshot"
  rm -f "$OUT/rviz.png"
fi
GRAPH_NODES=$(grep -c ^VERTEX_SE2 "$OUT/graph.g2o" || true)
LOOPS=$(awk '$1=="EDGE_SE2" && ($3-$2>1 || $2-$3>1)' "$OUT/graph.g2o" | wc -l)
{
  echo "lifelong_mapping demo — $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "log: $RAWLOG (Debian mrpt-common)"
  echo "pipeline: rawlog_to_bag -> roslaunch bag.launch (rosbag play --clock -r $RATE) -> slam_graph_node + local_maps_node -> both ~save_map"
  echo "graph nodes: $GRAPH_NODES, loop-closure edges: $LOOPS, local maps: $LOCAL_MAPS"
  echo "wall time of the playback: $(echo "$END - $START" | bc) s"
  grep -o 'message: .*' "$OUT/save_map.txt" || true
  tr -d '\n' < "$OUT/save_local_maps.txt" | grep -o 'message: "[^"]*"' | sed -E 's/\\ *\\ / /g; s/\\ *//g' || true
  echo "files:"; ls -1 "$OUT" | sed 's/^/  /'
} | tee "$OUT/summary.txt"
echo "demo: global map rendered from the local maps in $OUT/local_maps.pgm (+ .yaml for map_server, .png);"
echo "      keyframe grid of slam_graph_node in $OUT/map.pgm; rviz screenshot $OUT/rviz.png"
