#!/bin/bash
# The boot test's scenario, run as root inside the guest (systemd is PID 1) by run-phase.sh:
#   boot 1: install the package as the install guide says, its step 4 configuration exactly as
#           written (extracted from docs/install-raspberry-pi.md), enable --now, READY with the
#           guide's status text, a calibration through the simulated chip and the gpio-sim
#           button, the guide's step 7 reading, `systemctl restart`, the watchdog (SIGSTOP);
#   boot 2: the calibration survived the reboot, upgrade to a rebuilt package (the edited
#           conffile is kept, the daemon restarted), remove (calibration kept), purge (gone).
# Each step checks systemd's view (`systemctl show` fields) and journal lines, not only exit
# codes. Usage: scenario.sh 1|2
set -euo pipefail
part=$1
share=/mnt/accelcal-boot
res=$share/results
# shellcheck disable=SC1091
. "$share/packages.env"
guide=$share/install-raspberry-pi.md
conf=/etc/accelcal/accelcald.toml
state=/var/lib/accelcald
unit=accelcald.service
export LANG=C.UTF-8 SYSTEMD_PAGER="" SYSTEMD_COLORS=0

step() { echo "=== boot $part: $*"; }
label="boot $part"
# shellcheck disable=SC1091
. "$share/guest/guest-lib.sh"
expect_prop() {  # UNIT PROPERTY VALUE
  local v
  v=$(prop "$1" "$2")
  [[ $v == "$3" ]] || fail "$1: $2=$v, expected $3"
  echo "  $1: $2=$v"
}
# The daemon up under systemd: active/running (Type=notify: after READY=1) with this status.
running_with() {
  [[ $(prop $unit ActiveState) == active && $(prop $unit SubState) == running &&
     $(prop $unit StatusText) == "$1" ]]
}
# Journal lines of accelcald since the last mark (systemd's own lines about the unit and the
# daemon's log both carry the unit).
# The mark is a time (microseconds), not a journal cursor: `--after-cursor` of `journalctl -n 1`
# missed the old daemon's 'signal SIGTERM' line, written 0.7 s after the mark, in every run
# (boot 1's restart step, 2026-12-21), while `-b -u` listed it.
since=""
mark() { since="@$(date +%s.%N | cut -c1-17)"; }
journal_since_mark() {
  if [[ -n $since ]]; then
    journalctl -u "$unit" --since "$since" -o cat --no-pager
  else
    journalctl -b -u "$unit" -o cat --no-pager
  fi
}
expect_journal() {  # ERE: a line of accelcald's journal since the mark
  local line tries
  # journald reads a service's stdout stream on its own schedule: the last lines of a process
  # that was just stopped can reach the journal after systemd's own "Stopped" (seen under TCG:
  # the old daemon's SIGTERM line came a second after the new one was running). So it waits.
  for ((tries = 0; tries < 30; tries++)); do
    # Not `journalctl | grep -m1`: grep ending early would SIGPIPE journalctl (pipefail).
    if line=$(grep -E -m1 -- "$1" <<<"$(journal_since_mark)"); then
      echo "  journal: $line"
      return 0
    fi
    sleep 1
  done
  fail "no journal line matching '$1' since the mark (waited 30 s)"
}
# What the install guide says, whitespace and Markdown backticks flattened (a figure of the
# guide that is checked must appear in it as the daemon prints it).
guide_flat=$(tr '\n' ' ' < "$guide" | tr -d '`' | tr -s ' ')
expect_in_guide() {
  grep -qF -- "$1" <<<"$guide_flat" || fail "the install guide does not say \"$1\" (what the system shows)"
  echo "  the guide says: $1"
}
# The first fenced block of the guide's section "## N." (its commands, as a user copies them).
guide_block() {
  awk -v n="## $1." 'index($0, n) == 1 { s = 1; next } s && /^## / { exit }
    s && /^```/ { if (b) exit; b = 1; next } s && b { print }' "$guide"
}
calibration_sha() { sha256sum "$state/calibration.json" | cut -d' ' -f1; }
. /run/accelcal-test/env 2>/dev/null || true
press() {  # the button (GPIO17, to ground): held for $1 s
  echo pull-down > "$GPIO_SYSFS/sim_gpio17/pull"
  sleep "$1"
  echo pull-up > "$GPIO_SYSFS/sim_gpio17/pull"
}

boot1() {
  step "PID 1 is systemd $(systemctl --version | head -1 | cut -d' ' -f2)"
  [[ $(readlink /proc/1/exe) == */systemd ]] || fail "PID 1 is $(readlink /proc/1/exe)"
  # The simulated hardware exists before the package, as a Pi's bus and chip do.
  cp "$share/guest/accelcal-test-sim.service" "$share/guest/accelcal-test-feeder.service" /etc/systemd/system/
  systemctl daemon-reload
  systemctl enable --now accelcal-test-sim.service accelcal-test-feeder.service
  . /run/accelcal-test/env
  echo "  simulated: MPU6050 on $BUS (i2c-stub + feeder), $CHIP (gpio-sim, lines GPIO4 GPIO17 GPIO27)"

  step "guide step 3: apt install ./accelcal_${VERSION}_$ARCH.deb"
  cmd=$(guide_block 3 | grep -E '^sudo apt install \./accelcal_.*\.deb$') ||
    fail "the guide's step 3 has no 'sudo apt install ./accelcal_*.deb'"
  cmd=${cmd%% ./*}
  cp "$share/debs/accelcal_${VERSION}_$ARCH.deb" /root/
  (cd /root && $cmd "./accelcal_${VERSION}_$ARCH.deb" </dev/null) || fail "$cmd failed"
  [[ $(dpkg-query -W -f='${Status} ${Version}' accelcal) == "install ok installed $VERSION" ]] ||
    fail "dpkg: $(dpkg-query -W -f='${Status} ${Version}' accelcal)"
  id -nG accelcal | tr ' ' '\n' | grep -qx i2c || fail "user accelcal is not in group i2c: $(id accelcal)"
  id -nG accelcal | tr ' ' '\n' | grep -qx gpio || fail "user accelcal is not in group gpio: $(id accelcal)"
  echo "  $(id accelcal)"
  [[ $(stat -c %G "$BUS") == i2c && $(stat -c %G "/dev/$CHIP") == gpio ]] ||
    fail "udev rule not applied: $(ls -l "$BUS" "/dev/$CHIP")"
  echo "  $(ls -l "$BUS" "/dev/$CHIP" | awk '{ print $1, $3, $4, $NF }' | paste -sd' ')"
  # "It starts nothing yet."
  expect_prop $unit UnitFileState disabled
  expect_prop $unit ActiveState inactive
  expect_prop accelcald.socket ActiveState inactive

  step "guide step 4: the configuration snippet exactly as written"
  guide_block 4 > /root/step4.sh
  grep -q "$conf" /root/step4.sh || fail "the guide's step 4 block does not edit $conf"
  sed 's/^/  | /' /root/step4.sh
  bash -e /root/step4.sh || fail "the guide's step 4 commands failed"
  # What only the test needs: the simulated bus, no FIFO (i2c-stub has none), 50 Hz (TCG).
  sed -i -e "s|^bus = \"/dev/i2c-1\"|bus = \"$BUS\"|" -e 's/^fifo = true /fifo = false/' \
    -e 's/^rate_hz = 100 /rate_hz = 50  /' "$conf"
  grep -qx "bus = \"$BUS\"" "$conf" || fail "could not point [sensor] bus at $BUS"
  out=$(accelcald --config "$conf" --check-config) || fail "--check-config failed: $out"
  echo "  $out"
  expect_in_guide "$out"

  step "guide step 5: systemctl enable --now; READY"
  cmd=$(guide_block 5 | grep -E '^sudo systemctl enable --now accelcald.service') ||
    fail "the guide's step 5 has no 'sudo systemctl enable --now accelcald.service'"
  mark
  t0=$(date +%s.%N)
  ${cmd%%#*}
  wait_for 60 "accelcald READY and calibrating" running_with "calibrating, sensor ok, uncalibrated"
  echo "  READY (status as in the guide) $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s after enable --now"
  expect_prop $unit UnitFileState enabled
  expect_prop accelcald.socket UnitFileState enabled
  expect_prop accelcald.socket ActiveState active
  expect_prop $unit NRestarts 0
  expect_in_guide "\"calibrating, sensor ok, uncalibrated\""
  expect_journal '^Started accelcald.service'
  expect_journal 'listening on the socket from systemd'
  expect_journal "info: sensor: MPU6050 at $BUS address 0x68"
  expect_journal 'info: calibration: none stored'
  exposure=$(systemd-analyze security $unit --no-pager | sed -n 's/.*Overall exposure level for accelcald.service: \([0-9.]*\) \(.*\)/\1 \2/p')
  echo "  systemd-analyze security: $exposure"
  expect_in_guide "exposure of about ${exposure%% *}"

  step "guide step 6: a calibration, the simulated operator turning, the button finishing it"
  accelctl calibrate --attach --json --max-wait 600 > "$res/cal-result.json" 2> "$res/calibrate.err" &
  calibrate_pid=$!
  kill -USR1 "$(prop accelcal-test-feeder.service MainPID)"
  wait_for 300 "the feeder's operator to hold every pose" \
    sh -c 'journalctl -b -u accelcal-test-feeder -o cat | grep -q "held all"'
  if [[ $(prop $unit StatusText) == calibrating* ]]; then
    echo "  short press on GPIO17 (finish)"
    press 0.3
    pressed=1
  fi
  wait "$calibrate_pid" || { cat "$res/calibrate.err" >&2; fail "accelctl calibrate failed"; }
  python3 -c "import json,sys; r=json.load(open('$res/cal-result.json')); print('  CAL_RESULT accepted =', r['accepted'], r.get('reason','')); sys.exit(0 if r['accepted'] else 1)" ||
    fail "CAL_RESULT not accepted"
  cp /run/accelcal-test/truth.json "$res/truth.json"
  python3 "$share/bin/check_calibration.py" "$res/cal-result.json" "$res/truth.json" |
    sed 's/^/  /' || fail "the calibration's error against the feeder's truth is not within the predicted error"
  wait_for 30 "streaming calibrated" running_with "streaming, sensor ok, calibrated"
  expect_in_guide "\"streaming, sensor ok, calibrated\""
  expect_journal 'info: calibration accepted'
  expect_journal "info: calibration stored in $state/"
  if [[ ${pressed:-0} == 1 ]]; then expect_journal 'button.*(finish|solv)'; fi
  [[ -f $state/calibration.json ]] || fail "no $state/calibration.json"
  echo "  $(ls -l "$state/calibration.json")"
  calibration_sha > "$res/calibration.sha256"

  step "guide step 7: corrected samples (accelctl watch, the guide's Python client)"
  accelctl watch --json --count 10 > "$res/watch.json"
  python3 - "$res/watch.json" <<'PY' || fail "accelctl watch: not 10 calibrated 1 g samples"
import json, math, sys
s = [json.loads(l) for l in open(sys.argv[1]) if '"SAMPLE"' in l]
m = sum(math.hypot(*o["acc"]) for o in s) / len(s)
print(f"  accelctl watch: {len(s)} samples, mean |acc| {m:.3f} m/s^2, calibrated {all(o['calibrated'] for o in s)}")
sys.exit(0 if len(s) == 10 and all(o["calibrated"] for o in s) and 9.6 < m < 10.0 else 1)
PY
  awk '/^## 7\./ { s = 1 } s && /^```python/ { b = 1; next } s && b && /^```/ { exit } s && b { print }' \
    "$guide" > /root/client.py
  timeout 120 python3 -u /root/client.py 2>/dev/null | head -n 5 > "$res/client.txt" || true
  [[ $(grep -c 'm/s^2 calibrated$' "$res/client.txt") == 5 ]] ||
    fail "the guide's Python client did not print 5 calibrated samples: $(cat "$res/client.txt")"
  echo "  guide's client: $(head -1 "$res/client.txt")"

  step "systemctl restart"
  mark
  pid=$(prop $unit MainPID)
  systemctl restart $unit
  wait_for 60 "running after the restart" running_with "streaming, sensor ok, calibrated"
  [[ $(prop $unit MainPID) != "$pid" ]] || fail "MainPID $pid unchanged after systemctl restart"
  expect_prop $unit NRestarts 0
  expect_journal 'info: signal SIGTERM: shutting down'
  expect_journal '^Stopped accelcald.service'
  expect_journal 'info: calibration: .*created'
  [[ $(calibration_sha) == $(cat "$res/calibration.sha256") ]] || fail "the calibration changed on restart"

  step "watchdog: SIGSTOP the daemon; systemd kills and restarts it"
  mark
  pid=$(prop $unit MainPID)
  t0=$(date +%s.%N)
  kill -STOP "$pid"
  wait_for 90 "a restart by the watchdog" sh -c "[ \"\$(systemctl show -p NRestarts --value $unit)\" = 1 ]"
  wait_for 60 "running after the watchdog restart" running_with "streaming, sensor ok, calibrated"
  echo "  back $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s after SIGSTOP"
  [[ $(prop $unit MainPID) != "$pid" ]] || fail "MainPID $pid unchanged after the watchdog"
  expect_prop $unit NRestarts 1
  expect_journal 'Watchdog timeout \(limit 10s\)'
  expect_journal 'Scheduled restart job, restart counter is at 1'
  [[ $(calibration_sha) == $(cat "$res/calibration.sha256") ]] || fail "the calibration changed"
  sha256sum "$conf" | cut -d' ' -f1 > "$res/conffile.sha256"
  echo "boot 1: PASS"
}

boot2() {
  step "second boot: accelcald started at boot with the stored calibration"
  . /run/accelcal-test/env
  wait_for 120 "accelcald running, calibrated" running_with "streaming, sensor ok, calibrated"
  expect_prop $unit NRestarts 0
  boots=$(journalctl --list-boots --no-pager | wc -l)
  ((boots >= 2)) || fail "the journal knows $boots boot(s)"
  grep -q 'Watchdog timeout' <<<"$(journalctl -b -1 -u $unit -o cat --no-pager)" ||
    fail "the first boot's journal (watchdog) is not kept"
  since=""
  line=$(grep -E -m1 'info: calibration: .*created' <<<"$(journalctl -b -u $unit -o cat --no-pager)") ||
    fail "no 'calibration: ... created' line at this boot"
  echo "  journal: $line"
  [[ $(calibration_sha) == $(cat "$res/calibration.sha256") ]] || fail "the calibration changed across the reboot"
  echo "  $state/calibration.json unchanged ($(cut -c1-12 "$res/calibration.sha256"))"
  start=$(prop $unit ExecMainStartTimestampMonotonic)
  ready=$(prop $unit ActiveEnterTimestampMonotonic)
  echo "boot 2: accelcald READY at $(awk -v t="$ready" 'BEGIN { printf "%.1f", t / 1e6 }') s after the kernel started, $(awk -v a="$start" -v b="$ready" 'BEGIN { printf "%.2f", (b - a) / 1e6 }') s after its start" |
    tee -a "$res/timings"

  step "upgrade: apt install ./accelcal_${UPGRADE_VERSION}_$ARCH.deb keeps the edited conffile"
  mark
  pid=$(prop $unit MainPID)
  cp "$share/debs/accelcal_${UPGRADE_VERSION}_$ARCH.deb" /root/
  (cd /root && sudo apt install "./accelcal_${UPGRADE_VERSION}_$ARCH.deb" </dev/null) || fail "the upgrade failed"
  [[ $(dpkg-query -W -f='${Status} ${Version}' accelcal) == "install ok installed $UPGRADE_VERSION" ]] ||
    fail "dpkg: $(dpkg-query -W -f='${Status} ${Version}' accelcal)"
  [[ $(sha256sum "$conf" | cut -d' ' -f1) == $(cat "$res/conffile.sha256") ]] || fail "the upgrade changed $conf"
  grep -qE '^group = "accelcal"([[:space:]]|$)' "$conf" && grep -qx 'line = "GPIO17"' "$conf" ||
    fail "the step 4 edits are gone from $conf"
  echo "  $conf kept (the step 4 edits are there)"
  wait_for 60 "running after the upgrade" running_with "streaming, sensor ok, calibrated"
  [[ $(prop $unit MainPID) != "$pid" ]] || fail "the upgrade did not restart the running daemon"
  expect_prop $unit UnitFileState enabled
  expect_journal '^Stopped accelcald.service'
  expect_journal '^Started accelcald.service'
  expect_in_guide "restarts a running daemon; the configuration file keeps your edits"

  step "apt remove: stopped, the calibration kept"
  mark
  sudo apt remove -y accelcal </dev/null || fail "apt remove failed"
  expect_prop $unit ActiveState inactive
  [[ $(prop $unit LoadState) == masked || $(prop $unit LoadState) == not-found ]] ||
    fail "$unit LoadState=$(prop $unit LoadState) after remove"
  echo "  $unit: LoadState=$(prop $unit LoadState)"
  expect_journal '^Stopped accelcald.service'
  [[ $(dpkg-query -W -f='${Status}' accelcal) == "deinstall ok config-files" ]] ||
    fail "dpkg: $(dpkg-query -W -f='${Status}' accelcal)"
  [[ -f $state/calibration.json && -f $conf ]] || fail "remove deleted the calibration or the configuration"
  echo "  $state/calibration.json and $conf kept"
  expect_in_guide "sudo apt remove accelcal stops and removes it but keeps the stored calibrations"

  step "apt purge: state and configuration gone"
  sudo apt purge -y accelcal </dev/null || fail "apt purge failed"
  if dpkg-query -W -f='${Status}' accelcal 2>/dev/null | grep -q 'ok'; then
    fail "dpkg still knows accelcal: $(dpkg-query -W -f='${Status}' accelcal)"
  fi
  for p in "$state" /etc/accelcal /run/accelcald; do
    [[ ! -e $p ]] || fail "$p is left after purge: $(ls -la "$p")"
  done
  expect_prop $unit LoadState not-found
  expect_prop accelcald.socket LoadState not-found
  echo "  $state, /etc/accelcal, /run/accelcald and the units are gone"
  expect_in_guide "sudo apt purge accelcal removes them too"
  echo "boot 2: PASS"
}

case $part in
  1) boot1 ;;
  2) boot2 ;;
  *) fail "unknown part $part" ;;
esac
