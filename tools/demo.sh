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
# Usage: tools/demo.sh [--seed N] [--time-scale X] [--build-dir DIR] [--report FILE] [--tilt DEG]
# (--report: where the guided session's report goes, default ./accelcal-demo-report.html)
#   --time-scale X  simulated seconds per real second (default 4; 1 = real time)
#   --tilt DEG      instead: a carrier that tilts at most DEG degrees (a vehicle): the guided
#                   session on it, both predicted errors, and where it ends
# Exits non-zero when a step fails (build, daemon, or no acceptable calibration).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build="$here/build"
seed=$(( $(date +%s) % 100000 ))
report="$PWD/accelcal-demo-report.html"
time_scale=4
tilt=""
while (($#)); do
  case "$1" in
    --seed) seed=$2; shift 2 ;;
    --time-scale) time_scale=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --report) report=$2; shift 2 ;;
    --tilt) tilt=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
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
# directory (default one of its own), $8 = more [calibration] lines.
start_daemon() {
  local name=$1 operator=$2 orientations=$3 gate_mg=$4
  local truth=${5:-$work/truth.json} sim_extra=${6:-} state=${7:-$work/$1/state}
  local calibration_extra=${8:-}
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
$calibration_extra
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

# --tilt: the guided session on a carrier that tilts at most $tilt degrees from lying level
# ([sim] max_tilt_deg: a pose beyond it is held at the nearest reachable one) and a daemon told
# so ([calibration] reachable_tilt_deg): it proposes only reachable poses, states the predicted
# error over them and over all directions, and ends when more reachable poses would not help.
if [[ -n "$tilt" ]]; then
  echo
  echo "== accelcald on a simulated MPU6050 in a carrier that tilts at most $tilt deg (seed $seed)"
  start_daemon tilt guided 24 10 "$work/truth.json" "max_tilt_deg = $tilt" "" \
    "reachable_tilt_deg = $tilt"
  sock="$work/tilt/accelcald.sock"
  echo "== The session (each running solution: predicted error over the reachable directions"
  echo "   and over all; the session ends by itself)"
  # A small client of the socket protocol (docs/protocol.md): CAL_PROGRESS and CAL_RESULT.
  python3 - "$sock" <<'PY'
import json, socket, sys
s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
s.connect(sys.argv[1])
s.sendall(b'?WATCH={"enable":true};\n?CALIBRATE;\n')
buf = b""
poses = 0
while True:
    chunk = s.recv(65536)
    if not chunk:
        sys.exit("demo: the daemon closed the connection")
    buf += chunk
    *lines, buf = buf.split(b"\n")
    for line in lines:
        m = json.loads(line)
        c, e = m.get("class"), m.get("event")
        if c == "CAL_PROGRESS" and e == "started" and m.get("message"):
            print(f"  started: {m['message']}")
        elif c == "CAL_PROGRESS" and e in ("orientation", "revisit"):
            poses += 1
            print(f"  pose {poses}: {m.get('message', '')}")
        elif c == "CAL_PROGRESS" and e == "solution":
            print(f"    solution: predicted {m['reachable_predicted_error_mg']:.2f} mg over the "
                  f"directions within {m['reachable_tilt_deg']:g} deg, "
                  f"{m['predicted_error_mg']:.1f} mg over all; next: {m.get('next_hint', '-')}")
        elif c == "CAL_PROGRESS" and e == "solving":
            print(f"  session ended after {poses} poses: {m.get('message', '')}")
        elif c == "CAL_RESULT":
            print(f"calibration {'ACCEPTED' if m['accepted'] else 'NOT accepted'}: {m['reason']}")
            cal = m.get("calibration") or {}
            print("  left to the priors (small tilts cannot see them):",
                  " ".join(cal.get("parameters", {}).get("prior_dominated", [])) or "none")
            sys.exit(0 if m["accepted"] else 3)
PY
  echo
  echo "== The stored calibration against the simulator's truth: over all directions the error"
  echo "   is the priors' (the carrier never points there); lying level the reading is right"
  "$accelctl" --socket "$sock" show --truth "$work/truth.json" | grep -E "^(reachable:|vs truth)" |
    sed "s/^/  /"
  echo "== What the carrier needs, its tilt reading: the stored calibration's error when it"
  echo "   lies level (the offsets along the tilt plane), against the simulator's truth"
  python3 - "$work/truth.json" "$work/tilt/state/calibration.json" <<'PY'
import json, sys
truth, cal = (json.load(open(f)) for f in sys.argv[1:3])
def solve3(m, v):  # m x = v by Cramer's rule (3 x 3)
    det = lambda a: (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                     - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                     + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    d = det(m)
    return [det([[v[r] if c == k else m[r][c] for c in range(3)] for r in range(3)]) / d
            for k in range(3)]
g = truth["gravity_mps2"]
# What the true sensor reads lying level (specific force g up), corrected by the stored
# calibration at its reference temperature: a = M (p - b).
p = [x + b for x, b in zip(solve3(truth["matrix"], [0.0, 0.0, g]), truth["bias"])]
m, b = cal["matrix"], cal["bias"]
a = [sum(m[r][c] * (p[c] - b[c]) for c in range(3)) for r in range(3)]
print(f"  lying level: x {a[0] / g * 1000:+.2f} mg, y {a[1] / g * 1000:+.2f} mg "
      f"(uncorrected {p[0] * 1000:+.1f}, {p[1] * 1000:+.1f} mg)")
PY
  echo "   and what the calibration itself predicts for it (accelctl show):"
  "$accelctl" --socket "$sock" show | grep '^at rest:' | sed 's/^/  /'
  stop_daemon
  exit 0
fi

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
