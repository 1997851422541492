#!/bin/bash
# Started by the image's accelcal-boottest.service once multi-user.target is reached: runs this
# boot's part of the scenario (the host writes its number to the share's `phase`), leaves its
# log, status, timings and the boot's journal on the share; the unit then powers off.
share=/mnt/accelcal-boot
res=$share/results
n=$(cat "$share/phase")
unit_us() { systemctl show -p "$2" --value "$1"; }
manager_us() { systemctl show -p "$1" --value; }
secs() { awk -v t="$1" 'BEGIN { printf "%.1f", t / 1e6 }'; }
# Boot timings, in s since the kernel started (systemd's monotonic time stamps).
{
  echo "boot $n: runner started at $(cut -d' ' -f1 /proc/uptime) s of uptime"
  echo "boot $n: systemd started at $(secs "$(manager_us UserspaceTimestampMonotonic)") s, multi-user.target reached at $(secs "$(unit_us multi-user.target ActiveEnterTimestampMonotonic)") s"
} >> "$res/timings"
started=$(cut -d' ' -f1 /proc/uptime)
status=0
bash "$share/guest/scenario.sh" "$n" > >(tee "$res/phase$n.log") 2>&1 || status=$?
echo "boot $n: scenario took $(awk -v a="$started" -v b="$(cut -d' ' -f1 /proc/uptime)" 'BEGIN { printf "%.1f", b - a }') s (status $status)" >> "$res/timings"
journalctl -b --no-pager -o short-monotonic > "$res/journal-boot$n.txt" 2>&1
echo "$status" > "$res/phase$n.status"
sync
exit "$status"
