#!/bin/bash
# make bench-nodes: slam_graph_node through a ROS master as a user runs it (bag played with
# --clock), while a client asks ~relative_covariance for the exact marginal of the first to the
# newest node every PROBE_PERIOD s (default 2): does TF map -> odom keep flowing, and does the node
# keep every keyframe, while it answers? The bag: the first DATA_S s (default 900) of Intel from
# $DATASETS (default ../shared/datasets), else Debian mrpt-common's SENA log; played at RATE
# (default 8); the node pinned to BENCH_CORE (default 1). Prints one line
#   nodes bag=NAME data_s=X rate=X keyframes=N loop_closures=N tf_gap_max_s=X ... wall_s=X
# Output: out/bench-nodes/ (the bag, the node's log).
set -euo pipefail
source "$(dirname "$0")/env.sh"
lm_source_ws
DATASETS="${DATASETS:-$LM_ROOT/../shared/datasets}"
BIN="${BIN:-$LM_WS/devel/lib/lifelong_mapping}"  # BIN=DIR: another build's binaries (an A/B)
OUT="$LM_OUT/bench-nodes"
RATE="${RATE:-8}" DATA_S="${DATA_S:-900}" PERIOD="${PROBE_PERIOD:-2}" CORE="${BENCH_CORE:-1}"
PORT="${BENCH_PORT:-11511}"
export LD_LIBRARY_PATH="$(dirname "$BIN")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"  # that build's libraries too
mkdir -p "$OUT"
intel=$(ls "$DATASETS"/intel*/intel.clf.bz2 "$DATASETS"/intel*/intel.clf 2>/dev/null | head -1 || true)
if [ -n "$intel" ]; then
  name=intel bag="$OUT/intel.bag"
  [ -s "$bag" ] || "$BIN/carmen_to_bag" "$intel" "$bag" > "$OUT/convert.log" 2>&1 \
    || { echo "bench-nodes: converting the log failed; see $OUT/convert.log" >&2; exit 1; }
else
  echo "bench-nodes: no Intel log under $DATASETS (it comes with ../shared); the mrpt-common SENA log instead"
  name=sena bag="$OUT/sena.bag"
  [ -s "$bag" ] || "$BIN/rawlog_to_bag" "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog" "$bag" > "$OUT/convert.log" 2>&1 \
    || { echo "bench-nodes: converting the log failed; see $OUT/convert.log" >&2; exit 1; }
fi
bag_s=$(rosbag info -y -k duration "$bag")
play_s=$(/usr/bin/python3 -c "print(min($DATA_S, $bag_s))")
export ROS_MASTER_URI="http://localhost:$PORT" ROS_HOME="$OUT/ros_home" ROSCONSOLE_STDOUT_LINE_BUFFERED=1
mkdir -p "$ROS_HOME"
if rosparam list > /dev/null 2>&1; then
  echo "bench-nodes: a ROS master already answers on port $PORT (a run left over?); stop it or set BENCH_PORT" >&2
  exit 1
fi
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT
echo "bench-nodes: $name, ${play_s} s of data at ${RATE}x, slam_graph_node on core $CORE ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), master on port $PORT"
roscore -p "$PORT" > "$OUT/roscore.log" 2>&1 & pids+=($!)
for _ in $(seq 100); do rosparam list > /dev/null 2>&1 && break; sleep 0.1; done
rosparam list > /dev/null 2>&1 || { echo "bench-nodes: roscore did not start (see $OUT/roscore.log)" >&2; exit 1; }
rosparam set /use_sim_time true
rosparam load "$LM_ROOT/config/slam.yaml" /slam_graph_node
start=$(date +%s.%N)
taskset -c "$CORE" "$BIN/slam_graph_node" > "$OUT/slam_graph_node.log" 2>&1 & node=$!; pids+=($node)
for _ in $(seq 100); do rosservice list 2>/dev/null | grep -q relative_covariance && break; sleep 0.1; done
probe_s=$(/usr/bin/python3 -c "print($play_s / $RATE + 5)")
"$LM_ROOT/scripts/node_latency_probe.py" "$probe_s" "$PERIOD" 10 > "$OUT/probe.txt" & probe=$!; pids+=($probe)
rosbag play --clock --quiet -r "$RATE" -u "$play_s" "$bag" > /dev/null 2>&1
wait "$probe" || true
if ! kill -INT "$node" 2>/dev/null; then
  echo "bench-nodes: slam_graph_node died during the bag (see $OUT/slam_graph_node.log)" >&2
  exit 1
fi
for _ in $(seq 600); do grep -q "final graph published" "$OUT/slam_graph_node.log" && break; sleep 0.1; done
wall=$(/usr/bin/python3 -c "print('%.1f' % ($(date +%s.%N) - $start))")
final=$(grep "final graph published" "$OUT/slam_graph_node.log" | tail -1 || true)
[ -n "$final" ] || echo "bench-nodes: no final graph within 60 s of SIGINT (see $OUT/slam_graph_node.log)" >&2
keyframes=$(echo "$final" | sed -nE 's/.*\(([0-9]+) nodes, ([0-9]+) loop closures.*/\1/p')
loops=$(echo "$final" | sed -nE 's/.*\(([0-9]+) nodes, ([0-9]+) loop closures.*/\2/p')
echo "nodes bag=$name data_s=$play_s rate=$RATE keyframes=${keyframes:-0} loop_closures=${loops:-0} $(cat "$OUT/probe.txt") wall_s=$wall"
