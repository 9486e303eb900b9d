#!/bin/bash
# MRPT icp-slam baseline on a CARMEN log: converts it with our carmen_to_rawlog (original stamps),
# runs icp-slam headless with config/mrpt_icp_slam.ini and writes OUTDIR/trajectory.txt with the
# estimated robot pose after every scan, "stamp x y theta" (stamp = the scan's original stamp).
# The last line printed on stdout is "wall_s=X", the wall time of icp-slam alone.
#
#   scripts/mrpt_icp_slam_baseline.sh INPUT.clf[.bz2] OUTDIR [--max-scans N]
#
# Environment: LM_WS (workspace holding devel/lib/lifelong_mapping/carmen_to_rawlog),
# CARMEN_TO_RAWLOG (path to the converter, overrides LM_WS), ICP_SLAM_INI (another config).
set -euo pipefail
source "$(dirname "$0")/env.sh"

usage() { echo "usage: $0 INPUT.clf[.bz2] OUTDIR [--max-scans N]" >&2; exit 1; }
[ $# -ge 2 ] || usage
INPUT="$1"; OUTDIR="$2"; shift 2
EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in
    --max-scans) [ $# -ge 2 ] || usage; EXTRA+=(--max-scans "$2"); shift 2 ;;
    *) usage ;;
  esac
done
[ -r "$INPUT" ] || { echo "$0: cannot read '$INPUT'" >&2; exit 2; }

CONVERTER="${CARMEN_TO_RAWLOG:-$LM_WS/devel/lib/lifelong_mapping/carmen_to_rawlog}"
[ -x "$CONVERTER" ] || { echo "$0: no carmen_to_rawlog at '$CONVERTER' (build the package or set CARMEN_TO_RAWLOG)" >&2; exit 2; }
command -v icp-slam >/dev/null || { echo "$0: icp-slam not found (apt-get install mrpt-apps)" >&2; exit 2; }
INI_SRC="${ICP_SLAM_INI:-$LM_ROOT/config/mrpt_icp_slam.ini}"

mkdir -p "$OUTDIR"
OUTDIR="$(cd "$OUTDIR" && pwd)"
RAWLOG="$OUTDIR/input.rawlog"
STAMPS="$OUTDIR/input_stamps.txt"
ICP_DIR="$OUTDIR/icp_slam"   # icp-slam deletes everything in its output directory: keep it apart

echo "converting $INPUT -> $RAWLOG" >&2
"$CONVERTER" "$INPUT" "$RAWLOG" --stamps "$STAMPS" "${EXTRA[@]}"
SCANS=$(wc -l < "$STAMPS")

# The config with this run's output directory.
INI="$OUTDIR/icp_slam.ini"
sed "s|^logOutput_dir *=.*|logOutput_dir = $ICP_DIR|" "$INI_SRC" > "$INI"

# icp-slam opens no window with SHOW_PROGRESS_3D_REAL_TIME = 0, so no display is needed. Its main
# loop polls the keyboard (ESC stops it): give it /dev/null as stdin.
echo "running icp-slam on $SCANS scans (log: $OUTDIR/icp_slam.log)" >&2
T0=$(date +%s.%N)
if ! icp-slam "$INI" "$RAWLOG" < /dev/null > "$OUTDIR/icp_slam.log" 2>&1; then
  echo "$0: icp-slam failed; last lines of $OUTDIR/icp_slam.log:" >&2
  tail -n 20 "$OUTDIR/icp_slam.log" >&2
  exit 3
fi
T1=$(date +%s.%N)
WALL=$(awk -v a="$T0" -v b="$T1" 'BEGIN { printf "%.1f", b - a }')

# log_estimated_path.txt has one line "step x y yaw" per processed observation, in rawlog order:
# step 2k is the odometry of scan k, step 2k+1 the scan itself (the pose after ICP on it).
PATH_FILE="$ICP_DIR/log_estimated_path.txt"
[ -s "$PATH_FILE" ] || { echo "$0: icp-slam wrote no $PATH_FILE" >&2; exit 3; }
STEPS=$(wc -l < "$PATH_FILE")
if [ "$STEPS" -ne $((2 * SCANS)) ]; then
  echo "$0: warning: $STEPS steps in $PATH_FILE for $SCANS scans (expected $((2 * SCANS)))" >&2
fi
awk 'NR == FNR { stamp[FNR - 1] = $1; n = FNR; next }
     ($1 % 2) == 1 { k = ($1 - 1) / 2; if (k < n) printf "%s %s %s %s\n", stamp[k], $2, $3, $4 }' \
  "$STAMPS" "$PATH_FILE" > "$OUTDIR/trajectory.txt"
POSES=$(wc -l < "$OUTDIR/trajectory.txt")
echo "scans=$SCANS poses=$POSES trajectory=$OUTDIR/trajectory.txt simplemap=$ICP_DIR/_finalmap_.simplemap"
echo "wall_s=$WALL"
