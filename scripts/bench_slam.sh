#!/bin/bash
# make bench-slam: the offline SLAM runner on every dataset folder of $DATASETS (default
# ../shared/datasets) holding a raw CARMEN log (*.clf, *.clf.bz2) and a *.relations file, scored
# with the Kümmerle et al. 2009 relations metric, and MRPT's icp-slam on the same log in the same
# run. Both are pinned to one core. The other real logs (no usable relations) are mapped too and
# their maps saved as PNG for a person to look at (out/bench-slam/maps/NAME.png, at most 1600 px;
# the full-resolution PGM/PNG next to each run's trajectory). Output: out/bench-slam/.
set -euo pipefail
source "$(dirname "$0")/env.sh"
lm_source_ws
DATASETS="${DATASETS:-$LM_ROOT/../shared/datasets}"
if [ ! -d "$DATASETS" ]; then
  echo "bench-slam: no datasets at $DATASETS (they come with ../shared), skipping"
  exit 0
fi
DATASETS="$(cd "$DATASETS" && pwd)"
BIN="$LM_WS/devel/lib/lifelong_mapping"
OUT="$LM_OUT/bench-slam"
CORE="${BENCH_CORE:-0}"
mkdir -p "$OUT"
echo "bench-slam: datasets $DATASETS, output $OUT, pinned to core $CORE ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"
MAPS="$OUT/maps"; mkdir -p "$MAPS"
RESULTS="$OUT/results.txt"
: > "$RESULTS"

report() { echo "$1" | tee -a "$RESULTS"; }
failed=0

for dir in "$DATASETS"/*/; do
  name=$(basename "$dir")
  log=$(ls "$dir"*.clf "$dir"*.clf.bz2 2>/dev/null | head -1 || true)
  relations=$(ls "$dir"*.relations 2>/dev/null | head -1 || true)
  [ -n "$log" ] && [ -n "$relations" ] || continue
  short=$(basename "$log"); short=${short%%.*}
  work="$OUT/$short"; mkdir -p "$work"
  echo "bench-slam: $short: converting $log" >&2
  if ! "$BIN/carmen_to_bag" "$log" "$work/$short.bag" 2>"$work/convert.log" >/dev/null; then
    report "dataset=$short failed (converting: see $work/convert.log)"; failed=1; continue
  fi
  echo "bench-slam: $short: offline_slam (ours)" >&2
  if ! taskset -c "$CORE" "$BIN/offline_slam" --input "$work/$short.bag" --output "$work/ours" \
      --config "$LM_ROOT/config/slam.yaml" > "$work/ours.log" 2> "$work/ours.err"; then
    report "dataset=$short failed (offline_slam: see $work/ours.err)"; failed=1; continue
  fi
  line=$(grep "^offline_slam " "$work/ours.log" | tail -1)
  cp "$work/ours/map_preview.png" "$MAPS/$short.png"
  data_s=$(echo "$line" | sed -nE 's/.* data_s=([0-9.]+).*/\1/p')
  slam_s=$(echo "$line" | sed -nE 's/.* slam_s=([0-9.]+).*/\1/p')
  # (An assignment's status is its command's, which `report "$(...)"` would have lost.)
  if figures=$("$BIN/eval_relations" --trajectory "$work/ours/trajectory.txt" --relations "$relations" --name "$short" \
      --data-seconds "$data_s" --wall-seconds "$slam_s" 2> "$work/eval.err"); then
    report "$figures"
  else
    report "${figures:-dataset=$short} failed (eval_relations: see $work/eval.err)"; failed=1
  fi
  echo "bench-slam: $short: MRPT icp-slam" >&2
  if taskset -c "$CORE" "$LM_ROOT/scripts/mrpt_icp_slam_baseline.sh" "$log" "$work/mrpt" > "$work/mrpt.log" 2>&1; then
    mrpt_s=$(sed -nE 's/^wall_s=([0-9.]+)$/\1/p' "$work/mrpt.log" | tail -1)
    if figures=$("$BIN/eval_relations" --trajectory "$work/mrpt/trajectory.txt" --relations "$relations" --name "$short-mrpt" \
        --data-seconds "$data_s" --wall-seconds "${mrpt_s:-0}" 2>> "$work/mrpt.log"); then
      report "$figures"
    else
      report "dataset=$short-mrpt failed (eval_relations: see $work/mrpt.log)"
    fi
  else
    report "dataset=$short-mrpt failed (see $work/mrpt.log)"
  fi
done

# The logs without usable relations: maps for a person to look at.
for input in "$DATASETS"/mit-csail/*.clf.bz2 "$DATASETS"/fr-clinic/*.clf.bz2 "$DATASETS"/mit-killian/*.rawlog \
             "$DATASETS"/ual-almeria-2d-laser-odometry/*.rawlog "$DATASETS"/coreslam-mines-paristech/*.dat; do
  [ -f "$input" ] || continue
  short=$(basename "$input"); short=${short%%.*}
  echo "bench-slam: map of $short" >&2
  if taskset -c "$CORE" "$BIN/offline_slam" --input "$input" --output "$MAPS/$short" --config "$LM_ROOT/config/slam.yaml" \
      > "$MAPS/$short.log" 2>&1; then
    cp "$MAPS/$short/map_preview.png" "$MAPS/$short.png"
    report "map dataset=$short png=$MAPS/$short.png $(grep "^offline_slam " "$MAPS/$short.log" | tail -1 | grep -oE 'scans=[0-9]+ .*loop_closures=[0-9]+|realtime_factor=[0-9.]+' | tr '\n' ' ')"
  else
    report "map dataset=$short failed (see $MAPS/$short.log)"
  fi
done
echo "bench-slam: figures in $RESULTS"
# Our own run failing on a dataset with relations fails the benchmark (after the others ran).
exit "$failed"
