#!/usr/bin/env bash
# Regenerates docs/report-example.png, the README's picture of a report: a simulated hand-held
# session (fixed seed) solved and reported by the built `accelcal`, rendered by headless
# Chromium at a desktop width (the top of the page: summary, orientations, error map).
# Usage: tools/report/screenshot.sh [BUILD_DIR]   (default: build)
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$here/build}
accelcal="$build/tools/accelcal/accelcal"
out="$here/docs/report-example.png"
[[ -x "$accelcal" ]] || { echo "screenshot: build accelcal first ($accelcal)" >&2; exit 1; }
command -v chromium >/dev/null || { echo "screenshot: needs chromium (tools/install-deps.sh)" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$accelcal" simulate --seed 42 --poses 14 --hand-held --jolts 0.1 >"$work/session.csv"
"$accelcal" solve -q "$work/session.csv" -o "$work/cal.json" || true  # rejected still reports
"$accelcal" report "$work/cal.json" --recording "$work/session.csv" -o "$work/report.html"
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run \
  --user-data-dir="$work/profile" --window-size=1100,2350 --screenshot="$out" \
  "file://$work/report.html" 2>/dev/null
echo "screenshot: wrote $out"
