#!/usr/bin/env bash
# The README's main command (until the daemon exists): installs the packages, builds accelcal,
# simulates an operator turning an MPU6050 with random true errors (within the datasheet
# tolerances) through hand-held poses, solves the recording, and prints the achieved error
# against the simulator's truth (RMS over the whole sphere, mg) beside the solver's prediction.
# Usage: tools/demo.sh [--seed N] [--poses N] [--build-dir DIR]
# Exits non-zero when a step fails (build, simulate, or no acceptable calibration).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
seed=$(( $(date +%s) % 100000 ))
poses=12
while (($#)); do
  case "$1" in
    --seed) seed=$2; shift 2 ;;
    --poses) poses=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "demo: unknown argument $1" >&2; exit 2 ;;
  esac
done

"$here/tools/install-deps.sh"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)" --target accelcal
accelcal="$build/tools/accelcal/accelcal"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo
echo "== Simulated session: seed $seed, $poses hand-held poses of 3 s, 3.5 mg noise at 100 Hz"
"$accelcal" simulate --seed "$seed" --poses "$poses" --hand-held \
  --truth-out "$work/truth.json" -o "$work/session.csv"
echo "   recording: $(grep -vc '^#' "$work/session.csv") lines; true error drawn at random (kept from the solver)"

echo
echo "== accelcal solve (summary; the calibration JSON goes to $work/calibration.json)"
"$accelcal" solve "$work/session.csv" --truth "$work/truth.json" -o "$work/calibration.json"

echo
echo "== For contrast: the six faces alone (cross-axis terms unobservable without tilted poses)"
"$accelcal" simulate --seed "$seed" --poses faces --hand-held \
  --truth-out "$work/truth-faces.json" -o "$work/faces.csv"
"$accelcal" solve -q "$work/faces.csv" --truth "$work/truth-faces.json" \
  -o "$work/calibration-faces.json" || true
