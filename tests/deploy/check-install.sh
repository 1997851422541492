#!/usr/bin/env bash
# Installs the build into a temporary DESTDIR (`cmake --install`) and checks what landed there.
# Usage: check-install.sh BUILD_DIR PREFIX CHECK [ARG]
#   files PATH...      each PATH (relative to PREFIX, or absolute like /etc/...) is installed
#                      (a full install: every room's install rules)
#   verify DAEMON MQTT `systemd-analyze verify` passes on the installed units, with ExecStart=
#                      pointing at the built DAEMON and MQTT (accelcal-mqtt) binaries
#   security MAX [UNIT] `systemd-analyze security --offline=yes` rates UNIT (default
#                      accelcald.service) <= MAX
#   sysusers           the installed sysusers.d entry creates the user and groups in a new root
# All but `files` install only the `deploy` component (units and entries), so they do not
# depend on other rooms' programs being built.
set -euo pipefail
build=$1 prefix=$2 check=$3
shift 3

root=$(mktemp -d /tmp/accelcal-install-XXXXXX)
trap 'rm -rf "$root"' EXIT
component=(--component deploy)
[[ "$check" == files ]] && component=()
DESTDIR="$root" cmake --install "$build" "${component[@]}" >"$root.log" 2>&1 ||
  { cat "$root.log"; exit 1; }
rm -f "$root.log"
# The unit directory depends on the prefix (cmake/install_layout.cmake): find the service.
service=$(find "$root" -name accelcald.service -path '*/systemd/system/*' | head -1)
units=$(dirname "${service:-$root$prefix/lib/systemd/system/accelcald.service}")

case "$check" in
  files)
    missing=0
    for f in "$@"; do
      [[ "$f" == /* ]] && path="$root$f" || path="$root$prefix/$f"
      if [[ -e "$path" ]]; then echo "installed: $f"; else echo "MISSING: $f"; missing=1; fi
    done
    exit $missing
    ;;
  verify)
    # verify looks the ExecStart= binary up on this machine, where it is not installed: check
    # copies of the units whose ExecStart= names the built daemon instead, quoted (systemd's
    # own quoting) so a build tree whose path has a space ("/tmp/accel check") stays one word.
    daemon=$1 mqtt=$2
    copies="$root/verify"
    mkdir -p "$copies"
    names=(accelcald.service accelcald.socket accelcal-mqtt.service)
    for name in "${names[@]}"; do
      sed -E -e "s#^ExecStart=[^ ]*/accelcald #ExecStart=\"$daemon\" #" \
          -e "s#^ExecStart=[^ ]*/accelcal-mqtt #ExecStart=\"$mqtt\" #" "$units/$name" >"$copies/$name"
    done
    grep -H '^ExecStart=' "$copies"/*.service
    out=$(cd "$copies" && systemd-analyze verify "${names[@]/#/$copies/}" 2>&1) ||
      { echo "$out"; echo "systemd-analyze verify failed"; exit 1; }
    # verify exits 0 on some warnings (unknown keys, bad values): those are failures here.
    if [[ -n "$out" ]]; then echo "$out"; echo "systemd-analyze verify printed warnings"; exit 1; fi
    echo "systemd-analyze verify: ${names[*]} are clean"
    ;;
  security)
    max=$1 unit=${2:-accelcald.service}
    out=$(systemd-analyze security --offline=yes "$units/$unit" 2>&1) || true
    echo "$out" | grep -E '^✗' || true
    line=$(echo "$out" | grep "Overall exposure level for $unit" || true)
    echo "$line"
    exposure=$(echo "$line" | sed -nE 's/.*\.service: ([0-9]+\.[0-9]+).*/\1/p')
    if [[ -z "$exposure" ]]; then echo "$out"; echo "no exposure figure found"; exit 1; fi
    if awk -v e="$exposure" -v m="$max" 'BEGIN { exit !(e > m) }'; then
      echo "exposure $exposure is above $max"; exit 1
    fi
    echo "exposure $exposure <= $max"
    ;;
  sysusers)
    conf="$root$prefix/lib/sysusers.d/accelcal.conf"
    mkdir -p "$root/etc"
    systemd-sysusers --root="$root" "$conf"
    for group in i2c gpio; do
      members=$(awk -F: -v g="$group" '$1 == g { print $4 }' "$root/etc/group")
      [[ ",$members," == *,accelcal,* ]] || { echo "accelcal is not in group $group"; exit 1; }
    done
    entry=$(grep '^accelcal:' "$root/etc/passwd") || { echo "no user accelcal"; exit 1; }
    echo "$entry"
    [[ "$entry" == *:/usr/sbin/nologin ]] || { echo "accelcal can log in"; exit 1; }
    # The MQTT bridge's user opens the daemon's socket through group accelcal.
    members=$(awk -F: '$1 == "accelcal" { print $4 }' "$root/etc/group")
    [[ ",$members," == *,accelcal-mqtt,* ]] || { echo "accelcal-mqtt is not in group accelcal"; exit 1; }
    grep '^accelcal-mqtt:.*:/usr/sbin/nologin$' "$root/etc/passwd" || { echo "no user accelcal-mqtt"; exit 1; }
    ;;
  *)
    echo "unknown check $check"; exit 2 ;;
esac
