#!/usr/bin/env bash
# accelcal-mqtt's cost: accelcald on its simulated sensor at 1 kHz, a real mosquitto on
# 127.0.0.1 and a free port, the bridge at 10 batches of 100 samples per second, and a real
# subscriber (mosquitto_sub) receiving them. Measures the bridge's CPU (utime + stime from
# /proc/PID/stat over the run, as % of one core) and its RSS (VmRSS at the end, VmHWM peak).
# Usage: bench/mqtt/bench-bridge.sh BUILD_DIR [SECONDS] [MODE]   (MODE: batch, mean; gpsd adds a
#        gpspipe client of the gpsd listener)
set -euo pipefail
build=$(cd "$1" && pwd)
seconds=${2:-60}
mode=${3:-batch}
daemon="$build/daemon/accelcald"
bridge="$build/tools/mqtt/accelcal-mqtt"
for p in "$daemon" "$bridge" /usr/sbin/mosquitto /usr/bin/mosquitto_sub; do
  [[ -x "$p" ]] || { echo "missing $p (build accelcald and accelcal-mqtt; install mosquitto)"; exit 1; }
done
dir=$(mktemp -d /tmp/accelcal-bench-mqtt-XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT

port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
gpsd_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
cat >"$dir/mosquitto.conf" <<CONF
user root
listener $port 127.0.0.1
allow_anonymous true
persistence false
log_dest none
CONF
cat >"$dir/accelcald.toml" <<CONF
[sensor]
kind = "sim"
rate_hz = 1000
[sim]
operator = "still"
[calibration]
state_directory = "$dir/state"
start_when_uncalibrated = false
[socket]
path = "$dir/accelcald.sock"
[logging]
level = "warn"
CONF
bridge_mode=$mode
[[ "$mode" == gpsd ]] && bridge_mode=batch
cat >"$dir/bridge.toml" <<CONF
[daemon]
socket = "$dir/accelcald.sock"
[broker]
port = $port
[topics]
board_id = "bench"
[samples]
mode = "$bridge_mode"
rate_hz = 10
[gpsd]
enable = $([[ "$mode" == gpsd ]] && echo true || echo false)
port = $gpsd_port
[logging]
level = "warn"
CONF

/usr/sbin/mosquitto -c "$dir/mosquitto.conf" & pids+=($!)
"$daemon" --config "$dir/accelcald.toml" 2>"$dir/accelcald.log" & pids+=($!)
for _ in $(seq 100); do [[ -S "$dir/accelcald.sock" ]] && break; sleep 0.05; done
mosquitto_sub -p "$port" -h 127.0.0.1 -t 'accelcal/#' -q 1 >"$dir/received" & pids+=($!)
"$bridge" --config "$dir/bridge.toml" 2>"$dir/bridge.log" & bridge_pid=$!
pids+=($bridge_pid)
if [[ "$mode" == gpsd ]]; then
  sleep 1
  gpspipe -w "127.0.0.1:$gpsd_port" >/dev/null & pids+=($!)
fi
sleep 3  # connected, steady state

ticks=$(getconf CLK_TCK)
cpu() { awk '{ print $14 + $15 }' "/proc/$bridge_pid/stat"; }
start_cpu=$(cpu)
start_ns=$(date +%s%N)
sleep "$seconds"
end_cpu=$(cpu)
end_ns=$(date +%s%N)
rss=$(awk '/^VmRSS/ { print $2 }' "/proc/$bridge_pid/status")
hwm=$(awk '/^VmHWM/ { print $2 }' "/proc/$bridge_pid/status")
messages=$(wc -l <"$dir/received")
awk -v c=$((end_cpu - start_cpu)) -v t="$ticks" -v ns=$((end_ns - start_ns)) \
    -v rss="$rss" -v hwm="$hwm" -v n="$messages" -v s="$seconds" -v m="$mode" 'BEGIN {
  wall = ns / 1e9
  printf "mode %s, %d s: bridge CPU %.2f %% of a core, RSS %.1f MB (peak %.1f MB), %d messages received (%.1f/s incl. the warm-up)\n",
         m, s, 100 * c / t / wall, rss / 1024, hwm / 1024, n, n / (wall + 3)
}'
