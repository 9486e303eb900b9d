#!/bin/bash
# Optimizes the public 2D pose graphs with the SE-Sync cost model and prints our optimum beside the
# published one (Rosen et al. 2019, Table 1). Extra arguments go to bench_graph (e.g. --init file).
set -euo pipefail
source "$(dirname "$0")/env.sh"
lm_source_ws
DATASETS=${DATASETS:-$LM_ROOT/../shared/datasets}
if [ ! -d "$DATASETS" ]; then
  echo "bench-graph: no datasets at $DATASETS, skipping"
  exit 0
fi
BENCH="$LM_WS/devel/lib/lifelong_mapping/bench_graph"
if [ ! -x "$BENCH" ]; then
  echo "bench-graph: $BENCH not built (run scripts/build.sh)" >&2
  exit 2
fi
files=()
for name in intel manhattan city10000 CSAIL ais2klinik; do
  f="$DATASETS/posegraph-2d-g2o-sesync/$name.g2o"
  [ -f "$f" ] && files+=("$f")
done
shopt -s nullglob
files+=("$DATASETS"/posegraph-2d-toro/*.graph "$DATASETS"/posegraph-2d-g2o-carlone/*.g2o)
shopt -u nullglob
if [ ${#files[@]} -eq 0 ]; then
  echo "bench-graph: no pose graphs under $DATASETS, skipping"
  exit 0
fi
status=0
"$BENCH" "$@" "${files[@]}" || status=$?
echo "published graph=manhattan cost=6432 source=SE-Sync Table 1"
echo "published graph=city10000 cost=638.6 source=SE-Sync Table 1"
echo "published graph=CSAIL cost=31.70 source=SE-Sync Table 1"
echo "published graph=intel cost=52.35 source=SE-Sync Table 1"
echo "published graph=ais2klinik cost=188.5 source=SE-Sync Table 1"
exit $status
