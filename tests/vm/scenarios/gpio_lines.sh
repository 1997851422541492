#!/bin/sh
# The GPIO library's real libgpiod path on gpio-sim (run by both libgpiod builds): presses
# with contact bounce through the kernel's or the software debounce, short and long presses,
# the status LED line, data-ready edges with kernel timestamps, and the operator's error
# messages for a busy line, a missing line and a missing chip.
set -eu
. "$ACCELCAL_VM_LIB"
probe=$ACCELCAL_BUILD_DIR/daemon/gpio/accelcal-gpio-probe
[ -x "$probe" ] || vm_fail "$probe not built"
vm_gpio_sim 8
button=3 led=5 drdy=6
vm_button_release $button
echo pull-down > "$VM_GPIO_SYSFS/sim_gpio$drdy/pull"

write_config() {  # debounce mode
  cat > /tmp/gpio.toml <<CFG
[gpio]
chip = "$(basename "$VM_GPIOCHIP")"
[gpio.button]
line = $button
debounce = "$1"
debounce_ms = 30
long_press_ms = 4000
[gpio.led]
line = $led
[gpio.data_ready]
line = $drdy
edge = "rising"
CFG
}

# A press whose contact bounces a few times (each write is a real edge on the line).
bouncy_press() {  # line hold_seconds
  for i in 1 2 3; do vm_button_hold "$1"; vm_button_release "$1"; done
  vm_button_hold "$1"
  sleep "$2"
  vm_button_release "$1"; vm_button_hold "$1"; vm_button_release "$1"
}

wait_for() {  # file pattern seconds
  n=0
  until grep -q "$2" "$1" 2>/dev/null; do
    n=$((n + 1)); [ $n -le $(($3 * 10)) ] || { cat "$1" >&2; vm_fail "no '$2' in $1 after $3 s"; }
    sleep 0.1
  done
}

run_presses() {  # debounce-mode expected-debounce-kind
  write_config "$1"
  out=/tmp/probe-$1.out
  "$probe" --config /tmp/gpio.toml --count 3 --timeout 60 --led-pattern streaming-calibrated \
    > "$out" 2>&1 &
  pid=$!
  wait_for "$out" "^button:" 20
  grep -q "$2 debounce 30 ms" "$out" || vm_fail "expected $2 debounce 30 ms: $(grep button: "$out")"
  # The LED line is an output driven by the probe: steady on for streaming-calibrated.
  [ "$(cat "$VM_GPIO_SYSFS/sim_gpio$led/value")" = 1 ] || vm_fail "LED line $led is not lit"
  # Under TCG on a loaded machine a 0.1 s sleep can take far longer: the long-press time is
  # generous so the short presses stay short.
  bouncy_press $button 0.1
  wait_for "$out" "^press short" 10
  bouncy_press $button 5
  wait_for "$out" "^press long" 10
  bouncy_press $button 0.1
  wait "$pid" || { cat "$out" >&2; vm_fail "probe ($1 debounce) failed"; }
  cat "$out"
  [ "$(grep -c '^press' "$out")" = 3 ] || vm_fail "bounces leaked through the $1 debounce"
  grep '^press' "$out" | sed -n 1p | grep -q "^press short .*-> act start calibration" || vm_fail "1st press"
  grep '^press' "$out" | sed -n 2p | grep -q "^press long .*-> act cancel calibration" || vm_fail "2nd press"
  grep '^press' "$out" | sed -n 3p | grep -q "^press short .*-> act start calibration" || vm_fail "3rd press"
  # Off at exit.
  [ "$(cat "$VM_GPIO_SYSFS/sim_gpio$led/value")" = 0 ] || vm_fail "LED line $led still lit after exit"
}

generation=$("$probe" --list | head -1)
echo "gpio_lines: $generation"
case $generation in
  "libgpiod 2."*) run_presses auto kernel; run_presses software software ;;
  *) run_presses auto software ;;
esac

# Data-ready: rising edges with kernel timestamps, increasing.
out=/tmp/drdy.out
"$probe" --config /tmp/gpio.toml --data-ready --count 4 --timeout 30 > "$out" 2>&1 &
pid=$!
wait_for "$out" "^data-ready:" 20
# gpio-sim drops an edge that arrives while the previous one is still being handled (its
# simulated interrupt is masked meanwhile, unlike a real controller's latch): space them out.
for i in 1 2 3 4; do
  echo pull-up > "$VM_GPIO_SYSFS/sim_gpio$drdy/pull"; sleep 0.2
  echo pull-down > "$VM_GPIO_SYSFS/sim_gpio$drdy/pull"; sleep 0.2
done
wait "$pid" || { cat "$out" >&2; vm_fail "data-ready probe failed"; }
cat "$out"
awk '/^edge/ { split($3, a, "="); if (a[2] <= last) bad = 1; last = a[2]; n++ }
     END { exit (n == 4 && !bad) ? 0 : 1 }' "$out" || vm_fail "data-ready timestamps missing or not increasing"

# Errors the operator sees. Busy: another consumer holds the button line.
gpiomon --num-events=1000 "$VM_GPIOCHIP" $button > /dev/null 2>&1 &
holder=$!
sleep 1
if "$probe" --config /tmp/gpio.toml --count 1 --timeout 5 > /tmp/busy.out 2>&1; then
  vm_fail "the probe opened a busy line"
fi
kill $holder; wait $holder 2>/dev/null || true
cat /tmp/busy.out
grep -q "line $button is busy: held by 'gpiomon'" /tmp/busy.out || vm_fail "busy message does not name gpiomon"

sed -i "s/^line = $button\$/line = 42/" /tmp/gpio.toml
"$probe" --config /tmp/gpio.toml --count 1 --timeout 5 > /tmp/missing.out 2>&1 && vm_fail "line 42 opened"
cat /tmp/missing.out
grep -q "line 42 does not exist: $VM_GPIOCHIP has lines 0..7" /tmp/missing.out || vm_fail "missing-line message"

sed -i 's/^chip = .*/chip = "no-such-chip"/' /tmp/gpio.toml
"$probe" --config /tmp/gpio.toml --count 1 --timeout 5 > /tmp/nochip.out 2>&1 && vm_fail "bad chip opened"
cat /tmp/nochip.out
grep -q "no GPIO chip 'no-such-chip': chips that exist: $VM_GPIOCHIP \[gpio-sim" /tmp/nochip.out \
  || vm_fail "missing-chip message does not list the chips"
echo "gpio_lines: PASS ($generation)"
