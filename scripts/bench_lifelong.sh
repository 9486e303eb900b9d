#!/bin/bash
# make bench-lifelong (issue 4, seed 000 Sec. IV): MISSIONS (default 50) missions in a row on one
# map store, the logs replayed in shuffled order with a relocalization dropout (DROPOUT, default
# 0.3: the paper's lighting failures), three times — without pruning, with naive pruning and with
# cost-sorted pruning (ε_q = EPSILON_Q_PCT percent of the occupied cells, default 0 as in the
# paper's experiment: no pruning call may lose an occupied cell) — then the
# report: one `lifelong variant=...` line per variant, the plots, and the local maps that pruning
# leaves of the unpruned run's final set for several ε_q (Fig. 8), in out/bench-lifelong.
# Logs: LOGS (paths separated by colons: file names may hold spaces), else the mrpt-common SENA log plus Intel and ACES from
# ../shared/datasets when present. BENCH_CORES (e.g. "0,1") runs the variants side by side, one per
# core (a variant is one process at a time, so its memory and times stay its own); default: one
# after the other on BENCH_CORE (0). OUT and LM_BIN override the output folder and the binaries.
# SLAM_CONFIG and MAPS_CONFIG override config/slam.yaml and config/local_maps.yaml.
# RESUME=1 continues an interrupted run in OUT (lifelong_missions --resume) instead of starting over.
set -euo pipefail
source "$(dirname "$0")/env.sh"
lm_source_ws
BIN="${LM_BIN:-$LM_WS/devel/lib/lifelong_mapping}"
[ -n "${LM_BIN:-}" ] && export LD_LIBRARY_PATH="$LM_BIN:$LD_LIBRARY_PATH"  # its own copy of the libraries too
OUT="${OUT:-$LM_OUT/bench-lifelong}"
MISSIONS="${MISSIONS:-50}"
DROPOUT="${DROPOUT:-0.3}"
EPSILON_Q_PCT="${EPSILON_Q_PCT:-0}"
SEED="${SEED:-1}"
CORE="${BENCH_CORE:-0}"
mkdir -p "$OUT"
logs=()
if [ -n "${LOGS:-}" ]; then
  IFS=: read -r -a logs <<< "$LOGS"
else
  logs=("/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog")
  DATASETS="${DATASETS:-$LM_ROOT/../shared/datasets}"
  for f in "$DATASETS/intel-lab/intel.clf.bz2" "$DATASETS/aces/aces.clf.bz2"; do
    if [ -f "$f" ]; then logs+=("$f"); else echo "bench-lifelong: $f not found (../shared), not used"; fi
  done
fi
log_args=()
for l in "${logs[@]}"; do log_args+=(--log "$l"); done
echo "bench-lifelong: $MISSIONS missions, dropout $DROPOUT, epsilon_q $EPSILON_Q_PCT %, ${#logs[@]} log(s), output $OUT"
IFS=, read -r -a cores <<< "${BENCH_CORES:-$CORE}"
run_variant() {  # variant core
  local store="$OUT/$1.db"
  local resume=()
  if [ -n "${RESUME:-}" ]; then resume=(--resume); else rm -f "$store" "$store-journal" "$store.next"; fi
  taskset -c "$2" "$BIN/lifelong_missions" --store "$store" --csv "$OUT/$1.csv" --variant "$1" \
    --missions "$MISSIONS" --dropout "$DROPOUT" --seed "$SEED" --epsilon-q-pct "$EPSILON_Q_PCT" \
    --config "${SLAM_CONFIG:-$LM_ROOT/config/slam.yaml}" --local-maps-config "${MAPS_CONFIG:-$LM_ROOT/config/local_maps.yaml}" \
    "${log_args[@]}" \
    "${resume[@]}" 2> >(tee ${RESUME:+-a} "$OUT/$1.log" >&2) > /dev/null
}
pids=()
# One variant failed: the others still running are stopped (their lifelong_missions too, whose
# mission child dies with it), so that a rerun does not delete stores they are writing.
variant_failed() {
  echo "bench-lifelong: a variant failed; stopping the others" >&2
  for pid in "${pids[@]}"; do pkill -TERM -P "$pid" 2>/dev/null || true; kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  exit 1
}
# Waits for whichever variant ends first (wait -n: a failure is seen at once, not after the
# variants started before it) and takes it off the list.
wait_one() {
  local ended
  wait -n -p ended "${pids[@]}" || variant_failed
  local left=()
  for pid in "${pids[@]}"; do [ "$pid" = "$ended" ] || left+=("$pid"); done
  pids=("${left[@]}")
}
slot=0
for variant in none naive sorted; do
  if [ "${#pids[@]}" -ge "${#cores[@]}" ]; then wait_one; fi  # every core busy
  run_variant "$variant" "${cores[$((slot % ${#cores[@]}))]}" &
  pids+=($!)
  slot=$((slot + 1))
done
while [ "${#pids[@]}" -gt 0 ]; do wait_one; done
# The ε_q sweep prunes under the combination of Eq. 5 the missions rendered with (newest_evidence).
"$BIN/lifelong_report" --none "$OUT/none.csv" --naive "$OUT/naive.csv" --sorted "$OUT/sorted.csv" --out "$OUT" \
  --store "$OUT/none.db" --local-maps-config "${MAPS_CONFIG:-$LM_ROOT/config/local_maps.yaml}" \
  | tee "$OUT/results.txt"
