#!/bin/sh
# accelcald on the real kernel's /dev/i2c-0 (i2c-stub played by the feeder) and /dev/gpiochip0
# (gpio-sim), in the order of issue 6:
#   1. the daemon probes the chip and streams to a socket client;
#   2. a button press starts a calibration, the feeder turns the sensor, CAL_RESULT is accepted
#      and the result's error against the feeder's truth is within the predicted error;
#   3. the sensor vanishes mid-stream (see docs/testing-vm.md: rmmod is refused while the bus
#      is open, so the feeder blanks the chip): reported lost, clients stay served, and it
#      resumes, reconfigured, when the chip is back at its power-on defaults;
#   4. a long press cancels a new session and the stored calibration is unchanged.
# Run by both libgpiod builds (label gpio).
set -eu
. "$ACCELCAL_VM_LIB"
bin=$ACCELCAL_BUILD_DIR
daemon=$bin/daemon/accelcald
ctl=$bin/tools/accelctl/accelctl
feeder=$bin/tests/vm/feeder/accelcal_vm_feeder
check=$ACCELCAL_SOURCE_DIR/tests/vm/check_calibration.py
for f in "$daemon" "$ctl" "$feeder"; do [ -x "$f" ] || vm_fail "$f not built"; done
sock=/tmp/accelcald.sock
# Logs go to the results share: readable from the host while the test runs, kept after it.
logs=$ACCELCAL_VM_RESULTS
button=3 led=5

step() { echo "=== $*"; }
wait_for() {  # seconds description command...
  secs=$1 what=$2; shift 2
  n=0
  until "$@" > /dev/null 2>&1; do
    n=$((n + 1)); [ $n -le $((secs * 5)) ] || { tail -30 "$logs/daemon.log" >&2; vm_fail "timed out ($secs s) waiting for $what"; }
    sleep 0.2
  done
}
status_field() {  # key -> value from ?STATUS;
  "$ctl" --socket $sock --timeout 5 status --json 2>/dev/null | python3 -c "import json,sys
for line in sys.stdin:
    o = json.loads(line)
    if o.get('class') == 'STATUS': print(o.get('$1')); break"
}
state_is() { [ "$(status_field state)" = "$1" ]; }
sensor_is() { [ "$(status_field sensor)" = "$1" ]; }
stored_calibration() {  # the stored calibration's matrix and bias, or "none"
  "$ctl" --socket $sock --timeout 5 show --json 2>/dev/null | python3 -c "import json,sys
t = sys.stdin.read().strip()
c = json.loads(t) if t else {}
c = c.get('calibration', c) if isinstance(c, dict) else {}
print(json.dumps([c.get('matrix'), c.get('bias')]) if c.get('matrix') else 'none')"
}

vm_i2c_stub
vm_gpio_sim 8
vm_button_release $button

"$feeder" --bus /dev/i2c-0 --seed 11 --poses 10 --hold 3 --turn 1.5 --truth "$logs/truth.json" \
  > "$logs/feeder.log" 2>&1 &
feeder_pid=$!
mkdir -p /tmp/state
cat > /tmp/accelcald.toml <<CFG
[sensor]
kind = "mpu6050"
bus = "/dev/i2c-0"
fifo = false          # i2c-stub has no FIFO
rate_hz = 50
[calibration]
state_directory = "/tmp/state"
start_when_uncalibrated = false
target_error_mg = 0
max_orientations = 24
timeout_s = 400
[socket]
path = "$sock"
[gpio]
chip = "$(basename "$VM_GPIOCHIP")"
[gpio.button]
line = $button
long_press_ms = 4000   # generous: guest sleeps stretch under TCG
[gpio.led]
line = $led
CFG
"$daemon" --config /tmp/accelcald.toml > "$logs/daemon.log" 2>&1 &
daemon_pid=$!
trap 'kill $daemon_pid $feeder_pid 2>/dev/null || true' EXIT

step "1. the daemon probes /dev/i2c-0 and streams to a socket client"
wait_for 60 "the daemon's socket" test -S $sock
wait_for 60 "sensor ok" sensor_is ok
"$ctl" --socket $sock watch --json --count 20 > "$logs/watch1.json"
python3 - "$logs/watch1.json" <<'PY' || vm_fail "samples from the daemon are not a 1 g sensor at rest"
import json, math, sys
s = [json.loads(l) for l in open(sys.argv[1]) if '"SAMPLE"' in l]
m = sum(math.hypot(*o["acc"]) for o in s) / len(s)
print(f"{len(s)} samples, mean |acc| = {m:.3f} m/s^2, calibrated = {s[-1]['calibrated']}")
sys.exit(0 if len(s) == 20 and 9.3 < m < 10.3 else 1)
PY
grep -q "gpio" "$logs/daemon.log" && grep -i "gpio\|button" "$logs/daemon.log" | head -5
echo "STEP 1 PASS"

step "2. a button press starts a calibration; CAL_RESULT accepted, error within predicted"
[ "$(stored_calibration)" = none ] || vm_fail "a calibration is stored before the first session"
echo "short press (start)"
vm_press $button 0.1
wait_for 30 "state calibrating after the press" state_is calibrating
"$ctl" --socket $sock --timeout 600 calibrate --attach --json > "$logs/result.json" 2>"$logs/calibrate.err" &
calibrate_pid=$!
echo "session running; the feeder's operator starts turning"
kill -USR1 $feeder_pid
wait_for 200 "the feeder's operator to hold every pose" grep -q "held all" "$logs/feeder.log"
# Finish with a second short press unless the session has already ended by itself.
if state_is calibrating; then echo "short press (finish)"; vm_press $button 0.1; fi
echo "waiting for CAL_RESULT"
wait $calibrate_pid || { cat "$logs/calibrate.err" >&2; vm_fail "accelctl calibrate failed"; }
python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print('CAL_RESULT accepted =', r['accepted'], r.get('reason','')); sys.exit(0 if r['accepted'] else 1)" "$logs/result.json" \
  || vm_fail "CAL_RESULT not accepted"
python3 "$check" "$logs/result.json" "$logs/truth.json" || vm_fail "corrected error not within the predicted error"
wait_for 30 "streaming after the session" state_is streaming
echo "STEP 2 PASS"

step "3. the sensor vanishes mid-stream, is reported lost, and comes back reconfigured"
if rmmod i2c-stub 2>"$logs/rmmod.err"; then vm_fail "rmmod i2c-stub succeeded with the bus open"; fi
echo "rmmod while the daemon holds /dev/i2c-0: $(cat "$logs/rmmod.err")"
resets_before=$(status_field sensor_resets)
kill -USR2 $feeder_pid
wait_for 60 "sensor reported lost" sensor_is lost
"$ctl" --socket $sock --timeout 5 status > /dev/null || vm_fail "the daemon stopped serving clients while the sensor is lost"
kill -USR2 $feeder_pid
wait_for 60 "sensor ok again" sensor_is ok
resets_after=$(status_field sensor_resets)
[ "$resets_after" -gt "$resets_before" ] || vm_fail "sensor_resets $resets_before -> $resets_after: not reconfigured"
"$ctl" --socket $sock watch --json --count 10 > "$logs/watch3.json"
[ "$(grep -c '"SAMPLE"' "$logs/watch3.json")" = 10 ] || vm_fail "samples did not resume"
echo "sensor_resets $resets_before -> $resets_after; streaming again"
echo "STEP 3 PASS"

step "4. a long press cancels; the stored calibration is unchanged"
before=$(stored_calibration)
[ "$before" != none ] || vm_fail "no stored calibration to keep"
vm_press $button 0.1
wait_for 30 "state calibrating" state_is calibrating
vm_press $button 5
wait_for 30 "streaming after the long press" state_is streaming
after=$(stored_calibration)
[ "$before" = "$after" ] || vm_fail "the stored calibration changed after a cancel"
grep -i "cancel" "$logs/daemon.log" | tail -2 || true
echo "STEP 4 PASS"

kill -TERM $daemon_pid
wait $daemon_pid || vm_fail "accelcald did not exit cleanly on SIGTERM"
[ "$(cat "$VM_GPIO_SYSFS/sim_gpio$led/value")" = 0 ] || vm_fail "status LED still lit after the daemon exited"
echo "daemon_i2c: PASS (all 4 steps, $("$bin/daemon/gpio/accelcal-gpio-probe" --list | head -1))"
