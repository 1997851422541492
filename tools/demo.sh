#!/usr/bin/env bash
# The README's main command: installs the packages, builds accelcal, starts accelcald on the
# register-level simulated MPU6050 (true errors drawn at random within the datasheet
# tolerances and unknown to the daemon), runs `accelctl calibrate` while the simulated operator
# follows the daemon's next-orientation guidance (closed loop), then shows corrected samples
# and the achieved error against the simulator's truth. For contrast, a second session where
# the operator only turns the sensor through the six faces. Last, temperature: a chip with
# datasheet drift calibrated at 20 C, used at 45 C (achieved against predicted error, the
# in-service health verdict), then a second session at 45 C whose kept holds give the
# temperature model.
# Usage: tools/demo.sh [--seed N] [--time-scale X] [--build-dir DIR] [--report FILE]
# (--report: where the guided session's report goes, default ./accelcal-demo-report.html)
#   --time-scale X  simulated seconds per real second (default 4; 1 = real time)
# Exits non-zero when a step fails (build, daemon, or no acceptable calibration).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
seed=$(( $(date +%s) % 100000 ))
report="$PWD/accelcal-demo-report.html"
time_scale=4
while (($#)); do
  case "$1" in
    --seed) seed=$2; shift 2 ;;
    --time-scale) time_scale=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --report) report=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0"; exit 0 ;;
    *) echo "demo: unknown argument $1" >&2; exit 2 ;;
  esac
done

"$here/tools/install-deps.sh"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)" --target accelcal accelcald accelctl
accelcal="$build/tools/accelcal/accelcal"
accelcald="$build/daemon/accelcald"
accelctl="$build/tools/accelctl/accelctl"

work=$(mktemp -d)
daemon_pid=""
stop_daemon() {
  if [[ -n "$daemon_pid" ]] && kill -0 "$daemon_pid" 2>/dev/null; then
    kill "$daemon_pid"
    wait "$daemon_pid" 2>/dev/null || true
  fi
  daemon_pid=""
}
trap 'stop_daemon; rm -rf "$work"' EXIT

# The simulated sensor's true error (the daemon only gets it through the simulated chip).
"$accelcal" simulate --seed "$seed" --poses 1 --truth-out "$work/truth.json" -o /dev/null 2>/dev/null

# Starts accelcald on the simulated chip with the given operator; $1 = name, $2 = operator,
# $3 = orientations after which the session ends, $4 = the gate's max predicted error (mg),
# optional $5 = the truth file (default truth.json), $6 = more [sim] lines, $7 = the state
# directory (default one of its own).
start_daemon() {
  local name=$1 operator=$2 orientations=$3 gate_mg=$4
  local truth=${5:-$work/truth.json} sim_extra=${6:-} state=${7:-$work/$1/state}
  mkdir -p "$work/$name"
  cat > "$work/$name/accelcald.toml" <<TOML
[sensor]
kind = "sim"
rate_hz = 200
[sim]
truth = "$truth"
seed = $seed
operator = "$operator"
poses = $((orientations + 3))   # slack: a pose that repeats an earlier one adds no orientation
hold_s = 4.0
turn_s = 1.5
time_scale = $time_scale
$sim_extra
[calibration]
state_directory = "$state"
start_when_uncalibrated = false
max_orientations = $orientations
target_error_mg = 0.5
max_predicted_error_mg = $gate_mg
[socket]
path = "$work/$name/accelcald.sock"
[logging]
level = "warn"
TOML
  "$accelcald" --config "$work/$name/accelcald.toml" 2>"$work/$name/accelcald.log" &
  daemon_pid=$!
  for _ in $(seq 100); do
    [[ -S "$work/$name/accelcald.sock" ]] && return 0
    sleep 0.1
  done
  echo "demo: accelcald did not start:" >&2
  cat "$work/$name/accelcald.log" >&2
  exit 1
}

echo
echo "== accelcald on a simulated MPU6050 (seed $seed, 200 Hz, 3.5 mg noise, time x$time_scale)"
start_daemon guided guided 9 10
sock="$work/guided/accelcald.sock"
"$accelctl" --socket "$sock" status
echo
echo "== accelctl calibrate: the simulated operator holds each pose 4 s and turns where told"
"$accelctl" --socket "$sock" calibrate --max-wait 600
echo
sleep 1  # let the operator finish its last movement (the lift after its last hold)
echo "== Corrected samples, sensor lying still (accelctl watch --count 5)"
"$accelctl" --socket "$sock" watch --count 5
echo
echo "== The stored calibration against the simulator's truth"
"$accelctl" --socket "$sock" show --truth "$work/truth.json" | tail -2
echo
echo "== The session's report (accelctl report): open it in a browser, or print it"
"$accelctl" --socket "$sock" report -o "$report"
stop_daemon

echo
echo "== For contrast: the six faces alone (cross-axis terms stay at their prior; the quality"
echo "   gate is relaxed to 100 mg for this run so the result is stored and can be compared)"
start_daemon faces faces 6 100
sock="$work/faces/accelcald.sock"
"$accelctl" --socket "$sock" calibrate --json --max-wait 600 >"$work/faces/result.json" || true
if grep -q '"accepted":true' "$work/faces/result.json"; then
  "$accelctl" --socket "$sock" show --truth "$work/truth.json" | tail -1
else
  echo "   six-face result not accepted: $(head -c 300 "$work/faces/result.json")"
fi
stop_daemon

echo
echo "== Temperature: the same kind of chip, now with offset and scale drift drawn within the"
echo "   datasheet (up to 0.5 mg/C on X and Y, 0.86 mg/C on Z), calibrated at 20 C in a cold room"
"$accelcal" simulate --seed "$seed" --poses 1 --tempco datasheet --truth-out "$work/truth-t.json" \
  -o /dev/null 2>/dev/null
at_temp() { printf 'temperature_profile = "constant"\ntemp_start_c = %s\n' "$1"; }
start_daemon cold guided 9 10 "$work/truth-t.json" "$(at_temp 20)" "$work/warm-box/state"
sock="$work/cold/accelcald.sock"
"$accelctl" --socket "$sock" calibrate --max-wait 600 | grep -E "^calibration (ACCEPTED|REJECTED)|^temperature"
for t in 20 45; do
  "$accelctl" --socket "$sock" show --truth "$work/truth-t.json" --temp "$t" | tail -1
done
stop_daemon
echo
echo "== The box warms to 45 C and the sensor lies still: the in-service health check"
start_daemon warm guided 12 10 "$work/truth-t.json" "$(at_temp 45)" "$work/warm-box/state"
sock="$work/warm/accelcald.sock"
health_status=0
"$accelctl" --socket "$sock" health --wait 120 || health_status=$?
echo "   (accelctl health exit status $health_status: 0 ok, 4 degraded, 5 recalibrate)"
# In-service refinement ([health] refine, docs/detector.md#in-service-refinement): the still
# window at 45 C is a temperature the kept holds lack; the daemon re-solves in the background.
for _ in $(seq 50); do
  grep -q "refined in service" "$work/warm/accelcald.log" && break
  sleep 0.2
done
if grep -q "refined in service" "$work/warm/accelcald.log"; then
  echo "   in-service refinement from that still window:"
  grep -h -o "calibration refined in service: [^;]*" "$work/warm/accelcald.log" | head -1 | sed 's/^/   /'
  "$accelctl" --socket "$sock" show --truth "$work/truth-t.json" --temp 45 | tail -1
else
  echo "   (no in-service refinement: the still window did not predict clearly less)"
fi
echo
echo "== A second session at 45 C: the holds kept from 20 C and the new ones give the"
echo "   temperature model, so the calibration holds at both temperatures and between"
"$accelctl" --socket "$sock" calibrate --max-wait 600 | grep -E "^calibration (ACCEPTED|REJECTED)|^temperature"
for t in 20 32 45; do
  "$accelctl" --socket "$sock" show --truth "$work/truth-t.json" --temp "$t" | tail -1
done
"$accelctl" --socket "$sock" health --wait 120 || true
stop_daemon
