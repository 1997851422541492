#!/bin/sh
# The MPU6050 driver (lib/sensor) through the real kernel's i2c-dev on i2c-stub, with the
# feeder playing the chip: `accelcal probe` identifies it, `accelcal read` streams samples in
# register mode whose magnitude is 1 g (the feeder's sensor lies still, with its true error).
set -eu
. "$ACCELCAL_VM_LIB"
feeder=$ACCELCAL_BUILD_DIR/tests/vm/feeder/accelcal_vm_feeder
accelcal=$ACCELCAL_BUILD_DIR/tools/accelcal/accelcal
[ -x "$feeder" ] || vm_fail "$feeder not built"
[ -x "$accelcal" ] || vm_fail "$accelcal not built"
vm_i2c_stub
"$feeder" --bus /dev/i2c-0 --seed 3 --truth /tmp/truth.json > /tmp/feeder.log 2>&1 &
feeder_pid=$!
trap 'kill $feeder_pid 2>/dev/null || true' EXIT
n=0
until grep -q "playing an MPU6050" /tmp/feeder.log; do
  n=$((n + 1)); [ $n -lt 100 ] || { cat /tmp/feeder.log; vm_fail "feeder did not start"; }
  sleep 0.1
done
"$accelcal" probe --bus /dev/i2c-0 | tee /tmp/probe.out
grep -qi "mpu.\?6050" /tmp/probe.out || vm_fail "accelcal probe did not identify the MPU6050"

# While the feeder and the driver hold /dev/i2c-0, i2c-dev pins i2c-stub: rmmod must refuse.
if rmmod i2c-stub 2>/tmp/rmmod.err; then vm_fail "rmmod i2c-stub succeeded with the bus open"; fi
echo "as expected, with /dev/i2c-0 open: $(cat /tmp/rmmod.err)"

"$accelcal" read --bus /dev/i2c-0 --no-fifo --rate 100 --count 300 --csv /tmp/read.csv
cat /tmp/feeder.log
head -3 /tmp/read.csv
awk -F, '$1 ~ /^[0-9.]+$/ { n++; m = sqrt($2*$2 + $3*$3 + $4*$4); s += m }
         END { if (n < 300) { print "only " n " samples"; exit 1 }
               printf "samples %d, mean |a| = %.4f g\n", n, s / n
               exit (s / n > 0.95 && s / n < 1.05) ? 0 : 1 }' /tmp/read.csv \
  || vm_fail "samples read through i2c-stub are not a 1 g sensor at rest"
echo "sensor_stub: PASS"
