#!/bin/bash
# The simulated hardware of the boot test (accelcal-test-sim.service, before accelcald at
# every boot): i2c-stub at 0x68 for the feeder to play the MPU6050 on, and a gpio-sim chip whose
# lines 4, 17 and 27 are named GPIO4, GPIO17 and GPIO27 as on a Raspberry Pi, so the install
# guide's configuration finds them by name. Writes what the other units and the scenario need
# to /run/accelcal-test/env.
set -euo pipefail
share=/mnt/accelcal-boot
out=/run/accelcal-test
mkdir -p "$out"
modprobe i2c-dev
# The q35 SMBus first (udev's coldplug loads it too, at a time of its own): so the stub is the
# next bus at every boot, the number boot 1 wrote into the configuration (a boot 2 where the stub
# came first got i2c-0, and the daemon, configured for i2c-1, found no chip there).
modprobe i2c_i801 2>/dev/null || true
modprobe i2c-stub chip_addr=0x68
bus=""
for a in /sys/bus/i2c/devices/i2c-*; do
  [[ $(cat "$a/name") == "SMBus stub driver" ]] && bus=/dev/$(basename "$a")
done
[[ -n $bus ]] || { echo "sim-setup: no i2c-stub adapter" >&2; exit 1; }
n=0
until [[ -c $bus ]]; do
  n=$((n + 1)); ((n < 100)) || { echo "sim-setup: $bus did not appear" >&2; exit 1; }
  sleep 0.1
done

modprobe configfs
mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config
[[ -d /sys/kernel/config/gpio-sim ]] || insmod "$share/bin/gpio-sim.ko"
cfg=/sys/kernel/config/gpio-sim/accelcal
mkdir "$cfg" "$cfg/bank0"
echo 28 > "$cfg/bank0/num_lines"
for line in 4 17 27; do
  mkdir "$cfg/bank0/line$line"
  echo "GPIO$line" > "$cfg/bank0/line$line/name"
done
echo 1 > "$cfg/live"
chip=$(cat "$cfg/bank0/chip_name")
sysfs=/sys/devices/platform/$(cat "$cfg/dev_name")/$chip
n=0
until [[ -c /dev/$chip ]]; do
  n=$((n + 1)); ((n < 100)) || { echo "sim-setup: /dev/$chip did not appear" >&2; exit 1; }
  sleep 0.1
done
# The button is to ground with the pull-up on: released is high.
echo pull-up > "$sysfs/sim_gpio17/pull"
echo pull-down > "$sysfs/sim_gpio4/pull"
printf 'BUS=%s\nCHIP=%s\nGPIO_SYSFS=%s\n' "$bus" "$chip" "$sysfs" > "$out/env"
echo "sim-setup: i2c-stub on $bus, gpio-sim $chip ($sysfs), lines GPIO4 GPIO17 GPIO27"
