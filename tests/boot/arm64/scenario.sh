#!/bin/bash
# The arm64 boot test's scenario (tests/boot/arm64/run-boot-arm64.sh), run as root inside an
# emulated arm64 board (qemu-system-aarch64 -machine virt, TCG) with systemd as PID 1, by the
# image's runner unit once multi-user.target is reached. Reduced against the amd64 scenario
# (tests/boot/guest/scenario.sh): Debian's arm64 kernel has neither i2c-stub nor gpio-sim, so
# the daemon runs on its simulated chip ([sensor] kind = "sim", the guided operator) instead of
# the MPU6050 driver on i2c-stub, and there is no button (the session starts by itself on an
# uncalibrated daemon, as on amd64, and ends at its target). Kept, in two boots of one disk:
#   boot 1: the arm64 package installed with apt, enable --now to READY under the hardened
#           unit, a whole calibration stored through the sandbox, restart keeps it, the watchdog;
#   boot 2: started at boot with the calibration kept, upgrade to a rebuilt package keeps the
#           edited conffile and restarts the daemon, remove keeps the state, purge removes it.
# Usage: scenario.sh PHASE (1 or 2; run-phase.sh passes the share's `phase`).
set -euo pipefail
phase=${1:?usage: scenario.sh PHASE}
share=/mnt/accelcal-boot
res=$share/results
conf=/etc/accelcal/accelcald.toml
state=/var/lib/accelcald
unit=accelcald.service
export LANG=C.UTF-8 SYSTEMD_PAGER="" SYSTEMD_COLORS=0

step() { echo "=== arm64: $* ($(cut -d' ' -f1 /proc/uptime) s)"; }
label="arm64 boot $phase"
# shellcheck disable=SC1091
. "$share/guest/guest-lib.sh"
active_running() { [[ $(prop $unit ActiveState) == active && $(prop $unit SubState) == running ]]; }
timing() { echo "$1: $2 s" >> "$res/timings"; }
# A line of accelcald's journal in this boot (ERE), waited for up to 30 s: the daemon logs
# through the journal's stream a moment after the event.
expect_journal() {
  local n=0
  until journalctl -b -u "$unit" -o cat --no-pager | grep -qE -- "$1"; do
    n=$((n + 1))
    ((n <= 60)) || fail "no journal line matching '$1' in this boot"
    sleep 0.5
  done
}

if [[ $phase == 1 ]]; then
step "install the arm64 package with apt"
t0=$SECONDS
source "$share/packages.env"
deb=$share/debs/accelcal_${VERSION}_arm64.deb
apt-get install -y "$deb" > "$res/apt-install.log" 2>&1 ||
  { cat "$res/apt-install.log" >&2; fail "apt-get install $deb failed"; }
[[ $(dpkg-query -W -f '${Status}' accelcal) == "install ok installed" ]] || fail "not installed"
[[ $(dpkg --print-architecture) == arm64 ]] || fail "not an arm64 system"
file_arch=$(od -An -tx1 -j18 -N2 /usr/sbin/accelcald | tr -d ' ')
[[ $file_arch == b700 ]] || fail "/usr/sbin/accelcald is not an aarch64 ELF (e_machine $file_arch)"
[[ $(prop $unit UnitFileState) == disabled ]] || fail "the package enabled the unit itself"
timing "install" $((SECONDS - t0))

step "the simulated chip: [sensor] kind = sim, the guided operator at 5x"
sed -i 's/^kind = "mpu6050"/kind = "sim"/; s/^time_scale = 1.0 /time_scale = 5.0 /' "$conf"
grep -q '^kind = "sim"' "$conf" || fail "could not set [sensor] kind in $conf"

sha256sum "$conf" | cut -d' ' -f1 > "$res/conffile.sha256"

step "enable --now: READY under systemd"
t0=$SECONDS
systemctl enable --now $unit
wait_for 180 "accelcald active/running (READY=1)" active_running
timing "enable --now to READY" $((SECONDS - t0))
echo "  $(prop $unit StatusText)"
accelctl status > "$res/status.txt" || fail "accelctl status failed"
grep -q "sim" "$res/status.txt" || fail "accelctl status does not name the simulated sensor"
expect_journal 'listening on the socket from systemd'
expect_journal 'info: sensor: '
expect_journal 'info: calibration: none stored'

step "a calibration through the sandbox"
t0=$SECONDS
# An uncalibrated daemon starts a session at start ([calibration] start_when_uncalibrated):
# attach to it.
accelctl calibrate --attach --json --max-wait 900 > "$res/cal-result.json" 2> "$res/calibrate.err" ||
  { cat "$res/calibrate.err" >&2; fail "accelctl calibrate failed"; }
grep -q '"accepted":true' "$res/cal-result.json" || fail "the calibration was not accepted: $(tail -c 600 "$res/cal-result.json")"
[[ -s $state/calibration.json ]] || fail "no $state/calibration.json"
expect_journal 'info: calibration accepted'
expect_journal "info: calibration stored in $state/"
timing "calibration (simulated guided operator, 5x)" $((SECONDS - t0))
predicted=$(accelctl show --json | tr ',' '\n' | grep -m1 '"predicted_rms_error_mg"' | cut -d: -f2)
echo "  stored; predicted error $predicted mg"

step "restart keeps the calibration"
sum=$(sha256sum "$state/calibration.json" | cut -d' ' -f1)
systemctl restart $unit
wait_for 120 "accelcald active/running after restart" active_running
[[ $(sha256sum "$state/calibration.json" | cut -d' ' -f1) == "$sum" ]] || fail "restart changed the calibration"
expect_journal 'info: signal SIGTERM: shutting down'
expect_journal 'info: calibration: .*created'
wait_for 60 "streaming calibrated after restart" bash -c "[[ \$(systemctl show -p StatusText --value $unit) == 'streaming, sensor ok, calibrated' ]]"

step "the watchdog restarts a stopped daemon"
pid=$(prop $unit MainPID)
restarts=$(prop $unit NRestarts)
kill -STOP "$pid"
wait_for 240 "a restart by the watchdog" bash -c "[[ \$(systemctl show -p NRestarts --value $unit) -gt $restarts ]]"
wait_for 120 "accelcald active/running after the watchdog" active_running
expect_journal 'Watchdog timeout \(limit [0-9]+s\)'
expect_journal 'Scheduled restart job, restart counter is at 1'
[[ $(prop $unit NRestarts) == 1 ]] || fail "NRestarts is $(prop $unit NRestarts) after the watchdog, not 1"

sha256sum "$state/calibration.json" | cut -d' ' -f1 > "$res/calibration.sha256"
step "PASS (boot 1)"
exit 0
fi

step "the second boot: started at boot, the calibration kept"
wait_for 180 "accelcald active/running at boot" active_running
[[ $(prop $unit NRestarts) == 0 ]] || fail "NRestarts is $(prop $unit NRestarts) at boot"
[[ $(sha256sum "$state/calibration.json" | cut -d' ' -f1) == "$(cat "$res/calibration.sha256")" ]] ||
  fail "the calibration changed across the reboot"
wait_for 60 "streaming calibrated at boot" bash -c "[[ \$(systemctl show -p StatusText --value $unit) == 'streaming, sensor ok, calibrated' ]]"
expect_journal 'info: calibration: .*created'
journalctl --list-boots --no-pager | grep -q '^ *-1 ' || fail "boot 1's journal was not kept"

step "upgrade to a rebuilt package keeps the edited conffile"
source "$share/packages.env"
pid=$(prop $unit MainPID)
t0=$SECONDS
apt-get install -y "$share/debs/accelcal_${UPGRADE_VERSION}_arm64.deb" > "$res/apt-upgrade.log" 2>&1 ||
  { cat "$res/apt-upgrade.log" >&2; fail "apt-get install of the upgrade failed"; }
timing "upgrade" $((SECONDS - t0))
[[ $(dpkg-query -W -f '${Version}' accelcal) == "$UPGRADE_VERSION" ]] || fail "not upgraded to $UPGRADE_VERSION"
[[ $(sha256sum "$conf" | cut -d' ' -f1) == "$(cat "$res/conffile.sha256")" ]] ||
  fail "the upgrade changed the edited $conf"
grep -q '^kind = "sim"' "$conf" || fail "the edit of $conf is gone"
wait_for 120 "accelcald active/running after the upgrade" active_running
[[ $(prop $unit MainPID) != "$pid" ]] || fail "the upgrade did not restart the daemon (MainPID $pid)"
[[ $(prop $unit UnitFileState) == enabled ]] || fail "the upgrade disabled the unit"

step "remove keeps the calibration, purge removes it"
apt-get remove -y accelcal > "$res/apt-remove.log" 2>&1 || fail "apt-get remove failed"
[[ -s $state/calibration.json ]] || fail "remove deleted the calibration"
apt-get purge -y accelcal > "$res/apt-purge.log" 2>&1 || fail "apt-get purge failed"
[[ ! -e $state ]] || fail "purge left $state"
step "PASS (boot 2)"
