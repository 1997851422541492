#!/bin/bash
# The daemon CPU with and without the gyro (docs/performance.md#daemon): accelcald at 1 kHz on
# the simulated chip, one `accelctl watch --raw` client, 3 s to settle, then 10 s of
# /proc/PID/stat user + system time per wall second.
#   tools/daemon_gyro_cpu.sh true|false [BUILD_DIR]
set -e
B=$(cd "${2:-build}" && pwd)
D=$(mktemp -d)
cat > $D/c.toml <<EOT
[sensor]
kind = "sim"
rate_hz = 1000
poll_hz = 1000
gyro = $1
[sim]
seed = 7
[calibration]
state_directory = "$D/state"
start_when_uncalibrated = false
[socket]
path = "$D/s.sock"
[logging]
level = "warn"
EOT
$B/daemon/accelcald --config $D/c.toml > $D/log 2>&1 &
P=$!
sleep 1
$B/tools/accelctl/accelctl --socket $D/s.sock watch --raw > /dev/null 2>&1 &
W=$!
sleep 3
a=$(awk '{print $14+$15}' /proc/$P/stat); t0=$(date +%s.%N)
sleep 10
b=$(awk '{print $14+$15}' /proc/$P/stat); t1=$(date +%s.%N)
kill $W; kill $P; wait $P 2>/dev/null || true
echo "gyro=$1 cpu=$(echo "($b-$a)/$(getconf CLK_TCK)/($t1-$t0)*100" | bc -l | cut -c1-5)% load=$(cut -d' ' -f1 /proc/loadavg)"
rm -rf $D
