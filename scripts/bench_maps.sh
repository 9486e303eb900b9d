#!/bin/bash
# make bench-maps (issue 3): (1) render time of the global grid against the number of local maps
# (synthetic 200 x 200-cell maps, one core), printed as `render L=...` lines and drawn into
# out/bench-maps/render_curve.png; (2) map quality on real logs: each raw log (the mrpt-common SENA
# log, and those of ../shared/datasets or DATASETS=DIR when present) goes through offline_slam with
# the adaptive local maps, and the render of the local maps at the final poses is compared cell by
# cell with one grid of the same keyframe scans at the same poses:
#   agreement dataset=NAME percent=X percent_known=X local_maps=N ...
# percent counts every cell of the reference raster (free, occupied or unknown in both); percent_known
# only the cells that are free or occupied in either grid.
set -euo pipefail
source "$(dirname "$0")/env.sh"
lm_source_ws
BIN="$LM_WS/devel/lib/lifelong_mapping"
OUT="$LM_OUT/bench-maps"
CORE="${BENCH_CORE:-0}"
mkdir -p "$OUT/maps"
RESULTS="$OUT/results.txt"
: > "$RESULTS"
report() { echo "$1" | tee -a "$RESULTS"; }
echo "bench-maps: output $OUT, pinned to core $CORE ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"

taskset -c "$CORE" "$BIN/bench_maps" --plot "$OUT/render_curve.png" | while read -r line; do report "$line"; done

inputs=("/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog")
DATASETS="${DATASETS:-$LM_ROOT/../shared/datasets}"
if [ -d "$DATASETS" ]; then
  for input in "$DATASETS"/*/*.clf "$DATASETS"/*/*.clf.bz2 "$DATASETS"/*/*.rawlog "$DATASETS"/coreslam-*/*.dat; do
    [ -f "$input" ] || continue
    case "$input" in *.gfs.*|*corrected*) continue ;; esac   # GMapping-corrected reference logs, never SLAM input
    inputs+=("$input")
  done
else
  echo "bench-maps: no datasets at $DATASETS (they come with ../shared); only the mrpt-common log"
fi
for input in "${inputs[@]}"; do
  [ -f "$input" ] || { echo "bench-maps: $input is missing, skipped"; continue; }
  short=$(basename "$input"); short=${short%%.*}; short=${short// /_}
  work="$OUT/maps/$short"
  echo "bench-maps: $short: offline_slam with adaptive local maps" >&2
  if taskset -c "$CORE" "$BIN/offline_slam" --input "$input" --output "$work" --config "$LM_ROOT/config/slam.yaml" \
      --local-maps-config "$LM_ROOT/config/local_maps.yaml" > "$work.log" 2>&1; then
    line=$(grep "^local_maps " "$work.log" | tail -1)
    field() { echo "$line" | sed -nE "s/.* $1=([0-9.]+).*/\1/p"; }
    cp "$work/local_maps.png" "$OUT/maps/$short.png"
    report "agreement dataset=$short percent=$(field agreement_all_pct) percent_known=$(field agreement_known_pct) local_maps=$(echo "$line" | sed -nE 's/.* maps=([0-9]+).*/\1/p') occupied_ref=$(field occ_ref) occupied_both=$(field occ_both) render_ms=$(field render_ms) memory_mb=$(field memory_mb)"
  else
    report "agreement dataset=$short failed (see $work.log)"
  fi
done
echo "bench-maps: figures in $RESULTS, render curve $OUT/render_curve.png, maps in $OUT/maps"
