#!/bin/sh
# ExecStartPost of accelcal-test-feeder.service: up once the chip the feeder plays answers
# WHO_AM_I (0x68) on the bus, so that accelcald, ordered after it, finds a sensor.
bus=${BUS#/dev/i2c-}
n=0
until [ "$(i2cget -y "$bus" 0x68 0x75 2>/dev/null)" = 0x68 ]; do
  n=$((n + 1))
  [ $n -lt 600 ] || { echo "feeder-ready: no MPU6050 answers on $BUS" >&2; exit 1; }
  sleep 0.2
done
echo "feeder-ready: WHO_AM_I 0x68 on $BUS"
